"""Benchmark: two builds of the model's kernels in one process, run in turns, on the
reference case's STE: 96 models of differing laws, joints and torques through
``static_ste_batch`` (a study's entry point) and one curve through ``static_ste``.

On a machine whose speed drifts (this one's by up to 2x within minutes), separate runs of
``bench_ste.py`` cannot tell a 1.3x change from the drift; alternating two builds within one
process can. Prints each build's best time per curve, the ratio of the bests and the median
of the paired ratios, and whether the two builds' outputs are the same bit for bit.

    python bench/bench_kernels.py OLD.so NEW.so [ROUNDS]

A build of an older revision: ``git worktree add /tmp/old REV``, then in /tmp/old
``python -c "from pathlib import Path; import sysconfig; from fuzzygear.model import aot;
aot.build(aot.HERE, aot.HERE / (aot.module_name() + sysconfig.get_config_var('EXT_SUFFIX')))"``
(with ``PYTHONPATH=/tmp/old/src``). The builds must share ``solve_curve``'s signature.
"""

import importlib.util
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from fuzzygear.case import build_model, load_case
from fuzzygear.model import statics

PAPER = Path(__file__).resolve().parents[1] / "examples" / "paper.toml"


def load(path):
    spec = importlib.util.spec_from_file_location(Path(path).name.split(".")[0], path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod.solve_curve


def roomy_workspace(npos, nk, sets=1):
    # room for either build's scratch: three matrices and three index rows
    work = list(WORKSPACE(npos, nk, sets))
    n = 2 * nk + 2
    work[5], work[6] = np.zeros((3, n, n)), np.zeros((3, n), dtype=np.int64)
    return tuple(work)


WORKSPACE = statics.workspace


def main():
    builds = [load(p) for p in sys.argv[1:3]]
    rounds = int(sys.argv[3]) if len(sys.argv) > 3 else 20
    current = [builds[0]]
    statics.workspace = roomy_workspace
    statics.kernel = lambda name: (current[0], True)
    model = build_model(load_case(PAPER))
    models = [replace(model, tooth=replace(model.tooth, k_phi=k, joint_radius_offset=o), torque=t)
              for k in np.linspace(0.8e7, 1.5e7, 8) for t in np.linspace(8e4, 1.2e5, 4)
              for o in (-0.5, 0.0, 0.5)]
    out = []
    for b in builds:
        current[0] = b
        out.append(statics.static_ste_batch(models, 64))
    print("outputs the same bit for bit:", np.array_equal(out[0], out[1]))
    for label, fn, per in (("static_ste_batch, 96 models", lambda: statics.static_ste_batch(
            models, 64), len(models)), ("static_ste, one curve", lambda: [
            statics.static_ste(model, 64) for _ in range(20)], 20)):
        times = np.zeros((rounds, 2))
        for r in range(rounds):
            for i, b in enumerate(builds):
                current[0] = b
                t0 = time.perf_counter()
                fn()
                times[r, i] = (time.perf_counter() - t0) / per
        best = times.min(axis=0)
        print(f"{label}: {best[0] * 1e3:.3f} -> {best[1] * 1e3:.3f} ms a curve, "
              f"{best[0] / best[1]:.2f}x (median of the paired ratios "
              f"{np.median(times[:, 0] / times[:, 1]):.2f}x)")


if __name__ == "__main__":
    main()
