"""The mesh law's outputs (``analysis.meshlaw``): ``mesh_law.csv``, ``mesh_law.nc`` (an xarray
Dataset, dims cycle_ratio x torque) and ``mesh_law.png``; its band from a fuzzy study
(``analysis.meshlaw_fuzzy``): ``fuzzy_mesh.csv``, ``fuzzy_mesh.nc`` and ``fuzzy_mesh.png``.
Units: torque N mm, force N, deflection and TE um, stiffness N/um.
"""

import numpy as np

from ..output.atomic import atomic_open, atomic_path
from .meshlaw import MeshLaw, case_stiffness


def write_mesh_csv(law: MeshLaw, path):
    """``mesh_law.csv``: one row per position and torque."""
    import csv

    with atomic_open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["cycle_ratio", "torque_Nmm", "flank", "te_um", "deflection_um", "force_N",
                    "stiffness_N_per_um"])
        flank = law.flank
        for p, c in enumerate(law.cycle_ratio):
            for j, t in enumerate(law.torque):
                w.writerow([f"{c:.10g}", f"{t:.10g}", flank[j], f"{law.te_um[p, j]:.10g}",
                            f"{law.deflection_um[p, j]:.10g}", f"{law.force_N[j]:.10g}",
                            f"{law.stiffness[p, j]:.10g}"])
    return path


def mesh_dataset(law: MeshLaw):
    """The law's tables as an ``xarray.Dataset`` (dims cycle_ratio x torque)."""
    import xarray as xr

    dims = ("cycle_ratio", "torque")
    return xr.Dataset(
        {"deflection": (dims, law.deflection_um, {
            "units": "um", "long_name": "mesh deflection along the line of action (TE from "
            "the rigid drive flanks' contact; the coast flank's elastic part is deflection + "
            "normal_backlash_um)"}),
         "te": (dims, law.te_um, {"units": "um", "long_name": "loaded transmission error"}),
         "stiffness": (dims, law.stiffness, {
             "units": "N/um", "long_name": "local mesh stiffness dF/ddelta (monotone cubic)"}),
         "pairs": (dims, law.pairs.astype(np.int8), {"long_name": "tooth pairs in contact"}),
         "contact_change": (dims, law.contact_change.astype(np.int8), {
             "long_name": "1 where the contacts differ from those at the flank's next lighter "
             "load: a pair comes in or loses contact between them (a kink in the law)"}),
         "force": (("torque",), law.force_N, {
             "units": "N", "long_name": "force along the line of action, torque / rb2"}),
         "flank": (("torque",), law.flank.astype(str)),
         "onset": (("cycle_ratio", "side"), law.onset_um, {
             "units": "um", "long_name": "deflection where each flank's contact begins "
             "(force 0 between)"})},
        coords={"cycle_ratio": ("cycle_ratio", law.cycle_ratio, {
                    "units": "1", "long_name": "mesh cycle ratio: j / equally_spaced_positions "
                    "and where the contacts change or the STE curves (not equally spaced)"}),
                "torque": ("torque", law.torque, {"units": "N mm"}),
                "side": ("side", ["coast", "drive"])},
        attrs={"title": "fuzzygear mesh law F(cycle_ratio, deflection)", "solver": law.solver,
               "units": "mm, N inside; tables in N, um", "normal_backlash_um": law.backlash_um,
               "base_radius_driven_mm": law.base_radius, "case_torque_Nmm": law.case_torque,
               "equally_spaced_positions": int(law.positions)})


def write_mesh_dataset(law: MeshLaw, path):
    """``mesh_law.nc`` (netCDF-4, read by ``xarray.open_dataset``)."""
    with atomic_path(path) as tmp:
        mesh_dataset(law).to_netcdf(tmp, engine="netcdf4")
    return path


def plot_mesh_law(law: MeshLaw):
    """Left: F against delta at four positions, the table's points marked, the backlash
    between the flanks; right: the local stiffness over the cycle at the case's torque."""
    from ..output.figures import subplots

    fig, (left, right) = subplots(1, 2, figsize=(11, 4.2))
    lo = min(law.deflection_um.min(), law.onset_um.min())
    d = np.linspace(lo - 1.0, law.deflection_um.max() + 1.0, 600)
    for c in (0.0, 0.25, 0.5, 0.75):
        p = int(np.argmin(np.abs(law.cycle_ratio - c)))
        (line,) = left.plot(d, law.force(law.cycle_ratio[p], d), lw=1,
                            label=f"c = {law.cycle_ratio[p]:.3g}")
        left.plot(law.deflection_um[p], law.force_N, "o", ms=3, color=line.get_color())
    left.axhline(0.0, color="k", lw=0.5)
    left.set_xlabel("mesh deflection δ (µm)")
    left.set_ylabel("mesh force F (N)")
    left.legend(fontsize=7)
    k = case_stiffness(law)
    right.plot(np.arange(law.positions) / law.positions, k, "o-", ms=3)
    right.set_xlabel("mesh cycle ratio")
    right.set_ylabel("local mesh stiffness (N/µm)")
    right.set_title(f"at {law.case_torque:g} N mm ({law.solver})", fontsize=9)
    right.set_ylim(0, None)
    return fig


