"""Lead (helix) modifications and deviations, and shaft misalignment, across the face width
(units: mm, rad).

As in ``geometry.flank`` for the profile, each is plus material along the flank normal in the
transverse plane (the direction of the line of action, in which ISO 1328-1 states its profile
and helix deviations; along the true normal of a helical flank it is cos(beta_b) times that),
negative where material is removed, the same on every tooth and both flanks; here against the
face coordinate z (mm), from -b/2 (face end I) to +b/2 (face end II), 0 in the middle of the
face (``geometry.helical``). A lead modification is the same at every roll length.

* **Lead crowning** C_beta (ISO 21771:2007): a parabola, -C_beta at both face ends, 0 in
  the middle: -C_beta (2 z / b)^2.
* **End relief** at either face end, depth C_I (C_II) reached at the end, over a length b_I
  (b_II) from the end into the face, ``linear`` or ``parabolic`` in the distance into it (the
  shapes of the profile's reliefs, ``flank.relief``).
* **Helix slope**: the modification C_Hbeta and the deviation f_Hbeta (ISO 1328-1), each
  linear across the face, + half its value at face end II, - half at end I.
* **Helix form deviation**: a sinusoid of amplitude A and period P (mm of face) from end I, whose
  form deviation f_fbeta (peak to peak) is 2 A.

``helix_deviations`` evaluates a helix trace as ISO 1328-1:2013 does: F_beta the distance
between two design traces enclosing it, f_fbeta that between two copies of its least-squares
mean line, f_Hbeta the mean line's rise over the evaluation range L_beta, the face less at
each end the smaller of 5 % of b and one module (ISO 1328-1:2013; that range is as the
standard is commonly quoted, not checked against its text here). Their tolerances per
flank tolerance class are ``tolerance.iso1328_helix_tolerances``.

**Misalignment** (``Misalignment``): the pair's axes not parallel, as the initial separation of
the flanks across the face (positive: apart). ISO 6336-1:2019 (the face load factor K_Hbeta)
takes the mesh misalignment f_ma, and any misalignment from deflections, in the plane of action
as a separation growing linearly across the face: f_ma z / b. The axes' deviations of ISO/TR
10064-3:1996 are given against the plane of the axes: f_Sigma_delta in it and f_Sigma_beta
across it. Projected on the line of action (at alpha_wt to the normal of that plane) the one
across counts cos(alpha_wt), the one in it sin(alpha_wt) = cos(alpha_wt) tan(alpha_wt), which
is why ISO/TR 10064-3 allows f_Sigma_delta = 2 f_Sigma_beta: the in-plane tilt matters
tan(alpha_wt) (0.36 at 20 degrees) as much. A tilt of an axis about the line of action (out of
the plane of action) separates nothing across the face to first order. The separation here is
first order and, like the standards', leaves out the axial shift of a helical flank under a
tilt (up to g_alpha tan(beta_b) / 2 of the tilt's angle along the path): a 3D contact adds it
itself.
"""

from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from .flank import relief

LEAD_SHAPES = ("linear", "parabolic")


