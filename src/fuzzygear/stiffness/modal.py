"""Analytic values behind the modal MUBOCO-PR parameters (mm, N, rad).

* k_con: the Hertzian line-contact stiffness, and the Weber-Banaschek secant stiffness at the
  nominal load at the pitch point (``hertz``, with the formulas and their sources).
* Single-tooth-pair stiffness c' and mesh stiffness c_gamma of ISO 6336-1:2006 method B
  (``iso6336``), in N/(mm um).
* The joint stiffness k_phi identified so that one pseudo-rigid tooth pair loaded at the pitch
  point has the ISO compliance: ``1/(c' b) = 1/k_con + (d1^2 + d2^2)/k_phi``, with d_i the lever
  arm of each joint about the line of action.
"""

from dataclasses import dataclass

import numpy as np

from ..geometry.involute import inv
from ..model import MubocoPR
from .hertz import hertz_line_stiffness, weber_banaschek_deflection
from .iso6336 import iso_single_stiffness


def pitch_point_lever_arms(model: MubocoPR):
    """Lever arms (mm) of the driver's and the driven tooth's joints about the line of action,
    for contact at the operating pitch point (undeformed)."""
    p = model.mesh_pair
    aw = p.operating_pressure_angle
    arms = []
    for g, rj in zip((p.pinion, p.gear), model.joint_radii(), strict=True):
        rw = g.base_radius / np.cos(aw)
        gamma = -(g.half_base_angle - inv(aw))  # centre line angle, flank at the pitch point
        arms.append(g.base_radius - rj * np.cos(gamma + model.tooth.joint_angle + aw))
    return tuple(arms), rw


def _centre_line_distances(model: MubocoPR):
    p = model.mesh_pair
    aw = p.operating_pressure_angle
    out = []
    for g in (p.pinion, p.gear):
        half = g.half_base_angle - inv(aw)  # half angular thickness at the working pitch circle
        rw = g.base_radius / np.cos(aw)
        # distance along the line of action from the pitch point to the centre line
        out.append(rw * np.sin(half) / np.cos(aw - half))
    return out


@dataclass(frozen=True)
class ModalParameters:
    k_hertz: float          # N/mm
    k_weber: float          # N/mm, secant at the nominal load
    weber_deflection: float  # mm
    iso: dict
    lever_arms: tuple       # mm
    k_phi_iso: float        # N mm/rad, from ISO c' with k_con = k_hertz
    k_phi_iso_config: float  # N mm/rad, from ISO c' with the config's k_con
    load: float             # N, normal force at the pitch point


def modal_parameters(model: MubocoPR, E: float, nu: float) -> ModalParameters:
    """The analytic values of k_con and k_phi for a model (see module docstring)."""
    p = model.mesh_pair
    b = min(p.pinion.face_width, p.gear.face_width)
    khz = hertz_line_stiffness(E, nu, b)
    F = abs(model.torque) / p.gear.base_radius
    rw1, rw2 = p.working_pitch_radii
    aw = p.operating_pressure_angle
    R = 1.0 / (1.0 / (rw1 * np.sin(aw)) + 1.0 / (rw2 * np.sin(aw)))
    h1, h2 = _centre_line_distances(model)
    dw = weber_banaschek_deflection(F, R, h1, h2, E, nu, b)
    iso = iso_single_stiffness(model)
    (d1, d2), _ = pitch_point_lever_arms(model)
    pair_compliance = 1.0 / (iso["c_single"] * 1e3 * b)  # mm/N

    def kphi(kcon):
        rest = pair_compliance - 1.0 / kcon
        return (d1**2 + d2**2) / rest if rest > 0 else float("nan")

    return ModalParameters(khz, F / dw if dw > 0 else float("nan"), dw, iso, (d1, d2),
                           kphi(khz), kphi(model.contact.k_con), F)
