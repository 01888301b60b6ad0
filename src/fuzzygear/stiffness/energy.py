"""The compliance of a tooth from its geometry: the potential-energy method with Sainsot's
fillet foundation (mm, N, rad).

Tooth compliance: the potential-energy method (Yang & Lin, J. Mech. Trans. Autom. Des. 109
(1987) 189-196; Tian, MSc thesis, Univ. of Alberta, 2004; with the transition curve, Ma, Song,
Pang & Wen, Eng. Fail. Anal. 44 (2014) 179-194): the tooth is a cantilever of varying section on
the root circle, loaded at the contact point by a unit force along the line of action at the
load angle beta to the section (beta = alpha_r - psi_r, the pressure angle at the contact radius
less the polar angle of the contact point from the centre line). Over the sections x (along the
centre line, from the root circle to the load point), with the half thickness h(x) of the actual
outline (rack-cut fillet and involute), A = 2 h b, I = (2 h)^3 b / 12:

    1/k_b = int (cos(beta) (x_F - x) - h_F sin(beta))^2 / (E' I) dx        bending
    1/k_s = int 1.2 cos(beta)^2 / (G A) dx                                  shear
    1/k_a = int sin(beta)^2 / (E' A) dx                                     axial compression

and the deflection of the body under the tooth (the fillet foundation), Sainsot, Velex &
Duverger, J. Mech. Des. 126 (2004) 748-752, Eq (5):

    1/k_f = cos(beta)^2 / (E' b) [L* (u_f/S_f)^2 + M* (u_f/S_f) + P* (1 + Q* tan(beta)^2)]

with u_f the distance from the root circle to where the load line crosses the centre line, S_f
the tooth's thickness (arc) on the root circle, and L*, M*, P*, Q* the polynomials of their
Table 1 in h_fi = r_f / r_int (root over bore radius) and theta_f (half angular thickness on the
root circle), G = E / (2 (1 + nu)). E' = E, as in Ma et al. and Sainsot et al., and not the
plane-strain E / (1 - nu^2) of wide teeth and of our own FE: chosen by measurement. Against the
plane-strain FE of the validation matrix, E/(1 - nu^2) leaves the model 1-11 % low on every case
(the beam terms lack compliance the FE finds in the stubby tooth and its root); with E the mean
is within 5 % on seven cases of eight (docs/guide/validation.md).
"""

from dataclasses import dataclass

import numpy as np

from ..geometry import Gear
from ..geometry.involute import flank_points

# Sainsot et al. 2004, Table 1: X* = A/theta_f^2 + B h^2 + C h/theta_f + D/theta_f + E h + F
_SAINSOT = {
    "L": (-5.574e-5, -1.9986e-3, -2.3015e-4, 4.7702e-3, 0.0271, 6.8045),
    "M": (60.111e-5, 28.100e-3, -83.431e-4, -9.9256e-3, 0.1624, 0.9086),
    "P": (-50.952e-5, 185.50e-3, 0.0538e-4, 53.300e-3, 0.2895, 0.9236),
    "Q": (-6.2042e-5, 9.0889e-3, -4.0964e-4, 7.8297e-3, -0.1472, 0.6904),
}
_SECTIONS = 1200  # integration points per load position (trapezoid: 1.4e-6 from 9600)


def sainsot_coefficients(h_fi, theta_f):
    """L*, M*, P*, Q* of Sainsot et al. (2004), Table 1."""
    out = {}
    for name, (a, b, c, d, e, f) in _SAINSOT.items():
        out[name] = (a / theta_f**2 + b * h_fi**2 + c * h_fi / theta_f + d / theta_f
                     + e * h_fi + f)
    return out


@dataclass(frozen=True)
class ToothCompliance:
    """Compliance of one tooth along the line of action at contact points (mm/N), by part."""

    roll: np.ndarray
    bending: np.ndarray
    shear: np.ndarray
    axial: np.ndarray
    foundation: np.ndarray
    load_point: np.ndarray  # (n, 2) contact point in the tooth frame, mm
    load_angle: np.ndarray  # beta, rad

    @property
    def total(self):
        return self.bending + self.shear + self.axial + self.foundation


def _half_thickness(g: Gear):
    """(x, h) of the "+" side from the root circle to the tip, x along the centre line."""
    pts = np.vstack([g.fillet_points(400), g.flank_points(800)[1:]])
    x, h = pts[:, 0], pts[:, 1]
    order = np.argsort(x, kind="stable")
    return x[order], h[order]


def tooth_compliance(g: Gear, E, nu, bore_radius, roll, plane_strain=False) -> ToothCompliance:
    """Potential-energy compliance of gear ``g``'s tooth for contact at involute roll angles
    ``roll`` (rad) of its "+" flank (formulas in the module docstring).

    Parameters
    ----------
    g : Gear
    E, nu : float
        Young's modulus (MPa) and Poisson's ratio.
    bore_radius : float
        Hub radius, mm (the foundation term depends on the rim).
    roll : array_like
        Roll angles of the contact points, rad.
    plane_strain : bool
        E' = E / (1 - nu^2) (True) or E (False, the default: see the module docstring).
    """
    roll = np.atleast_1d(np.asarray(roll, float))
    b = g.face_width
    Ep = E / (1.0 - nu**2) if plane_strain else E
    G = E / (2.0 * (1.0 + nu))
    xs, hs = _half_thickness(g)
    fil = g.fillet_points(2)
    theta_f = float(np.arctan2(fil[0, 1], fil[0, 0]))
    r_f = g.root_radius
    x0 = xs[0]
    P = flank_points(g.base_radius, g.half_base_angle, roll)
    xF, hF = P[:, 0], P[:, 1]
    beta = np.arctan(roll) - np.arctan2(hF, xF)
    u = np.linspace(0.0, 1.0, _SECTIONS)
    x = x0 + np.outer(xF - x0, u)  # (n, S) sections from the root to the load point
    h = np.interp(x, xs, hs)
    A, I = 2.0 * h * b, (2.0 * h) ** 3 * b / 12.0
    cb, sb = np.cos(beta)[:, None], np.sin(beta)[:, None]
    bend = np.trapezoid((cb * (xF[:, None] - x) - hF[:, None] * sb) ** 2 / (Ep * I), x, axis=1)
    shear = np.trapezoid(1.2 * cb**2 / (G * A), x, axis=1)
    axial = np.trapezoid(sb**2 / (Ep * A), x, axis=1)
    s = sainsot_coefficients(r_f / bore_radius, theta_f)
    uf = (xF - hF * np.tan(beta)) - r_f
    Sf = 2.0 * r_f * theta_f
    found = np.cos(beta) ** 2 / (Ep * b) * (s["L"] * (uf / Sf) ** 2 + s["M"] * uf / Sf
                                            + s["P"] * (1.0 + s["Q"] * np.tan(beta) ** 2))
    return ToothCompliance(roll, bend, shear, axial, found, P, beta)
