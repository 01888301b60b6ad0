"""Benchmark: the speed sweep of docs/guide/dynamics.md, ``fuzzygear sweep
examples/paper.toml --speeds 50:400:8``, end to end through the CLI, on the default workers
(all cores).

Prints its wall time and the ratio to the issue-11 target of 30 s, and each speed's DTE, force
factor, drift (first against last cycle read) and cycles settled. Run with nothing else on the
machine:

    python bench/bench_sweep.py [SPEEDS]
"""

import csv
import subprocess
import sys
import tempfile
import time
from pathlib import Path

PAPER = Path(__file__).resolve().parents[1] / "examples" / "paper.toml"


def main():
    speeds = sys.argv[1] if len(sys.argv) > 1 else "50:400:8"
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        p = subprocess.run([sys.executable, "-m", "fuzzygear.cli", "sweep", str(PAPER),
                            "--speeds", speeds, "--out", tmp, "--quiet"],
                           capture_output=True, text=True)
        wall = time.perf_counter() - t0
        if p.returncode != 0:
            raise SystemExit(p.stderr)
        rows = list(csv.DictReader(open(Path(tmp) / "sweep.csv")))
    print(f"sweep --speeds {speeds}: {wall:.1f} s ({wall / 30:.2f} x the 30 s target)")
    for r in rows:
        print(f"  {float(r['speed_rad_s']):6.1f} rad/s: DTE p-p {float(r['dte_pp_um']):.4f} um, "
              f"RMS {float(r['dte_rms_um']):.4f} um, force factor "
              f"{float(r['mesh_force_factor']):.4f}, drift {float(r['drift_pct']):.2f} %, settled "
              f"{r['settled_cycles']} cycles")


if __name__ == "__main__":
    main()
