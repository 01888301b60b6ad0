"""What a speed sweep of periodic steady states writes: ``sweep.csv`` (a row a steady state,
with its branch and stability) and ``sweep.png`` (the branches against the mesh frequency,
unstable dashed, the jumps marked); speeds in rad/s, DTE in um."""

import csv

import numpy as np

from .atomic import atomic_open
from .figures import subplots

COLUMNS = ["speed_rad_s", "mesh_frequency_rad_s", "branch", "stable", "converged",
           "dte_pp_um", "dte_rms_um", "mesh_force_factor", "max_floquet_multiplier", "steps",
           "resolution"]


def write_branches_csv(res, path):
    """``sweep.csv`` of a ``model.continuation.PeriodicSweep``: one row a steady state (a
    speed repeats where states coexist), ``branch`` 0 for the lowest DTE at that speed, 1 the
    next...; a speed where none converged has ``converged`` 0, branch -1 and no values;
    ``steps`` the steps a mesh cycle the state was solved at, ``resolution`` its numbers'
    largest relative change from half as many (``model.resolution``)."""
    with atomic_open(path, "w", newline="") as fh:
        wr = csv.writer(fh)
        wr.writerow(COLUMNS)
        for i in range(res.speeds.size):
            vals = [res.dte_pp[i], res.dte_rms[i], res.force_factor[i], res.max_multiplier[i]]
            steps = "" if res.steps is None else int(res.steps[i])
            change = np.nan if res.resolution is None else res.resolution[i]
            wr.writerow([f"{res.speeds[i]:.8g}", f"{res.mesh_frequency[i]:.8g}",
                         int(res.branch[i]), int(res.stable[i]), int(res.converged[i])]
                        + [f"{v:.8g}" if np.isfinite(v) else "" for v in vals]
                        + [steps, f"{change:.3g}" if np.isfinite(change) else ""])
    return path


def figure_branches(res, natural_frequency=None):
    """DTE peak-to-peak (above) and the mesh-force factor (below) against the mesh frequency:
    the traced curve (stable solid, unstable dashed), the run-up's and run-down's states
    joined (grey), each steady state at a requested speed
    (filled: stable, open: unstable) and the folds, where a run-up or run-down jumps."""
    fig, (a, b) = subplots(2, 1, figsize=(8, 6), sharex=True)
    z1 = res.z1
    if res.path.size:
        _curve(a, z1 * res.path[:, 0], res.path[:, 1], res.path[:, 2].astype(bool))
    if res.passes is not None:
        f = z1 * res.passes[:, 0]
        a.plot(f, res.passes[:, 1], "-", lw=0.8, color="0.55", label="run-up")
        a.plot(f, res.passes[:, 2], ":", lw=1.0, color="0.35", label="run-down")
    ok = res.converged
    for ax, y, label in ((a, res.dte_pp, "DTE peak-to-peak (µm)"),
                         (b, res.force_factor, "dynamic mesh-force factor")):
        f = res.mesh_frequency
        st = ok & res.stable
        un = ok & ~res.stable
        ax.plot(f[st], y[st], "o", ms=4, color="C0", label="stable")
        ax.plot(f[un], y[un], "o", ms=4, mfc="none", color="C3", label="unstable")
        for w in res.folds:
            ax.axvline(z1 * w, color="C2", ls="--", lw=0.8)
        if natural_frequency:
            ax.axvline(natural_frequency, color="k", ls=":", lw=0.8)
        ax.set_ylabel(label)
    if res.folds.size:
        a.plot([], [], color="C2", ls="--", lw=0.8, label="fold (jump)")
    b.set_xlabel("mesh frequency z1 omega1 (rad/s)")
    a.legend(fontsize=8, loc="upper left")
    return fig


def _curve(ax, f, y, stable):
    """The traced curve, split where its stability changes: solid stable, dashed not."""
    start = 0
    for i in range(1, f.size + 1):
        if i == f.size or stable[i] != stable[start]:
            seg = slice(start, min(i + 1, f.size))
            ax.plot(f[seg], y[seg], "-" if stable[start] else "--", lw=1.0,
                    color="C0" if stable[start] else "C3")
            start = i


FUZZY_COLUMNS = ["speed_rad_s", "pass", "measure", "mu", "lower", "upper"]
MEASURES = ("dte_pp", "dte_rms", "force_factor")  # a fuzzy sweep's outputs at each speed
PASSES = ("run-up", "run-down")
MEASURE_UNITS = {"dte_pp": "um", "dte_rms": "um", "force_factor": "-"}
# a fuzzy sweep's scalars, one a run (``study.sweep.sweep_scalars``), and their units
SCALARS = ("jump_up_speed", "jump_down_speed", "resonance_speed", "peak_dte_pp")
SCALAR_UNITS = {"jump_up_speed": "rad/s", "jump_down_speed": "rad/s",
                "resonance_speed": "rad/s", "peak_dte_pp": "um"}


