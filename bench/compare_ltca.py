"""The LTCA's cached 64-position curves of this checkout against another's, interleaved in one
run (two worker processes taking turns, so that a machine's drift falls on both alike):

    git worktree add --detach /tmp/before REV   # the code to compare with
    python bench/compare_ltca.py /tmp/before/src [--rounds 15]

Prints, for ``validation/cases/ref.toml`` and ``ref_relief.toml``, each side's min and median
time of a curve (``ltca_ste(model, 64)``, coefficients cached) and their ratio (new / old).
The other checkout's AOT kernel module is looked up like this one's (copy the ``.so`` of
``src/fuzzygear/model`` into it, or numba compiles it on the first call, outside the timing).
"""

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
CASES = ("ref", "ref_relief")
WORKER = r"""
import json, sys, time
from fuzzygear.case import load_case, ltca_model
from fuzzygear.ltca import ltca_ste
models = {n: ltca_model(load_case(f"%s/validation/cases/{n}.toml")) for n in %r}
for m in models.values():
    ltca_ste(m, 64)
print("ready", flush=True)
for _ in sys.stdin:
    out = {}
    for n, m in models.items():
        out[n] = []
        for _ in range(10):
            t = time.perf_counter()
            ltca_ste(m, 64)
            out[n].append(time.perf_counter() - t)
    print(json.dumps(out), flush=True)
"""


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("before", help="the other checkout's src folder")
    ap.add_argument("--rounds", type=int, default=15)
    a = ap.parse_args()
    procs = {}
    with tempfile.TemporaryDirectory() as tmp:
        for side, src in (("before", a.before), ("this", str(ROOT / "src"))):
            env = dict(os.environ, PYTHONPATH=src, FUZZYGEAR_CACHE=f"{tmp}/{side}")
            p = subprocess.Popen([sys.executable, "-c", WORKER % (ROOT, CASES)], text=True,
                                 stdin=subprocess.PIPE, stdout=subprocess.PIPE, env=env)
            if p.stdout.readline().strip() != "ready":
                raise SystemExit(f"the {side} worker did not start")
            procs[side] = p
        times = {side: {n: [] for n in CASES} for side in procs}
        for _ in range(a.rounds):
            for side, p in procs.items():
                p.stdin.write("go\n")
                p.stdin.flush()
                for n, t in json.loads(p.stdout.readline()).items():
                    times[side][n] += t
        for p in procs.values():
            p.stdin.close()
            p.wait()
    for n in CASES:
        b, t = (1e3 * np.array(times[s][n]) for s in ("before", "this"))
        print(f"{n}: a 64-position curve, cached: before min {b.min():.2f} median "
              f"{np.median(b):.2f} ms, this min {t.min():.2f} median {np.median(t):.2f} ms; "
              f"this / before {np.median(t) / np.median(b):.3f} (medians), "
              f"{t.min() / b.min():.3f} (mins), {b.size} curves each")


if __name__ == "__main__":
    main()
