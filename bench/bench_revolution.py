"""Benchmark: the STE of the reference pair over a full revolution (50 mesh cycles, 64
positions each) with deviations on every tooth, on one core (issue 12's target: 40 ms).

Every tooth has its own pitch deviation (seeded draws within +-3 um on both gears), the gear a
10 um runout and both a 2 um tip relief. Prints the best time of ``static_ste`` over the
revolution, its ratio to the target, and against the same revolution of perfect teeth and one
mesh cycle of them:

    python bench/bench_revolution.py
"""

import os
import time
from pathlib import Path

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

from fuzzygear.case import CaseConfig, build_model, load_case, validate  # noqa: E402
from fuzzygear.model import static_ste  # noqa: E402

PAPER = Path(__file__).resolve().parents[1] / "examples" / "paper.toml"
TARGET = 40e-3  # s per revolution


def best_of(fn, repeats=7):
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def deviated(case):
    d = case.model_dump()
    d["geometry"]["tip_relief"] = 0.002
    for side in ("pinion", "gear"):
        d["geometry"][side]["pitch_deviation_random"] = 0.003
    d["geometry"]["gear"]["runout"] = 0.01
    return validate(CaseConfig, d)


def main():
    case = load_case(PAPER)
    model, perfect = build_model(deviated(case)), build_model(case)
    static_ste(model, 64, cycles=2)  # compile or load the kernel
    rev = best_of(lambda: static_ste(model, 64, cycles=50))
    flat = best_of(lambda: static_ste(perfect, 64, cycles=50))
    one = best_of(lambda: static_ste(perfect, 64), repeats=30)
    print(f"revolution with deviations (3200 positions): {rev * 1e3:.1f} ms "
          f"({rev / TARGET:.2f} x the {TARGET * 1e3:.0f} ms target)")
    print(f"the same revolution of perfect teeth: {flat * 1e3:.1f} ms ({rev / flat:.2f} x); "
          f"one mesh cycle: {one * 1e3:.2f} ms (x 50 = {50 * one * 1e3:.1f} ms)")


if __name__ == "__main__":
    main()
