"""Flank tolerances of ISO 1328-1:2013 (cylindrical gears, flank tolerance classes A1 to A11).

Clause 5.3 of the standard gives each tolerance of class A as its class-5 value times the class
step (sqrt 2)^(A - 5), from the reference diameter d and the normal module m_n (mm; the
formulas give micrometres):

* single pitch:               f_pT     = (0.001 d + 0.4 m_n + 5) (sqrt 2)^(A-5)
* cumulative (total) pitch:   F_pT     = (0.002 d + 0.55 sqrt(d) + 0.7 m_n + 12) (sqrt 2)^(A-5)
* profile slope:              f_HalphaT = (0.4 m_n + 0.001 d + 4) (sqrt 2)^(A-5)
* profile form:               f_falphaT = (0.55 m_n + 5) (sqrt 2)^(A-5)
* total profile:              F_alphaT = sqrt(f_HalphaT^2 + f_falphaT^2)
* radial runout (Annex E):    F_rT     = 0.9 F_pT
* helix slope:                f_HbetaT = (0.05 sqrt(d) + 0.35 sqrt(b) + 4) (sqrt 2)^(A-5)
* helix form:                 f_fbetaT = (0.07 sqrt(d) + 0.45 sqrt(b) + 4) (sqrt 2)^(A-5)
* total helix:                F_betaT  = sqrt(f_HbetaT^2 + f_fbetaT^2)

(b the face width, mm; ``iso1328_helix_tolerances``. The three helix formulas, the standard's
eqs. (10) to (12), are as two independent third-party implementations of ISO 1328-1:2013 quote
them, not checked against the standard's own text here.)

Clause 5.2.3 rounds the values: below 5 um to 0.1 um, from 5 to 10 um to 0.5 um, above to 1 um
(``rounded=True``; F_alpha and F_beta are combined from the unrounded slope and form values).
The formulas hold for 5 <= z <= 1000, 5 <= d <= 15000 mm, 0.5 <= m_n <= 70 mm, and the helix
ones for 4 <= b <= 1200 mm and beta <= 45 degrees.

A runout tolerance F_r bounds the radial runout, which an eccentricity e produces as 2 e: a
study that takes runout "within class A" gives ``geometry.*.runout`` (e) the band [0, F_rT / 2].
"""

import math

from ..errors import InputError

QUANTITIES = ("f_pT", "F_pT", "f_HalphaT", "f_falphaT", "F_alphaT", "F_rT")


def _round(v):
    if v < 5.0:
        return round(v, 1)
    if v <= 10.0:
        return round(2.0 * v) / 2.0
    return float(round(v))


def iso1328_tolerances(tolerance_class, module, teeth, rounded=True, field="tolerance_class"):
    """The tolerances (um) of one gear of ``teeth`` teeth and normal ``module`` (mm; spur: the
    reference diameter is m z) in flank tolerance class A1..A11 (``tolerance_class`` 1..11)."""
    if not isinstance(tolerance_class, int) or not 1 <= tolerance_class <= 11:
        raise InputError(field, f"ISO 1328-1:2013 classes are A1 to A11 (1..11), got "
                                f"{tolerance_class!r}")
    d, m = module * teeth, module
    if not (5 <= teeth <= 1000 and 5.0 <= d <= 15000.0 and 0.5 <= m <= 70.0):
        raise InputError(field, f"ISO 1328-1:2013 covers 5 <= z <= 1000, 5 <= d <= 15000 mm, "
                                f"0.5 <= m_n <= 70 mm; got z = {teeth}, d = {d:g}, m = {m:g}")
    step = math.sqrt(2.0) ** (tolerance_class - 5)
    f_h = (0.4 * m + 0.001 * d + 4.0) * step
    f_f = (0.55 * m + 5.0) * step
    fp = (0.002 * d + 0.55 * math.sqrt(d) + 0.7 * m + 12.0) * step
    raw = {"f_pT": (0.001 * d + 0.4 * m + 5.0) * step, "F_pT": fp, "f_HalphaT": f_h,
           "f_falphaT": f_f, "F_alphaT": math.hypot(f_h, f_f), "F_rT": 0.9 * fp}
    return {k: _round(v) for k, v in raw.items()} if rounded else raw


def iso1328_helix_tolerances(tolerance_class, module, teeth, face_width, helix_angle=0.0,
                             rounded=True, field="tolerance_class"):
    """The helix tolerances f_HbetaT, f_fbetaT and F_betaT (um) of one gear of ``teeth``
    teeth, normal ``module`` and face width ``face_width`` (mm), helix angle ``helix_angle``
    (rad; the reference diameter is m_n z / cos(beta)) in class A1..A11."""
    if not isinstance(tolerance_class, int) or not 1 <= tolerance_class <= 11:
        raise InputError(field, f"ISO 1328-1:2013 classes are A1 to A11 (1..11), got "
                                f"{tolerance_class!r}")
    d, m, b = module * teeth / math.cos(helix_angle), module, face_width
    if not (5 <= teeth <= 1000 and 5.0 <= d <= 15000.0 and 0.5 <= m <= 70.0
            and 4.0 <= b <= 1200.0 and 0.0 <= helix_angle <= math.radians(45.0)):
        raise InputError(field, f"ISO 1328-1:2013 covers 5 <= z <= 1000, 5 <= d <= 15000 mm, "
                                f"0.5 <= m_n <= 70 mm, 4 <= b <= 1200 mm, beta <= 45 degrees; "
                                f"got z = {teeth}, d = {d:g}, m = {m:g}, b = {b:g}, beta = "
                                f"{math.degrees(helix_angle):g}")
    step = math.sqrt(2.0) ** (tolerance_class - 5)
    f_h = (0.05 * math.sqrt(d) + 0.35 * math.sqrt(b) + 4.0) * step
    f_f = (0.07 * math.sqrt(d) + 0.45 * math.sqrt(b) + 4.0) * step
    raw = {"f_HbetaT": f_h, "f_fbetaT": f_f, "F_betaT": math.hypot(f_h, f_f)}
    return {k: _round(v) for k, v in raw.items()} if rounded else raw


# the config key each tolerance bounds, and the fuzzy band it gives (mm): symmetric about 0 for
# a signed deviation, [0, T / 2] for the runout's eccentricity
BANDS = {
    "f_pT": ("pitch_deviation_random", lambda t: (0.0, 0.0, t)),
    "f_HalphaT": ("profile_slope_deviation", lambda t: (-t, 0.0, t)),
    "f_falphaT": ("profile_form_amplitude", lambda t: (0.0, 0.0, 0.5 * t)),
    "F_rT": ("runout", lambda t: (0.0, 0.0, 0.5 * t)),
}


def pitch_deviations_within(tolerance_class, module, teeth, seed=0):
    """Single pitch deviations (mm, one per tooth in mesh order, summing to zero) of a gear
    that meets class A's f_pT and F_pT: drawn uniformly within +-f_pT, their mean removed, and
    scaled down, if need be, until the cumulative deviations span at most F_pT (independent
    draws at the full f_pT would accumulate past it)."""
    import numpy as np

    tol = iso1328_tolerances(tolerance_class, module, teeth)
    f = np.random.default_rng(seed).uniform(-tol["f_pT"], tol["f_pT"], teeth)
    f -= f.mean()
    f *= min(1.0, tol["f_pT"] / np.abs(f).max(), tol["F_pT"] / np.ptp(np.cumsum(f)))
    return (1e-3 * f).tolist()