@dataclass(frozen=True)
class LeadSpec:
    """One gear's lead modifications and deviations, lengths in mm (module docstring).

    ``face_width`` is b; ``end_relief_i`` and ``end_relief_length_i`` the depth and length of
    the relief at face end I (z = -b/2), ``_ii`` at end II (z = +b/2); ``form_period`` None is
    b / 3. ``name`` prefixes the fields in error messages (``geometry.pinion``).
    """

    face_width: float
    crowning: float = 0.0
    slope_modification: float = 0.0
    slope_deviation: float = 0.0
    form_amplitude: float = 0.0
    form_period: float | None = None
    end_relief_i: float = 0.0
    end_relief_length_i: float = 0.0
    end_relief_shape_i: str = "linear"
    end_relief_ii: float = 0.0
    end_relief_length_ii: float = 0.0
    end_relief_shape_ii: str = "linear"
    name: str = "geometry.gear"

    def __post_init__(self):
        _check_lead(self)

    @property
    def perfect(self) -> bool:
        """No lead modification and no lead deviation at all."""
        return not (self.crowning or self.slope_modification or self.slope_deviation
                    or self.form_amplitude or self.end_relief_i or self.end_relief_ii)

    @property
    def period(self) -> float:
        return self.face_width / 3.0 if self.form_period is None else self.form_period

    def lead(self, z):
        """Plus material (mm) at face coordinates ``z`` (mm from the middle of the face)."""
        z = np.asarray(z, float)
        half = 0.5 * self.face_width
        u = z / self.face_width  # -0.5 at end I, +0.5 at end II
        out = (self.slope_modification + self.slope_deviation) * u \
            - self.crowning * (2.0 * u) ** 2
        if self.form_amplitude:
            out = out + self.form_amplitude * np.sin(2.0 * np.pi * (z + half) / self.period)
        if self.end_relief_i:
            n = self.end_relief_length_i
            out = out - relief(n - (z + half), n, self.end_relief_i, self.end_relief_shape_i)
        if self.end_relief_ii:
            n = self.end_relief_length_ii
            out = out - relief(z - (half - n), n, self.end_relief_ii, self.end_relief_shape_ii)
        return out


def _check_lead(spec: LeadSpec):
    key, b = spec.name, spec.face_width
    if not np.isfinite(b) or b <= 0:
        raise InputError(f"{key}.face_width", f"must be positive, got {b}")
    for field in ("crowning", "form_amplitude", "end_relief_i", "end_relief_ii"):
        v = getattr(spec, field)
        if not np.isfinite(v) or v < 0:
            raise InputError(f"{key}.{field}", f"must be a finite depth >= 0 mm, got {v}")
    for field in ("slope_modification", "slope_deviation"):
        if not np.isfinite(getattr(spec, field)):
            raise InputError(f"{key}.{field}", "must be finite")
    if not np.isfinite(spec.period) or spec.period <= 0:
        raise InputError(f"{key}.form_period", f"must be > 0 mm, got {spec.form_period}")
    for end in ("i", "ii"):
        depth = getattr(spec, f"end_relief_{end}")
        length = getattr(spec, f"end_relief_length_{end}")
        if getattr(spec, f"end_relief_shape_{end}") not in LEAD_SHAPES:
            raise InputError(f"{key}.end_relief_shape_{end}", f"must be one of {LEAD_SHAPES}")
        if depth and not 0.0 < length <= 0.5 * b:
            raise InputError(f"{key}.end_relief_length_{end}", f"an end relief runs from its "
                             f"face end at most half the face into it: (0, {0.5 * b:g}] mm for "
                             f"b = {b:g} mm, got {length:g}")


def check_lead_depth(spec: LeadSpec, gear, s_active):
    """Refuse (``InputError`` naming the field) a lead modification or deviation deeper than
    the tooth can take: it is the same at every roll length, so at most
    ``bounds.allowed_deviation`` at the weakest point of the active profile ``s_active``
    (roll lengths (SAP, tip), mm) of ``gear`` (the transverse ``Gear``), a quarter of the
    tooth's thickness along the normal; each field where it is largest, then their sum."""
    from .bounds import TOOTH_SHARE, allowed_deviation

    s = np.linspace(s_active[0], s_active[1], 200)
    limit = allowed_deviation(gear, s)
    i = int(np.argmin(limit))
    bound, d = float(limit[i]), 2.0 * float(np.hypot(gear.base_radius, s[i]))
    amounts = {"crowning": spec.crowning, "end_relief_i": spec.end_relief_i,
               "end_relief_ii": spec.end_relief_ii, "form_amplitude": spec.form_amplitude,
               "slope_modification": 0.5 * abs(spec.slope_modification),
               "slope_deviation": 0.5 * abs(spec.slope_deviation)}
    z = np.linspace(-0.5, 0.5, 401) * spec.face_width
    amounts["lead"] = float(np.abs(spec.lead(z)).max())  # all of them together, last
    for field, amount in amounts.items():
        if amount > bound:
            what = "its lead modifications and deviations together are" if field == "lead" \
                else f"{amount:g} mm is"
            raise InputError(spec.name if field == "lead" else f"{spec.name}.{field}",
                             f"{what} deeper than the tooth can take at d = {d:.4g} mm: at "
                             f"most {bound:.4g} mm, a quarter of its thickness along the normal "
                             f"({bound / TOOTH_SHARE:.4g} mm) for each flank")


