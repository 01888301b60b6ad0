"""Benchmark: the sweep on the mesh law (issue 32, part 2) against MUBOCO-PR's periodic sweep.
Prints, for the reference pair (``examples/paper.toml``):

- ``fuzzygear sweep examples/paper.toml --speeds 50:400:8`` end to end through the CLI with
  ``--mesh muboco`` and ``--mesh ltca`` (the law built from the LTCA's cached curves: its
  coefficients are computed first, outside the timing, by a warm-up run), the issue's target
  being the law's no slower than MUBOCO-PR's;
- through the API: the law's build (``analysis.meshdynamics.law_dynamics``), one steady state
  at 250 rad/s, and the 8-speed periodic sweep alone.

Run with nothing else on the machine:

    python bench/bench_meshdynamics.py
"""

import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
PAPER = ROOT / "examples" / "paper.toml"
SPEEDS = "50:400:8"


def cli(mesh):
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        p = subprocess.run([sys.executable, "-m", "fuzzygear.cli", "sweep", str(PAPER),
                            "--speeds", SPEEDS, "--mesh", mesh, "--out", tmp, "--quiet"],
                           capture_output=True, text=True)
        wall = time.perf_counter() - t0
        if p.returncode != 0:
            raise SystemExit(p.stderr)
        rows = (Path(tmp) / "sweep.csv").read_text().count("\n") - 1
    return wall, rows


def api():
    from fuzzygear.analysis.meshdynamics import law_dynamics, law_sweep
    from fuzzygear.case import load_case

    case = load_case(PAPER)
    t0 = time.perf_counter()
    dyn = law_dynamics(case)
    build = time.perf_counter() - t0
    cm = dyn.cycle_map
    cm.steady(250.0)
    t = []
    for _ in range(5):
        t0 = time.perf_counter()
        st = cm.steady(250.0)
        t.append(time.perf_counter() - t0)
    a, b, n = SPEEDS.split(":")
    t0 = time.perf_counter()
    res = law_sweep(dyn, np.linspace(float(a), float(b), int(n)))
    sweep = time.perf_counter() - t0
    print(f"API: the law ({dyn.law.cycle_ratio.size} positions x {dyn.law.torque.size} torques, "
          f"cached curves) {build:.3g} s; one steady state at 250 rad/s {1e3 * min(t):.2f} ms "
          f"(DTE {st.dte_pp:.4g} um); the {n}-speed periodic sweep {sweep:.3g} s, "
          f"{res.speeds.size} states")


def main():
    cli("ltca")  # warm-up: the LTCA's coefficients and curves, numba's caches
    for mesh in ("muboco", "ltca"):
        wall, rows = cli(mesh)
        print(f"fuzzygear sweep --speeds {SPEEDS} --mesh {mesh}: {wall:.3g} s wall, {rows} "
              "steady states")
    api()


if __name__ == "__main__":
    main()
