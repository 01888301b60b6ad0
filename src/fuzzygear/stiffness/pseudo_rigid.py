"""MUBOCO-PR's stiffnesses from the geometry (mm, N, rad): the joint stiffness k_phi that
gives the pseudo-rigid teeth the compliance of the real ones (``energy``), and the contact
stiffness k_con.

The contact: the Hertzian line-contact stiffness of the pair, pi E b / (4 (1 - nu^2)) (the
linearised Hertz term of the potential-energy method, ``hertz``).

A pseudo-rigid tooth on its joint has the compliance d^2 / k_phi along the line of action, d
the joint's lever arm about it. k_phi (one for both gears, as the model has) is the one whose
pseudo-rigid pairs, (d1^2 + d2^2) / k_phi + 1/k_con, give the mesh over a cycle (the pairs on
the path of contact in parallel) the same mean compliance -- the same mean STE per unit load --
as the teeth's own compliances 1/k_b + 1/k_s + 1/k_a + 1/k_f + 1/k_con. It matches the level
of the STE where the STE is; the pseudo-rigid contact then adds what the potential-energy
method lacks, the load-dependent extension of the contact (tip corners meeting early), which
lowers the peak-to-peak. (A least-squares fit of the pair compliance along the path instead
makes the mid-path pairs, the single-pair zone, too stiff: 13 % at the pitch point here.)
The twist of the gear bodies between hub and root circle is the model's body compliance
(``fuzzygear.model.body``), not in k_phi.
"""

from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from ..errors import InputError
from ..geometry import GearPair
from ..model.laws import ToothLaw
from .energy import ToothCompliance, tooth_compliance
from .hertz import hertz_line_stiffness


def lever_arms(tc: ToothCompliance, joint_radius, joint_angle):
    """Lever arm (mm) of a pseudo-rigid tooth's joint about the load line at each contact."""
    J = joint_radius * np.array([np.cos(joint_angle), np.sin(joint_angle)])
    n = np.column_stack([-np.sin(tc.load_angle), -np.cos(tc.load_angle)])
    r = tc.load_point - J
    return np.abs(r[:, 0] * n[:, 1] - r[:, 1] * n[:, 0])


@dataclass(frozen=True)
class AnalyticParameters:
    """Stiffnesses from the geometry and what they come from.

    k_phi : N mm/rad; k_con : N/mm; path : (n,) contact points along the line of action from
    the pinion's tangency point, mm; pinion, gear : ToothCompliance there; arms : (2, n) joint
    lever arms, mm; mesh_single : single-pair stiffness 1 / (c1 + c2 + 1/k_con) along the
    path, N/mm.
    """

    k_phi: float
    k_con: float
    path: np.ndarray
    pinion: ToothCompliance
    gear: ToothCompliance
    arms: np.ndarray

    @property
    def mesh_single(self):
        return 1.0 / (self.pinion.total + self.gear.total + 1.0 / self.k_con)

    @property
    def fit_error(self):
        """RMS of the pseudo-rigid pair compliance's misfit, relative to the teeth's mean."""
        c = self.pinion.total + self.gear.total
        d2 = (self.arms**2).sum(axis=0)
        return float(np.sqrt(np.mean((d2 / self.k_phi - c) ** 2)) / np.mean(c))


def analytic_parameters(pair: GearPair, tooth: ToothLaw, E, nu, bore_radii, n=41,
                        plane_strain=False) -> AnalyticParameters:
    """k_phi and k_con of a pair from its geometry (module docstring)."""
    if None in bore_radii:
        raise InputError("geometry.bore_radius", "missing: parameters from the geometry need "
                         "the hub radius (the foundation of the teeth depends on the rim)")
    s = np.linspace(pair.start_of_contact, pair.end_of_contact, n)
    length = pair.centre_distance * np.sin(pair.operating_pressure_angle)  # T1 to T2
    g1, g2 = pair.pinion, pair.gear
    c1 = tooth_compliance(g1, E, nu, bore_radii[0], s / g1.base_radius, plane_strain)
    c2 = tooth_compliance(g2, E, nu, bore_radii[1], (length - s) / g2.base_radius,
                          plane_strain)
    off = tooth.joint_radius_offset
    arms = np.array([lever_arms(c1, g1.root_radius + off, tooth.joint_angle),
                     lever_arms(c2, g2.root_radius + off, tooth.joint_angle)])
    k_con = float(hertz_line_stiffness(E, nu, min(g1.face_width, g2.face_width)))
    k_phi = mean_compliance_k_phi(pair, s, c1.total + c2.total, (arms**2).sum(axis=0), k_con)
    return AnalyticParameters(k_phi, k_con, s, c1, c2, arms)


def mesh_compliance(pair: GearPair, path, pair_compliance, cycles=200):
    """Compliance (mm/N) of the mesh over one cycle when each pair on the path of contact has
    the compliance ``pair_compliance`` (given at the points ``path``, mm from T1): the pairs in
    contact act in parallel. Returns it at ``cycles`` equally spaced cycle ratios."""
    c = np.arange(cycles) / cycles
    stiff = np.zeros(cycles)
    for k in range(-1, int(np.ceil(pair.contact_ratio)) + 1):
        s = pair.start_of_contact + (c + k) * pair.base_pitch
        on = (s >= path[0]) & (s <= path[-1])
        stiff[on] += 1.0 / np.interp(s[on], path, pair_compliance)
    return 1.0 / stiff


def mean_compliance_k_phi(pair, path, teeth, arms2, k_con):
    """The k_phi whose pseudo-rigid pairs (compliance arms2 / k_phi + 1/k_con) give the mesh
    the mean compliance over the cycle -- the mean STE per unit load -- that the teeth's own
    compliances (``teeth`` + 1/k_con) give, the pairs on the theoretical path in parallel."""
    target = mesh_compliance(pair, path, teeth + 1.0 / k_con).mean()

    def gap(log_k):
        return mesh_compliance(pair, path, arms2 / np.exp(log_k) + 1.0 / k_con).mean() - target

    k0 = np.sum(arms2 * arms2) / np.sum(arms2 * teeth)  # least squares along the path
    return float(np.exp(brentq(gap, np.log(k0) - 3.0, np.log(k0) + 3.0, xtol=1e-12)))
