"""Benchmark: one quasi-static STE curve (64 positions) of the reference case, on one core.

Prints the best time per curve of ``static_ste`` (the public entry point, kernel and its Python
wrapper), of the kernel alone, and of a model build from the config, each with its ratio to the
issue-11 target of 0.5 ms per curve. Run with nothing else on the machine:

    python bench/bench_ste.py
"""

import os
import time
from pathlib import Path

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

from fuzzygear.config import build_model, load_case  # noqa: E402
from fuzzygear.model import static_ste  # noqa: E402

PAPER = Path(__file__).resolve().parents[1] / "examples" / "paper.toml"
TARGET = 0.5e-3  # s per curve


def best_of(fn, repeats=15, inner=40):
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(inner):
            fn()
        best = min(best, (time.perf_counter() - t0) / inner)
    return best


def main():
    case = load_case(PAPER)
    model = build_model(case)
    t0 = time.perf_counter()
    static_ste(model, 64)
    first = time.perf_counter() - t0
    curve = best_of(lambda: static_ste(model, 64))
    build = best_of(lambda: build_model(case.with_values({"model.tooth.k_phi": 1.2e7})))
    print(f"first call (loads or compiles the kernel): {first * 1e3:.1f} ms")
    print(f"one STE curve, 64 positions (static_ste): {curve * 1e3:.3f} ms "
          f"({curve / TARGET:.2f} x the 0.5 ms target), {curve / 64 * 1e6:.1f} us a position")
    print(f"config override + model build: {build * 1e3:.3f} ms")


if __name__ == "__main__":
    main()
