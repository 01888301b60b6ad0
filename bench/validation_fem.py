"""Recompute the FE side of the validation matrix (2.5 h for its 14 cases on 2 cores at the
default mesh):

    python bench/validation_fem.py [CASE ...] [--jobs 2] [--work out/validation]

Runs ``fuzzygear fem`` on each case of ``validation/validation.toml`` (all of them by default)
into ``WORK/NAME`` (finished positions are reused) and copies its ``fem_ste.csv`` to
``validation/fem/NAME.csv``, the curve that ``fuzzygear validate`` and the tests compare with.
"""

import argparse
import shutil
import subprocess
import sys
import time
from pathlib import Path

from fuzzygear.analysis.validation import read_index

ROOT = Path(__file__).resolve().parents[1] / "validation"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("cases", nargs="*")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--work", type=Path, default=Path("out/validation"))
    args = ap.parse_args()
    names = args.cases or list(read_index(ROOT))
    (ROOT / "fem").mkdir(exist_ok=True)
    for name in names:
        t = time.perf_counter()
        work = args.work / name
        subprocess.run([sys.executable, "-m", "fuzzygear.cli", "fem",
                        str(ROOT / "cases" / f"{name}.toml"), "--out", str(work),
                        "--jobs", str(args.jobs)], check=True)
        shutil.copyfile(work / "fem_ste.csv", ROOT / "fem" / f"{name}.csv")
        print(f"{name}: {time.perf_counter() - t:.0f} s", flush=True)


if __name__ == "__main__":
    main()
