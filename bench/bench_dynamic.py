"""Benchmark: one dynamic run of the reference procedure (ramps to 0.1 rad/s and 100 N m,
settling, one mesh cycle) on one core, and its agreement with the quasi-static STE.
Target: under 10 s.

    python bench/bench_dynamic.py
"""

import time
from pathlib import Path

import numpy as np

from fuzzygear.case import build_model, dynamic_settings, load_case
from fuzzygear.model import static_ste
from fuzzygear.model.dynamics import simulate

PAPER = Path(__file__).resolve().parents[1] / "examples" / "paper.toml"


def main():
    case = load_case(PAPER)
    model = build_model(case)
    simulate(model, dynamic_settings(case), 64, samples=10)  # load the compiled kernels
    t0 = time.perf_counter()
    r = simulate(model, dynamic_settings(case), 64, samples=10)
    wall = time.perf_counter() - t0
    st = static_ste(model, 64)
    rms = np.sqrt(np.mean((r.ste.ste_um - st.ste_um) ** 2)) / st.ste_um.mean()
    print(f"reference dynamic procedure ({r.t[-1]:.2f} s simulated): {wall:.2f} s wall, "
          f"{r.n_steps} steps, {r.n_rhs} force evaluations (target 10 s: {wall / 10:.2f} of it)")
    print(f"dynamic vs quasi-static STE: RMS difference {rms:.2e} of the mean (limit 2e-2)")


if __name__ == "__main__":
    main()
