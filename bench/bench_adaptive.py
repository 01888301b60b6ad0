"""Benchmark: the adaptive scheme against the full grid on the same STE model (issue 14).

* 4 parameters (k_phi, k_con, joint radius offset, backlash; the study of bench_study.py):
  the full 6 x 7^4 grid (13,921 runs) is computed here and compared with the adaptive scheme.
* 6 parameters (those and the torque, the contact exponent m1): against the full grid's bounds
  (6 x 7^6 + 1 = 705,895 runs) kept in ``bench/data/grid6_reference.npz``; ``--make-reference``
  computes that file again (about ten minutes on two cores).

Prints each scheme's runs and the largest difference of an interval end from the grid's at any
level and position, as a fraction of that level's grid-interval width (the target: at most
0.5 %, in at most 600 and 2,500 runs):

    python bench/bench_adaptive.py [--make-reference]
"""

import sys
import time
from pathlib import Path

import numpy as np
from bench_study import EXTRA as FOUR  # the 4-parameter study's two added parameters

from fuzzygear.case.study import load_study
from fuzzygear.fuzzy import transformation_method
from fuzzygear.study.model import SteModel

HERE = Path(__file__).resolve().parent
PAPER = HERE.parent / "examples" / "paper.toml"
REFERENCE = HERE / "data" / "grid6_reference.npz"
SIX = FOUR + """
[fuzzy.parameters."load.torque"]
values = [8e4, 1e5, 1.2e5]

[fuzzy.parameters."model.contact.m1"]
values = [0.98, 1.0, 1.02]
"""


def study(extra, tmp):
    path = Path(tmp) / "study.toml"
    path.write_text(PAPER.read_text() + extra)
    cfg = load_study(path)
    return SteModel.from_case(cfg.case), cfg.fuzzy_numbers()


def error(res, lower, upper):
    width = np.where(upper > lower, upper - lower, 1.0)
    return max(np.max(np.abs(res.lower - lower) / width), np.max(np.abs(res.upper - upper) / width))


def compare(title, model, nums, lower, upper, target_runs):
    t0 = time.perf_counter()
    res = transformation_method(model, nums, levels=6, scheme="adaptive")
    wall = time.perf_counter() - t0
    err = error(res, lower, upper)
    print(f"{title}: adaptive {res.n_evaluations} runs ({res.n_evaluations / target_runs:.2f} x "
          f"the {target_runs} target) in {wall:.1f} s; largest end difference {100 * err:.2e} % "
          f"of the grid width (target 0.5 %); error estimate {res.error_estimate.max():.1e}")


def make_reference(model, nums):
    from fuzzygear.study.execution import study_executor

    with study_executor(2) as (ex, _):
        res = transformation_method(model, nums, levels=6, scheme="grid", points=7,
                                    executor=ex, chunksize=256)
    REFERENCE.parent.mkdir(exist_ok=True)
    np.savez_compressed(REFERENCE, lower=res.lower, upper=res.upper, runs=res.n_evaluations)
    print(f"wrote {REFERENCE} ({res.n_evaluations} runs)")


def main():
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        model, nums = study(FOUR, tmp)
        if "--make-reference" not in sys.argv:
            t0 = time.perf_counter()
            grid = transformation_method(model, nums, levels=6, scheme="grid", points=7)
            print(f"4 parameters: grid {grid.n_evaluations} runs in "
                  f"{time.perf_counter() - t0:.1f} s")
            compare("4 parameters", model, nums, grid.lower, grid.upper, 600)
        model, nums = study(SIX, tmp)
        if "--make-reference" in sys.argv:
            make_reference(model, nums)
        ref = np.load(REFERENCE)
        compare(f"6 parameters (grid {int(ref['runs'])} runs, stored)", model, nums,
                ref["lower"], ref["upper"], 2500)


if __name__ == "__main__":
    main()