def _cell(v):
    return f"{v:.10g}" if np.isfinite(v) else ""


def write_fuzzy_mesh(band, folder):
    """``fuzzy_mesh.csv`` (a row a position and membership level: the intervals of the local
    stiffness and the loaded TE there, and of the mean stiffness, the same on each row of a
    level; empty where not computed) and ``fuzzy_mesh.nc`` (the same as arrays, with units,
    and each parameter's influence) of a ``meshlaw_fuzzy.FuzzyMesh``."""
    import csv

    lo, up = band.lower, band.upper
    with atomic_open(folder / "fuzzy_mesh.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["cycle_ratio", "mu", "stiffness_lower_N_per_um", "stiffness_upper_N_per_um",
                    "te_lower_um", "te_upper_um", "mean_stiffness_lower_N_per_um",
                    "mean_stiffness_upper_N_per_um"])
        for p, c in enumerate(band.cycle_ratio):
            for j, mu in enumerate(band.mu):
                w.writerow([f"{c:.6f}", f"{mu:.6g}"] + [_cell(v) for v in (
                    lo["stiffness"][j, p], up["stiffness"][j, p], lo["te"][j, p],
                    up["te"][j, p], lo["mean_stiffness"][j], up["mean_stiffness"][j])])
    with atomic_path(folder / "fuzzy_mesh.nc") as tmp:
        fuzzy_mesh_dataset(band).to_netcdf(tmp, engine="netcdf4")
    return folder / "fuzzy_mesh.csv"


def fuzzy_mesh_dataset(band):
    """The band as an ``xarray.Dataset`` (dims mu x cycle_ratio; influences x parameter)."""
    import xarray as xr

    words = {"mean_stiffness": "mean local mesh stiffness over the cycle at the case's torque",
             "stiffness": "local mesh stiffness dF/ddelta at the case's torque",
             "te": "loaded transmission error at the case's torque (the law's deflection "
                   "carrying its load)"}
    data = {}
    for q, long in words.items():
        dims = ("mu",) if q == "mean_stiffness" else ("mu", "cycle_ratio")
        for side, arr in (("lower", band.lower[q]), ("upper", band.upper[q])):
            data[f"{q}_{side}"] = (dims, arr, {"units": band.UNITS[q],
                                               "long_name": f"{long}, {side} end of the cut"})
    for method, by_name in band.influence.items():
        names = list(by_name)
        for q in words:
            dims = ("parameter",) if q == "mean_stiffness" else ("parameter", "cycle_ratio")
            data[f"influence_{method}_{q}"] = (dims, np.array([
                np.squeeze(by_name[n][q]) for n in names]), {"units": "1"})
    return xr.Dataset(
        data, coords={"mu": band.mu, "parameter": list(band.names),
                      "cycle_ratio": ("cycle_ratio", band.cycle_ratio, {"units": "1"}),
                      "torque": ("torque", band.torques, {"units": "N mm"})},
        attrs={"title": "fuzzygear mesh law band (fuzzy study)", "solver": band.solver,
               "case_torque_Nmm": band.case_torque, "evaluations": int(band.evaluations),
               "incomplete_levels": int(np.sum(band.incomplete))})


def plot_fuzzy_mesh(band):
    """The band of the local stiffness (left) and of the loaded TE (right) over the cycle at
    the case's torque: each membership level's, darker for higher levels, the crisp line."""
    from ..output.figures import subplots

    fig, axes = subplots(1, 2, figsize=(11, 4.2))
    c = band.cycle_ratio
    for ax, q, label in ((axes[0], "stiffness", "local mesh stiffness (N/µm)"),
                         (axes[1], "te", "loaded TE (µm)")):
        for j, mu in enumerate(band.mu[:-1]):
            ax.fill_between(c, band.lower[q][j], band.upper[q][j], color="C0",
                            alpha=0.12 + 0.5 * mu, lw=0,
                            label="support (µ = 0), darker: higher µ" if j == 0 else None)
        ax.plot(c, band.crisp(q), "-", color="C3", lw=1.2, label="crisp")
        ax.set_xlabel("mesh cycle ratio")
        ax.set_ylabel(label)
        ax.legend(fontsize=8)
    lo, up = band.lower["mean_stiffness"][0], band.upper["mean_stiffness"][0]
    axes[0].set_title(f"at {band.case_torque:g} N mm ({band.solver}); mean: support "
                      f"[{lo:.5g}, {up:.5g}], crisp {band.crisp('mean_stiffness'):.5g} N/µm",
                      fontsize=9)
    return fig
