"""The loaded tooth contact analysis' speed and memory, and its contact solver against two
well-kept QP solvers (run with nothing else on the machine):

    python bench/bench_ltca.py [--repeat 30]

1. A new pair's first 64-position curve, coefficients included, in a fresh process with an
   empty cache (``validation/cases/z25_47_relief.toml``: two gears of their own), wall and
   peak memory.
2. A 64-position curve with the coefficients cached, through the API (``ltca_ste``): the
   median over ``--repeat`` calls, for the reference pair and its relieved twin.
3. The whole validation matrix's LTCA from an empty cache (``fuzzygear validate``), wall and
   peak memory.
4. The contact problems of the reference pair's curve, with each contact's near field frozen
   at its solution, by this package's batched active-set method and by qpsolvers with daqp and
   quadprog (if installed): time a position and the largest force difference.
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


def _fresh(code, cache):
    """Run ``code`` in a new process with the cache folder ``cache``; its JSON line, its peak
    resident memory (MiB) and its wall time (s)."""
    t = time.perf_counter()
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                       env=dict(os.environ, FUZZYGEAR_CACHE=str(cache)), check=True)
    wall = time.perf_counter() - t
    return json.loads(p.stdout.strip().splitlines()[-1]), wall


FIRST = """
import json, resource, time
t = time.perf_counter()
from fuzzygear.case import load_case, ltca_model
from fuzzygear.ltca import ltca_ste
res = ltca_ste(ltca_model(load_case({case!r})), 64)
print(json.dumps({{"solve_s": time.perf_counter() - t, "mean": float(res.ste_um.mean()),
                  "peak_MiB": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
                  "child_MiB": resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024}}))
"""


def first_curve():
    with tempfile.TemporaryDirectory() as cache:
        out, wall = _fresh(FIRST.format(case=str(CASES / "z25_47_relief.toml")), cache)
    print(f"1. new pair z25_47_relief, first 64-position curve with its coefficients: "
          f"{wall:.2f} s wall in a fresh process ({out['solve_s']:.2f} s after the start; target "
          f"5 s), peak {out['peak_MiB']:.0f} MiB, its largest child (one gear's coefficients) "
          f"{out['child_MiB']:.0f} MiB")


def cached_curve(repeat):
    import numpy as np

    from fuzzygear.case import load_case, ltca_model
    from fuzzygear.ltca import ltca_ste

    for name in ("ref", "ref_relief"):
        model = ltca_model(load_case(CASES / f"{name}.toml"))
        ltca_ste(model, 64)
        times = []
        for _ in range(repeat):
            t = time.perf_counter()
            ltca_ste(model, 64)
            times.append(time.perf_counter() - t)
        print(f"2. {name}: a 64-position curve, coefficients cached: median "
              f"{1e3 * np.median(times):.2f} ms (min {1e3 * min(times):.2f}, {repeat} calls; "
              f"target 10 ms)")


def matrix():
    with tempfile.TemporaryDirectory() as cache:
        t = time.perf_counter()
        p = subprocess.run([sys.executable, "-c", "import resource, sys; "
                            "from fuzzygear.cli import main; sys.argv = ['fuzzygear', 'validate', "
                            f"{str(ROOT / 'validation')!r}]; main()"],
                           capture_output=True, text=True,
                           env=dict(os.environ, FUZZYGEAR_CACHE=cache, FUZZYGEAR_REPORT_PEAK="1"))
        wall = time.perf_counter() - t
    peak = [line for line in p.stderr.splitlines() if line.startswith("PEAK_KB")]
    own, kids = (int(v) / 1024 for v in peak[0].split()[1:]) if peak else (float("nan"),) * 2
    cases = sum(1 for line in p.stdout.splitlines()
                if "%" in line and line[:1].isalpha() and not line.startswith("worst")) // 2
    print(f"3. validation matrix ({cases} cases) from an empty cache, MUBOCO-PR and the LTCA: "
          f"{wall:.1f} s wall (target 60 s), peak {own:.0f} MiB, its largest child {kids:.0f} MiB")


def against_qp(repeat):
    import numpy as np

    from fuzzygear.case import load_case, ltca_model
    from fuzzygear.ltca import lcp, statics

    model = ltca_model(load_case(CASES / "ref.toml"))
    captured = {}
    real = lcp.solve

    def keep(C, g, arm, torque, near, tol=1e-9):
        F, beta, steps = real(C, g, arm, torque, near, tol)
        captured.update(C=C, g=g, arm=arm, torque=torque,
                        D=near(np.where(F > 0, F, abs(torque) / 70.0)), F=F)
        return F, beta, steps

    lcp.solve = keep
    try:
        statics.ltca_ste(model, 64)
    finally:
        lcp.solve = real
    C, g, arm, T, D = (captured[k] for k in ("C", "g", "arm", "torque", "D"))
    Cf = C + D[:, :, None] * np.eye(C.shape[1])
    P = g.shape[0]

    def frozen(F, where=None):
        return np.broadcast_to(D, F.shape)

    t = time.perf_counter()
    for _ in range(repeat):
        F_own, _, _ = lcp.solve(C, g, arm, T, frozen)
    own = (time.perf_counter() - t) / repeat / P
    print(f"4. {P} positions' contact problems (near field frozen), {g.shape[1]} candidates "
          f"at most: the batched active set {1e6 * own:.1f} us a position")
    try:
        import qpsolvers
    except ImportError:
        print("   qpsolvers not installed: pip install qpsolvers daqp quadprog to compare")
        return
    for solver in ("daqp", "quadprog"):
        if solver not in qpsolvers.available_solvers:
            print(f"   {solver}: not installed")
            continue
        worst, t = 0.0, time.perf_counter()
        for _ in range(max(1, repeat // 10)):
            for p in range(P):
                use = np.isfinite(g[p])
                H = Cf[p][np.ix_(use, use)]
                x = qpsolvers.solve_qp(H, g[p][use], A=arm[p][use][None, :], b=np.array([T]),
                                       lb=np.zeros(use.sum()), solver=solver)
                worst = max(worst, float(np.abs(x - F_own[p][use]).max()))
        per = (time.perf_counter() - t) / max(1, repeat // 10) / P
        print(f"   qpsolvers {solver}: {1e6 * per:.1f} us a position ({per / own:.1f}x), "
              f"forces within {worst:.2e} N of the active set's")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=30)
    args = ap.parse_args()
    first_curve()
    cached_curve(args.repeat)
    matrix()
    against_qp(args.repeat)


if __name__ == "__main__":
    main()
