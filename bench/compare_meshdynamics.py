"""The dynamic models' sweeps side by side (issue 32; docs/guide/mesh.md's figure):

    python bench/compare_meshdynamics.py [--speeds 150:500:15] [--law-speeds 150:500:71]
        [--identified-speeds 150:500:71] [--out docs/figures/mesh_dynamics.png]

On the reference pair (``examples/paper.toml``) and on it with a 4 um tip relief, the FE's
Harris optimum (``validation/cases/ref_relief4.toml``): the periodic sweep of MUBOCO-PR
(``continuation.periodic_sweep``) with the case's modal k_phi and k_con, of MUBOCO-PR
identified from the LTCA (k_phi, k_con and the joint radius fitted to its curves at 0.5, 1 and
1.5 times the load, ``analysis.identify``, as ``fuzzygear identify --from ltca --k-con --joint``
and ``validate --parameters ltca`` fit them, a fit at a bound of its search kept), and of the
mesh-law model on the LTCA's law (``analysis.meshdynamics``), the DTE peak-to-peak of every
steady state against speed (log scale), stable states joined, unstable ones open circles. The
identified model is damped as the law is (its mesh mode at the law's damping ratio, c_con 0):
the three models of a case are damped alike. Prints each sweep's wall time, its linear
resonance, folds and largest stable DTE; the times are of a shared machine unless it is quiet.
"""

import argparse
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
CASES = {"reference pair (examples/paper.toml)": ROOT / "examples" / "paper.toml",
         "tip relief 4 µm, its optimum (validation/cases/ref_relief4.toml)":
         ROOT / "validation" / "cases" / "ref_relief4.toml"}
STYLE = {"MUBOCO-PR": ("tab:blue", "MUBOCO-PR, modal k_phi, k_con"),
         "MUBOCO-PR identified": ("tab:green", "MUBOCO-PR identified from the LTCA"),
         "mesh law": ("tab:red", "mesh law (LTCA)")}


def _speeds(text):
    a, b, n = text.split(":")
    return np.linspace(float(a), float(b), int(n))


def identified(case, ratio):
    """MUBOCO-PR of ``case`` identified from the LTCA (k_phi, k_con, joint), its mesh mode
    damped at ``ratio`` of critical; and the ``Identification``."""
    from fuzzygear.analysis.identify import identify_curves, ltca_curves, with_values
    from fuzzygear.case import build_model
    from fuzzygear.model import DampingTarget

    model = build_model(case)
    fit = identify_curves(model, ltca_curves(case), ("k_phi", "k_con", "joint"),
                          keep_bounds=True)
    model = with_values(model, fit.identified)
    body = model.damping.body_ratio if model.damping is not None else 0.0
    model = replace(model, contact=replace(model.contact, c_con=0.0),
                    damping=DampingTarget(ratio, body))
    return model, fit


def sweeps(path, speeds, law_speeds, identified_speeds):
    """{model name: (its sweep, wall time s, linear resonance rad/s pinion speed)}, the law's
    build time s, the law's model and the identification."""
    from fuzzygear.analysis.meshdynamics import law_dynamics, law_sweep
    from fuzzygear.case import build_model, dynamic_settings, load_case
    from fuzzygear.model.continuation import periodic_sweep
    from fuzzygear.model.sweep import mesh_properties, tangent_stiffness

    case = load_case(path)
    ds = dynamic_settings(case)
    t = time.perf_counter()
    dyn = law_dynamics(case)
    t_law = time.perf_counter() - t
    ident, fit = identified(case, dyn.ratio)
    out = {}
    for name, model, w in (("MUBOCO-PR", build_model(case), speeds),
                           ("MUBOCO-PR identified", ident, identified_speeds)):
        k, m = tangent_stiffness(model), mesh_properties(model, ds)[1]
        t = time.perf_counter()
        res = periodic_sweep(model, w, ds)
        out[name] = (res, time.perf_counter() - t,
                     np.sqrt(k / m) / model.mesh_pair.pinion.teeth)
    t = time.perf_counter()
    res = law_sweep(dyn, law_speeds)
    cm = dyn.cycle_map
    out["mesh law"] = (res, time.perf_counter() - t, cm.natural_frequency / cm.z1)
    return out, t_law, dyn, fit


