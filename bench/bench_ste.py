"""Benchmark: one quasi-static STE curve (64 positions) of the reference case, on one core.

Prints the best time per curve of ``static_ste`` (the public entry point, kernel and its Python
wrapper) with its ratio to the issue-11 target of 0.5 ms per curve, of ``static_ste_batch`` (a
study's entry point: 128 models of differing laws and torques at once) with its ratio to
``static_ste`` on the same models, and of a model build from the config. Run with nothing
else on the machine:

    python bench/bench_ste.py
"""

import os
import time
from dataclasses import replace
from pathlib import Path

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from fuzzygear.case import build_model, load_case  # noqa: E402
from fuzzygear.model import static_ste, static_ste_batch  # noqa: E402
from fuzzygear.model.aot import kernel  # noqa: E402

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
    models = [replace(model, tooth=replace(model.tooth, k_phi=k), torque=t)
              for k in np.linspace(0.8e7, 1.5e7, 16) for t in np.linspace(8e4, 1.2e5, 8)]
    batch = best_of(lambda: static_ste_batch(models, 64), repeats=5, inner=2) / len(models)
    alone = best_of(lambda: [static_ste(m, 64) for m in models], repeats=5, inner=2) / len(models)
    kind = ("ahead of time" if kernel("solve_curve")[1]
            else "numba's JIT (FUZZYGEAR_JIT=1 or not built)")
    print(f"first call (loads or compiles the kernel, {kind}): {first * 1e3:.1f} ms")
    print(f"one STE curve, 64 positions (static_ste): {curve * 1e3:.3f} ms "
          f"({curve / TARGET:.2f} x the 0.5 ms target), {curve / 64 * 1e6:.1f} us a position")
    print(f"static_ste_batch, 128 models: {batch * 1e3:.3f} ms a curve ({batch / alone:.2f} x "
          f"static_ste's {alone * 1e3:.3f} ms on the same models)")
    print(f"config override + model build: {build * 1e3:.3f} ms")


if __name__ == "__main__":
    main()
