"""The Harris map: peak-to-peak static transmission error against load torque for a set of
tip-relief amounts, the classic chart for choosing a relief (Harris, Proc. IMechE 172, 1958).
Units: torque N mm, relief mm, STE um.

Each relief is applied as a tip relief of that amount on both gears (``geometry.pinion`` and
``geometry.gear``), its start and shape as the case gives them; everything else is the case's.
Without relief the peak-to-peak grows with the load; a relief removes it at about the load
whose deflection the relief matches, where the curve for that relief has its minimum.
"""

from dataclasses import dataclass

import numpy as np

from ..case.build import build_model
from ..model import static_ste
from ..output.atomic import atomic_open


@dataclass(frozen=True)
class HarrisMap:
    """``peak_to_peak_um`` and ``mean_um`` are (reliefs, torques) arrays."""

    torques: np.ndarray
    reliefs: np.ndarray
    peak_to_peak_um: np.ndarray
    mean_um: np.ndarray
    design_torque: float

    def best_torque(self, i):
        """Torque (N mm) of the smallest peak-to-peak for relief ``i``."""
        return float(self.torques[int(np.argmin(self.peak_to_peak_um[i]))])


def harris_map(case, torques, reliefs, positions=None, solver="static",
               progress=None) -> HarrisMap:
    """Peak-to-peak and mean STE of ``case`` at every torque (N mm) for every tip relief
    (mm), by MUBOCO-PR's quasi-static solver (``solver = "static"``) or the loaded tooth
    contact analysis (``"ltca"``: one set of influence coefficients serves every relief and
    torque); ``progress((i, j))`` after each (relief i, torque j)."""
    n = positions or case.solver.positions
    pp = np.zeros((len(reliefs), len(torques)))
    mean = np.zeros_like(pp)
    for i, r in enumerate(reliefs):
        relieved = case.with_values({"geometry.pinion.tip_relief": float(r),
                                     "geometry.gear.tip_relief": float(r)})
        model = build_model(relieved)
        if solver == "ltca":
            from ..case.build import ltca_model
            from ..ltca import ltca_ste

            model = ltca_model(relieved, model)
        for j, t in enumerate(torques):
            if solver == "ltca":
                s = ltca_ste(_loaded(model, t), n)
            else:
                s = static_ste(_loaded(model, t), n, case.solver.xtol, case.solver.max_iter)
            pp[i, j], mean[i, j] = np.ptp(s.ste_um), s.ste_um.mean()
            if progress is not None:
                progress((i, j))
    return HarrisMap(np.asarray(torques, float), np.asarray(reliefs, float), pp, mean,
                     float(case.load.torque))


def _loaded(model, torque):
    from dataclasses import replace

    return replace(model, torque=float(torque))


def write_harris_csv(hm: HarrisMap, path):
    """``harris.csv``: one row per relief and torque."""
    import csv

    with atomic_open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["tip_relief_mm", "torque_Nmm", "ste_pp_um", "ste_mean_um"])
        for i, r in enumerate(hm.reliefs):
            for j, t in enumerate(hm.torques):
                w.writerow([f"{r:.6g}", f"{t:.8g}", f"{hm.peak_to_peak_um[i, j]:.8g}",
                            f"{hm.mean_um[i, j]:.8g}"])
    return path


def plot_harris(hm: HarrisMap, ax=None):
    """Peak-to-peak STE against torque, one curve per relief, the design torque marked."""
    from ..output.figures import _axes, _legend_outside

    ax = _axes(ax, (8, 4.5))
    for i, r in enumerate(hm.reliefs):
        ax.plot(1e-3 * hm.torques, hm.peak_to_peak_um[i], "o-", ms=3,
                label=f"tip relief {1e3 * r:g} µm")
    ax.axvline(1e-3 * hm.design_torque, color="k", ls=":", label="design torque")
    ax.set_xlabel("load torque (N m)")
    ax.set_ylabel("peak-to-peak STE (µm)")
    ax.set_ylim(0, None)
    _legend_outside(ax)
    return ax