def _plot(ax, res, colour, label):
    ok = res.converged
    for stable, style in ((True, "-"), (False, "none")):
        sel = ok & (res.stable == stable)
        for b in np.unique(res.branch[sel]):
            m = sel & (res.branch == b)
            ax.plot(res.speeds[m], res.dte_pp[m], style if stable else "none", color=colour,
                    marker="." if stable else "o", mfc=colour if stable else "none",
                    label=label if stable and b == 0 else None, lw=1)


def _report(path, name, res, sec, resonance):
    st = res.converged & res.stable
    i = int(np.flatnonzero(st)[np.argmax(res.dte_pp[st])])
    at = {w: res.dte_pp[st & (res.speeds == w)] for w in (res.speeds.min(), res.speeds.max())}
    ends = "; ".join(f"at {w:.4g} rad/s {v.min():.4g} to {v.max():.4g} um" if v.size else
                     f"at {w:.4g} rad/s none stable" for w, v in at.items())
    # the run-up from rest: at each speed the smallest stable state (the branch without
    # back-flank impacts), its peak the resonance's
    w = np.unique(res.speeds[st])
    low = np.array([res.dte_pp[st & (res.speeds == x)].min() for x in w])
    print(f"{path.name} {name}: {np.unique(res.speeds).size} speeds in {sec:.3g} s; linear "
          f"resonance {resonance:.5g} rad/s; largest stable DTE {res.dte_pp[i]:.4g} um p-p at "
          f"{res.speeds[i]:.4g} rad/s; lower branch's peak {low.max():.4g} um at "
          f"{w[np.argmax(low)]:.4g} rad/s; {ends}; folds "
          f"{', '.join(f'{f:.5g}' for f in res.folds) or 'none'}")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--speeds", default="150:500:15", help="MUBOCO-PR's speeds, rad/s")
    ap.add_argument("--law-speeds", default="150:500:71", help="the mesh law's, rad/s")
    # the identified model's resonance is the law's: the law's grid finds its fold and peak
    ap.add_argument("--identified-speeds", default="150:500:71",
                    help="the identified MUBOCO-PR's, rad/s")
    ap.add_argument("--out", default=str(ROOT / "docs" / "figures" / "mesh_dynamics.png"))
    args = ap.parse_args()
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.4), sharey=False)
    for ax, (title, path) in zip(axes, CASES.items(), strict=True):
        runs, tb, dyn, fit = sweeps(path, _speeds(args.speeds), _speeds(args.law_speeds),
                                    _speeds(args.identified_speeds))
        print(f"{path.name}: identified from the LTCA " + ", ".join(
            f"{p} {v:.5g}" for p, v in fit.identified.items())
            + f" (RMS {fit.rms_before:.4f} -> {fit.rms_after:.4f} um"
            + (f"; at a bound: {', '.join(f'{p} {s}' for p, s in fit.at_bound)}"
               if fit.at_bound else "") + ")")
        for name, (res, sec, resonance) in runs.items():
            _plot(ax, res, *STYLE[name])
            _report(path, name, res, sec, resonance)
        print(f"{path.name}: the law built in {tb:.3g} s; damping {100 * dyn.ratio:.3g} % "
              f"({dyn.ratio_source})")
        ax.set_title(title, fontsize=9)
        ax.set_xlabel("pinion speed (rad/s)")
        ax.set_ylabel("DTE peak-to-peak (µm)")
        ax.set_yscale("log")  # the upper branches reach the backlash, the peaks 1 to 10 um
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(args.out, dpi=120)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
