"""The two dynamic models' sweeps side by side (issue 32; docs/guide/mesh.md's figure):

    python bench/compare_meshdynamics.py [--speeds 150:500:15] [--law-speeds 150:500:71]
        [--out docs/figures/mesh_dynamics.png]

On the reference pair (``examples/paper.toml``) and on it with a 4 um tip relief, the FE's
Harris optimum (``validation/cases/ref_relief4.toml``): the periodic sweep of MUBOCO-PR
(``continuation.periodic_sweep``, the case's k_phi and k_con) and of the mesh-law model on the
LTCA's law (``analysis.meshdynamics``), the DTE peak-to-peak of every steady state against
speed (log scale), stable states joined, unstable ones open circles. Prints each sweep's wall
time and its largest stable DTE; the times are of a shared machine unless it is quiet.
"""

import argparse
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
CASES = {"reference pair (examples/paper.toml)": ROOT / "examples" / "paper.toml",
         "tip relief 4 µm, its optimum (validation/cases/ref_relief4.toml)":
         ROOT / "validation" / "cases" / "ref_relief4.toml"}


def _speeds(text):
    a, b, n = text.split(":")
    return np.linspace(float(a), float(b), int(n))


def sweeps(path, speeds, law_speeds):
    """(MUBOCO-PR's sweep, the law's sweep, their wall times s, the law's build time s)."""
    from fuzzygear.analysis.meshdynamics import law_dynamics, law_sweep
    from fuzzygear.case import build_model, dynamic_settings, load_case
    from fuzzygear.model.continuation import periodic_sweep

    case = load_case(path)
    t = time.perf_counter()
    muboco = periodic_sweep(build_model(case), speeds, dynamic_settings(case))
    t_muboco = time.perf_counter() - t
    t = time.perf_counter()
    dyn = law_dynamics(case)
    t_law = time.perf_counter() - t
    t = time.perf_counter()
    law = law_sweep(dyn, law_speeds)
    return muboco, law, (t_muboco, time.perf_counter() - t), t_law, dyn


def _plot(ax, res, colour, label):
    ok = res.converged
    for stable, style in ((True, "-"), (False, "none")):
        sel = ok & (res.stable == stable)
        for b in np.unique(res.branch[sel]):
            m = sel & (res.branch == b)
            ax.plot(res.speeds[m], res.dte_pp[m], style if stable else "none", color=colour,
                    marker="." if stable else "o", mfc=colour if stable else "none",
                    label=label if stable and b == 0 else None, lw=1)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--speeds", default="150:500:15", help="MUBOCO-PR's speeds, rad/s")
    ap.add_argument("--law-speeds", default="150:500:71", help="the mesh law's, rad/s")
    ap.add_argument("--out", default=str(ROOT / "docs" / "figures" / "mesh_dynamics.png"))
    args = ap.parse_args()
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), sharey=False)
    for ax, (title, path) in zip(axes, CASES.items(), strict=True):
        mub, law, (tm, tl), tb, dyn = sweeps(path, _speeds(args.speeds), _speeds(args.law_speeds))
        _plot(ax, mub, "tab:blue", "MUBOCO-PR (pseudo-rigid teeth)")
        _plot(ax, law, "tab:red", "mesh law (LTCA)")
        for res, name, sec in ((mub, "MUBOCO-PR", tm), (law, "mesh law", tl)):
            st = res.converged & res.stable
            i = int(np.flatnonzero(st)[np.argmax(res.dte_pp[st])])
            low = res.dte_pp[st & (res.speeds == res.speeds.min())]
            print(f"{path.name} {name}: {np.unique(res.speeds).size} speeds in {sec:.3g} s; "
                  f"largest stable DTE {res.dte_pp[i]:.4g} um p-p at {res.speeds[i]:.4g} rad/s; "
                  f"at {res.speeds.min():.4g} rad/s {low.min():.4g} um; folds "
                  f"{', '.join(f'{f:.5g}' for f in res.folds) or 'none'}")
        print(f"{path.name}: the law built in {tb:.3g} s; resonance sqrt(k/m_e) "
              f"{dyn.cycle_map.natural_frequency / dyn.cycle_map.z1:.5g} rad/s pinion speed, "
              f"damping {100 * dyn.ratio:.3g} %")
        ax.set_title(title, fontsize=9)
        ax.set_xlabel("pinion speed (rad/s)")
        ax.set_ylabel("DTE peak-to-peak (µm)")
        ax.set_yscale("log")  # the upper branches reach the backlash, the peaks 1 to 10 um
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(args.out, dpi=120)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