def evaluation_range(face_width, module):
    """ISO 1328-1:2013's helix evaluation range L_beta, centred on the face (mm): the face
    width less at each end the smaller of 5 % of it and one (normal) module."""
    trim = min(0.05 * face_width, module)
    return -0.5 * face_width + trim, 0.5 * face_width - trim


def helix_deviations(z, trace, face_width, module):
    """ISO 1328-1:2013's helix deviations of a helix trace (deviation from the design helix,
    any unit, at face coordinates ``z``, mm, ascending), over ``evaluation_range``:

    Returns
    -------
    dict
        ``F_beta`` (total: max - min of the trace), ``f_fbeta`` (form: the spread about the
        least-squares mean line) and ``f_Hbeta`` (slope: the mean line's rise over L_beta,
        positive rising towards face end II), in the trace's unit.
    """
    z, trace = np.asarray(z, float), np.asarray(trace, float)
    lo, hi = evaluation_range(face_width, module)
    keep = (z >= lo - 1e-12) & (z <= hi + 1e-12)
    if keep.sum() < 3:
        raise InputError("helix trace", f"needs at least 3 points in the evaluation range "
                         f"[{lo:g}, {hi:g}] mm, got {int(keep.sum())}")
    zk, tk = z[keep], trace[keep]
    slope, offset = np.polyfit(zk, tk, 1)
    rest = tk - (slope * zk + offset)
    return {"F_beta": float(np.ptp(tk)), "f_fbeta": float(np.ptp(rest)),
            "f_Hbeta": float(slope * (hi - lo))}


@dataclass(frozen=True)
class Misalignment:
    """The pair's axes out of parallel across the face, mm over the face width b (a value
    over the bearing span L counts b / L of it here).

    Parameters
    ----------
    face_width : float
        b, mm.
    operating_pressure_angle : float
        Transverse operating pressure angle alpha_wt, rad.
    f_ma : float
        Misalignment in the plane of action (ISO 6336-1): the flanks' separation at face end
        II less that at end I, mm.
    f_sigma_beta, f_sigma_delta : float
        The gear's axis tilted across (beta) and in (delta) the plane of the axes (ISO/TR
        10064-3), mm of the axis' offset at end II less that at end I; positive away from
        the pinion (delta: a larger centre distance at end II).
    """

    face_width: float
    operating_pressure_angle: float
    f_ma: float = 0.0
    f_sigma_beta: float = 0.0
    f_sigma_delta: float = 0.0
    name: str = "geometry.misalignment"

    def __post_init__(self):
        if not np.isfinite(self.face_width) or self.face_width <= 0:
            raise InputError(f"{self.name}.face_width", f"must be positive, got "
                             f"{self.face_width}")
        if not 0.0 < self.operating_pressure_angle < 0.5 * np.pi:
            raise InputError(f"{self.name}.operating_pressure_angle", "must lie in (0, 90) "
                             "degrees")
        for field in ("f_ma", "f_sigma_beta", "f_sigma_delta"):
            v = getattr(self, field)
            if not np.isfinite(v) or abs(v) >= self.face_width:
                raise InputError(f"{self.name}.{field}", f"must be finite and smaller than "
                                 f"the face width ({self.face_width:g} mm), got {v}")

    @property
    def in_plane_of_action(self) -> float:
        """The whole misalignment in the plane of action, mm over b:
        f_ma + f_Sigma_beta cos(alpha_wt) + f_Sigma_delta sin(alpha_wt)."""
        a = self.operating_pressure_angle
        return self.f_ma + self.f_sigma_beta * np.cos(a) + self.f_sigma_delta * np.sin(a)

    def separation(self, z):
        """Initial separation (mm, positive apart) of the flanks at face coordinates ``z``
        (mm): linear across the face, 0 in its middle (the mean is a rigid rotation)."""
        return self.in_plane_of_action * np.asarray(z, float) / self.face_width
