"""The mesh law's speed (issue 32; run with nothing else on the machine):

    python bench/bench_meshlaw.py [--repeat 10]

1. A 64-position x 16-torque table on both flanks (32 LTCA curves and the two onsets), the
   coefficients cached, through the API (``analysis.meshlaw.mesh_law``): the median over
   ``--repeat`` tables, for the reference pair (``validation/cases/ref.toml``; issue target
   1 s).
0. The interpolation error: the law at the case's load (10 torques, 20,000 to 200,000 N mm)
   against the LTCA at the quarter points of every cell of its positions, 32, 64, 128.
2. A new pair's first table, coefficients included, in a fresh process with an empty cache
   (``validation/cases/z25_47_relief.toml``: two gears of their own), wall time.
"""

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CASES = ROOT / "validation" / "cases"

TABLE = """
import json, time
t = time.perf_counter()
import numpy as np
from fuzzygear.analysis.meshlaw import mesh_law
from fuzzygear.case import load_case
case = load_case({case!r})
torques = np.linspace(0.25, 2.0, 16) * case.load.torque
law = mesh_law(case, np.concatenate([-torques, torques]), 64)
print(json.dumps({{"solve_s": time.perf_counter() - t,
                  "mean_stiffness": float(law.stiffness.mean())}}))
"""


def _torques(case):
    import numpy as np

    t = np.linspace(0.25, 2.0, 16) * case.load.torque  # 16 a flank, the case's load inside
    return np.concatenate([-t, t])


def interpolation_error():
    import numpy as np

    from fuzzygear.analysis.meshlaw import mesh_law
    from fuzzygear.case import load_case, ltca_model
    from fuzzygear.ltca import ltca_ste

    case = load_case(CASES / "ref.toml")
    model = ltca_model(case)
    for n in (32, 64, 128):
        law = mesh_law(case, np.linspace(2e4, 2e5, 10), n)
        g = np.r_[law.cycle_ratio, 1.0]
        q = (g[:-1, None] + np.diff(g)[:, None] * np.array([0.25, 0.5, 0.75])).ravel()
        s = ltca_ste(model, cycle=q).ste_um
        err = 100 * np.abs(law.deflection(q, case.load.torque / law.base_radius) - s) / s
        print(f"0. ref: {n} positions ({law.cycle_ratio.size} in the table): the law against "
              f"the LTCA between them, max {err.max():.3f} %, mean {err.mean():.4f} %")


def cached_table(repeat):
    import numpy as np

    from fuzzygear.analysis.meshlaw import mesh_law
    from fuzzygear.case import load_case

    case = load_case(CASES / "ref.toml")
    mesh_law(case, _torques(case), 64)  # the coefficients, once
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        mesh_law(case, _torques(case), 64)
        times.append(time.perf_counter() - t)
    print(f"1. ref: a 64 x 16-torque table, both flanks, coefficients cached: median "
          f"{np.median(times):.3f} s (min {min(times):.3f}, {repeat} tables; target 1 s)")


def first_table():
    with tempfile.TemporaryDirectory() as cache:
        t = time.perf_counter()
        p = subprocess.run([sys.executable, "-c",
                            TABLE.format(case=str(CASES / "z25_47_relief.toml"))],
                           capture_output=True, text=True, check=True,
                           env=dict(os.environ, FUZZYGEAR_CACHE=cache))
        wall = time.perf_counter() - t
    out = json.loads(p.stdout.strip().splitlines()[-1])
    print(f"2. new pair z25_47_relief, its first 64 x 16-torque table, both flanks, with its "
          f"coefficients: {wall:.2f} s wall in a fresh process ({out['solve_s']:.2f} s after "
          f"the start)")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=10)
    args = ap.parse_args()
    interpolation_error()
    cached_table(args.repeat)
    first_table()


if __name__ == "__main__":
    main()
