"""Single-tooth-pair stiffness of ISO 6336-1:2006 method B, Eqs (C.1)-(C.5) of its Annex:
``c' = c'_th C_M C_R C_B cos(beta) [(F_t/b)/100]^0.25`` (the last factor only below 100 N/mm),
``c'_th = 1/q'`` with q' the standard polynomial in 1/z and x, and the mesh stiffness
``c_gamma = c' (0.75 eps_alpha + 0.25)``; in N/(mm um).
"""

import numpy as np

from ..model import MubocoPR

_Q = (0.04723, 0.15551, 0.25791, -0.00635, -0.11654, -0.00193, -0.24188, 0.00529, 0.00182)


def iso_single_stiffness(model: MubocoPR):
    """ISO 6336-1 method B single-pair stiffness c' and mesh stiffness c_gamma, N/(mm um)."""
    p = model.mesh_pair
    g1, g2 = p.pinion, p.gear
    z1, z2, x1, x2 = g1.teeth, g2.teeth, g1.profile_shift, g2.profile_shift
    c = _Q
    q = (c[0] + c[1] / z1 + c[2] / z2 + c[3] * x1 + c[4] * x1 / z1 + c[5] * x2
         + c[6] * x2 / z2 + c[7] * x1**2 + c[8] * x2**2)
    cth = 1.0 / q
    cm, cr = 0.8, 1.0
    hfp = np.mean([(g.pitch_radius - g.root_radius) / g.module + g.profile_shift
                   for g in (g1, g2)])
    alpha = np.degrees(g1.pressure_angle)
    cb = (1.0 + 0.5 * (1.2 - hfp)) * (1.0 - 0.02 * (20.0 - alpha))
    b = min(g1.face_width, g2.face_width)
    ft_b = abs(model.torque) / g2.pitch_radius / b
    low_load = (ft_b / 100.0) ** 0.25 if ft_b < 100.0 else 1.0
    cp = cth * cm * cr * cb * low_load
    return {"c_th": cth, "C_M": cm, "C_R": cr, "C_B": cb, "load_factor": low_load,
            "c_single": cp, "c_mesh": cp * (0.75 * p.contact_ratio + 0.25), "h_fP/m": hfp}