def write_fuzzy_sweep(res, folder):
    """``fuzzy_sweep.csv`` (a row a speed, pass, measure and membership level: the interval,
    empty where not computed) and ``fuzzy_sweep.nc`` (``sweep_dataset``) of a
    ``study.sweep.FuzzySweep``."""
    with atomic_open(folder / "fuzzy_sweep.csv", "w", newline="") as fh:
        wr = csv.writer(fh)
        wr.writerow(FUZZY_COLUMNS)
        for k, w in enumerate(res.speeds):
            for p, name in enumerate(PASSES):
                for m, measure in enumerate(MEASURES):
                    for j, mu in enumerate(res.mu):
                        lo, up = res.lower[j, p, m, k], res.upper[j, p, m, k]
                        wr.writerow([f"{w:.8g}", name, measure, f"{mu:.6g}"]
                                    + [f"{v:.8g}" if np.isfinite(v) else "" for v in (lo, up)])
    ds = sweep_dataset(res)
    with atomic_open(folder / "fuzzy_sweep.nc", "wb") as fh:
        fh.write(ds.to_netcdf())
    return folder / "fuzzy_sweep.csv"


def sweep_dataset(res):
    """The fuzzy sweep as an xarray Dataset: ``lower``, ``upper`` (mu, pass, measure, speed);
    each scalar's ``<name>_lower``, ``<name>_upper`` (mu) with its units; each parameter's
    influence, ``influence_<method>`` (parameter, pass, measure, speed) and
    ``scalar_influence_<method>`` (parameter, scalar), unit-free, NaN where undefined or
    not computed (``<...>_undefined`` says which)."""
    import xarray as xr

    coords = {"mu": res.mu, "pass": list(PASSES), "measure": list(MEASURES),
              "speed": ("speed", res.speeds, {"units": "rad/s"}), "scalar": list(SCALARS),
              "parameter": list(res.names)}
    dims = ("mu", "pass", "measure", "speed")
    data = {"lower": (dims, res.lower), "upper": (dims, res.upper)}
    for i, s in enumerate(SCALARS):
        for end in ("lower", "upper"):
            data[f"{s}_{end}"] = (("mu",), getattr(res, f"scalar_{end}")[:, i],
                                  {"units": SCALAR_UNITS[s], "long_name": _SCALAR_LONG[s]})
    for method, sh in res.influence.items():
        data[f"influence_{method}"] = (("parameter", *dims[1:]),
                                       np.array([sh.rho[n] for n in res.names]),
                                       {"units": "1", "long_name": _INFLUENCE_LONG[method]})
        data[f"influence_{method}_undefined"] = (dims[1:], sh.undefined.astype(np.int8))
    for method, sh in res.scalar_influence.items():
        data[f"scalar_influence_{method}"] = (("parameter", "scalar"),
                                              np.array([sh.rho[n] for n in res.names]),
                                              {"units": "1",
                                               "long_name": _INFLUENCE_LONG[method]})
        data[f"scalar_influence_{method}_undefined"] = (("scalar",),
                                                        sh.undefined.astype(np.int8))
    return xr.Dataset(data, coords=coords, attrs={
        "title": "fuzzygear fuzzy speed sweep (run-up and run-down, transformation method)",
        "units": "dte_pp, dte_rms: um; force_factor: 1; speeds rad/s",
        "evaluations": int(res.evaluations), "fingerprint": res.fingerprint,
        "incomplete_levels": int(np.sum(res.incomplete)),
        "influence_note": "NaN where <name>_undefined is 1 (no parameter moves the output) "
                          "or where the output is not computed (a run gave it as NaN)",
        "jump_note": "a jump speed is the midpoint of the two grid speeds between which the "
                     "pass jumps; the resonance speed a grid speed (docs/guide/dynamics.md)"})


_SCALAR_LONG = {"jump_up_speed": "run-up's jump: midpoint of its bracketing grid speeds",
                "jump_down_speed": "run-down's jump: midpoint of its bracketing grid speeds",
                "resonance_speed": "grid speed of the largest DTE peak-to-peak, either pass",
                "peak_dte_pp": "largest DTE peak-to-peak of either pass"}
_INFLUENCE_LONG = {"hanss": "Hanss degree of influence (normalised)",
                   "paper": "paper Eqs 7-9 ratio (derivatives in the parameters' units)",
                   "paper_unit_free": "paper Eqs 7-9 ratio, derivatives per interval width "
                                      "(unit-free)"}


def figure_fuzzy_sweep(res, z1):
    """The fuzzy DTE peak-to-peak against the mesh frequency (the paper's Fig 6 with speed on
    the abscissa): each membership level's band, darker for higher levels, the run-up's
    (blue) and the run-down's (red, where it differs), the crisp state's line."""
    fig, ax = subplots(1, 1, figsize=(8, 4.5))
    f = z1 * res.speeds
    for p, (name, colour) in enumerate(zip(PASSES, ("C0", "C3"), strict=True)):
        if p == 1 and np.allclose(res.lower[:, 1, 0], res.lower[:, 0, 0], equal_nan=True) \
                and np.allclose(res.upper[:, 1, 0], res.upper[:, 0, 0], equal_nan=True):
            continue
        for j, mu in enumerate(res.mu[:-1]):
            ax.fill_between(f, res.lower[j, p, 0], res.upper[j, p, 0], color=colour,
                            alpha=0.12 + 0.5 * mu, lw=0)
        ax.plot(f, res.lower[-1, p, 0], "-", color=colour, lw=1.2, label=f"{name}, crisp")
    ax.set_xlabel("mesh frequency z1 omega1 (rad/s)")
    ax.set_ylabel("DTE peak-to-peak (µm)")
    ax.legend(fontsize=8, loc="upper left")
    return fig
