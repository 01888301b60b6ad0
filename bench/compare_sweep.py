"""Benchmark: ``fuzzygear sweep examples/paper.toml`` end to end through the CLI, this code
against another checkout's, taking turns in one run (the machine's speed drifts within a
session: only ratios from one run compare). Prints each command's wall time (median of the
repeats) for both and their ratio, and whether the two wrote the same sweep.csv rows count.

    python bench/compare_sweep.py OTHER/src [--repeats N]
"""

import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
SWEEPS = (("--speeds", "50:400:8"), ("--speeds", "300:400:64"))


def run(src, args):
    env = {**os.environ, "PYTHONPATH": str(src)}
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        p = subprocess.run([sys.executable, "-m", "fuzzygear.cli", "sweep",
                            str(ROOT / "examples" / "paper.toml"), *args, "--out", tmp,
                            "--quiet"], capture_output=True, text=True, env=env)
        wall = time.perf_counter() - t0
        if p.returncode != 0:
            raise SystemExit(p.stderr)
        rows = (Path(tmp) / "sweep.csv").read_text().count("\n") - 1
    return wall, rows


def main():
    other = Path(sys.argv[1]).resolve()
    reps = int(sys.argv[sys.argv.index("--repeats") + 1]) if "--repeats" in sys.argv else 2
    for args in SWEEPS:
        t = {"other": [], "this": []}
        rows = {}
        for _ in range(reps):
            for name, src in (("other", other), ("this", ROOT / "src")):
                wall, rows[name] = run(src, args)
                t[name].append(wall)
        a, b = np.median(t["other"]), np.median(t["this"])
        print(f"sweep {' '.join(args)}: other {a:.2f} s, this {b:.2f} s, ratio {b / a:.2f}; "
              f"rows {rows['other']} / {rows['this']}")


if __name__ == "__main__":
    main()
