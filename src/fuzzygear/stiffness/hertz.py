"""Contact stiffness of two teeth (mm, N).

* Hertzian line-contact stiffness ``k = pi E b / (4 (1 - nu^2))`` (constant, load-independent:
  the linear penalty the reference case uses for k_con).
* Weber-Banaschek contact deflection of two teeth (Weber & Banaschek, Formanderung und
  Profilrucknahme bei gerad- und schragverzahnten Radern, Vieweg 1953; as used by Sanchez,
  Pleguezuelos & Pedrero, Mech. Mach. Theory 2013):
  ``delta = 4 F (1 - nu^2) / (pi E b) [ln(2 sqrt(h1 h2) / a_H) - nu / (2 (1 - nu))]``,
  with ``a_H = sqrt(8 F R (1 - nu^2) / (pi E b))`` the Hertz half-width, R the relative radius of
  curvature and h_i the distance from the contact point to each tooth's centre line along the
  line of action; reported as the secant stiffness F / delta.
"""

import numpy as np


def hertz_line_stiffness(E, nu, face_width):
    """``pi E b / (4 (1 - nu^2))``, N/mm."""
    return np.pi * E * face_width / (4.0 * (1.0 - nu**2))


def weber_banaschek_deflection(F, R, h1, h2, E, nu, b):
    """Weber-Banaschek contact deflection (mm) of two teeth under the normal force ``F`` (N):
    ``R`` the relative radius of curvature and ``h1``, ``h2`` the distances from the contact
    point to the teeth's centre lines along the line of action (mm), ``b`` the face width
    (module docstring)."""
    a_h = np.sqrt(8.0 * F * R * (1 - nu**2) / (np.pi * E * b))
    return (4 * F * (1 - nu**2) / (np.pi * E * b)
            * (np.log(2 * np.sqrt(h1 * h2) / a_h) - nu / (2 * (1 - nu))))
