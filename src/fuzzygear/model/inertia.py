"""Mass properties of the pseudo-rigid bodies (mm, t, t mm^2).

A tooth is the region between its outline and the root circle (the joint is on the root circle
by default), extruded over the face width; a gear body is the disc from the bore to the root
circle. Both use the material density (t/mm^3).
"""

from dataclasses import dataclass

import numpy as np

from ..geometry import Gear


def polygon_properties(pts):
    """Area, centroid and polar second moment about the origin of a simple polygon (CCW).

    Returns
    -------
    area (mm^2), centroid (2,), ``J_O`` = integral of ``|r|^2 dA`` (mm^4).
    """
    x, y = pts[:, 0], pts[:, 1]
    x1, y1 = np.roll(x, -1), np.roll(y, -1)
    cr = x * y1 - x1 * y
    area = 0.5 * cr.sum()
    cx = ((x + x1) * cr).sum() / (6 * area)
    cy = ((y + y1) * cr).sum() / (6 * area)
    ixx = ((y * y + y * y1 + y1 * y1) * cr).sum() / 12.0
    iyy = ((x * x + x * x1 + x1 * x1) * cr).sum() / 12.0
    return area, np.array([cx, cy]), ixx + iyy


@dataclass(frozen=True)
class ToothInertia:
    """Mass properties of one tooth in its own frame (centre line along +x).

    Attributes
    ----------
    mass : float, t
    centroid : ndarray (2,), mm
    inertia_centroid : float, t mm^2 (about the centroid)
    inertia_joint : float, t mm^2 (about the joint)
    inertia_centre : float, t mm^2 (about the gear centre)
    coupling : float, t mm^2: m (G - O).(G - J) + I_G, the mass-matrix term between the
        body's rotation and the tooth's rotation about its joint
    """

    mass: float
    centroid: np.ndarray
    inertia_centroid: float
    inertia_joint: float
    inertia_centre: float
    coupling: float


def tooth_inertia(gear: Gear, density: float, joint) -> ToothInertia:
    """Mass properties of one tooth of ``gear`` with its joint at ``joint`` (tooth frame)."""
    outline = gear.tooth_outline(120)
    half = np.pi / gear.teeth
    ang = np.linspace(half, -half, 60)[1:-1]  # back along the root circle, closing the region
    arc = gear.root_radius * np.column_stack([np.cos(ang), np.sin(ang)])
    region = np.vstack([outline, arc])
    area, c, j_o = polygon_properties(region)
    b = gear.face_width
    m = density * b * area
    i_o = density * b * j_o
    i_g = i_o - m * c @ c
    joint = np.asarray(joint, float)
    q = c - joint
    return ToothInertia(m, c, i_g, i_g + m * q @ q, i_o, m * (c @ q) + i_g)


def disc_inertia(density, face_width, r_in, r_out):
    """Polar moment of a disc between radii r_in and r_out, t mm^2."""
    return density * face_width * np.pi * (r_out**4 - r_in**4) / 2.0
