"""Comparing MUBOCO-PR with the FE reference, and identifying its stiffnesses from it."""

from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares

from ..config import CaseConfig, build_model
from ..model import static_ste

# identifiable parameters: config path, and whether it is fitted on a log scale
PARAMETERS = {
    "k_phi": ("model.tooth.k_phi", True),
    "k_con": ("model.contact.k_con", True),
    "joint": ("model.tooth.joint_radius_offset", False),
}


def model_ste_um(case: CaseConfig, cycle, values=None):
    case = case.with_values(values) if values else case
    return static_ste(build_model(case), cycle=np.asarray(cycle, float)).ste_um


def differences(model_um, fem_um):
    """Mean, peak-to-peak and RMS differences (model - FE), um."""
    d = np.asarray(model_um) - np.asarray(fem_um)
    return {"mean": float(np.mean(model_um) - np.mean(fem_um)),
            "peak_to_peak": float(np.ptp(model_um) - np.ptp(fem_um)),
            "rms": float(np.sqrt(np.mean(d**2)))}


def share_differences(model_shares, fem_shares):
    """RMS difference of the load shares (model - FE) over the pairs and positions where either
    model loads the pair; shares given as {pair k: (N,) array} at the same cycle ratios."""
    d = []
    for k in set(model_shares) | set(fem_shares):
        a, b = model_shares.get(k), fem_shares.get(k)
        a = np.zeros_like(b) if a is None else a
        b = np.zeros_like(a) if b is None else b
        on = (a > 0) | (b > 0)
        d.append((a - b)[on])
    d = np.concatenate(d)
    return float(np.sqrt(np.mean(d**2))) if d.size else 0.0


@dataclass(frozen=True)
class Identification:
    names: tuple
    initial: dict
    identified: dict
    rms_before: float  # um
    rms_after: float   # um
    model_um: np.ndarray


def identify(case: CaseConfig, cycle, fem_um, which=("k_phi",)) -> Identification:
    """Least squares on the STE over the mesh cycle: the parameters in ``which`` (of
    ``PARAMETERS``) that make MUBOCO-PR match the FE STE."""
    paths = [PARAMETERS[w][0] for w in which]
    logs = [PARAMETERS[w][1] for w in which]
    from ..config import leaf_paths

    leaves = leaf_paths(case)
    x0 = np.array([np.log(leaves[p]) if lg else leaves[p] for p, lg in
                   zip(paths, logs, strict=True)])

    def values(x):
        return {p: float(np.exp(v) if lg else v) for p, v, lg in zip(paths, x, logs, strict=True)}

    def residual(x):
        return model_ste_um(case, cycle, values(x)) - fem_um

    lo = [x - 3.0 if lg else -5.0 for x, lg in zip(x0, logs, strict=True)]
    hi = [x + 3.0 if lg else 5.0 for x, lg in zip(x0, logs, strict=True)]
    sol = least_squares(residual, x0, bounds=(lo, hi), x_scale="jac")
    r0 = residual(x0)
    return Identification(tuple(paths), values(x0), values(sol.x),
                          float(np.sqrt(np.mean(r0**2))), float(np.sqrt(np.mean(sol.fun**2))),
                          sol.fun + np.asarray(fem_um))
