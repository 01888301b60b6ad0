"""Helical gears and pairs: the transverse section, the helix, and the contact lines in the
plane of action (units: mm, rad).

A helical gear is given as the standards give it (ISO 21771:2007; ISO 6336-1:2019): by its
**normal** module m_n and normal pressure angle alpha_n, those of the generating rack, the
helix angle beta at the reference circle and the hand. Its transverse section (the plane normal
to the axis) is an involute spur gear (``Gear``) of

* transverse module         m_t = m_n / cos(beta)
* transverse pressure angle tan(alpha_t) = tan(alpha_n) / cos(beta)
* base helix angle          sin(beta_b) = sin(beta) cos(alpha_n)   (so tan(beta_b) =
  tan(beta) cos(alpha_t) and cos(beta_b) = sin(alpha_n) / sin(alpha_t))
* profile shift             x_t = x_n cos(beta)   (the rack moves x_n m_n = x_t m_t)
* thinning                  (given in the normal section) / cos(beta)

(ISO 21771:2007, the cylindrical gears' geometry; Litvin and Fuentes, *Gear Geometry and
Applied Theory*, 2nd ed., 2004, on helical involute gears; the equation numbers of the
standards are not quoted: not checked against their text here). The rack's tip round rho, a
circle in the normal section, is an ellipse in the transverse one; the transverse ``Gear``
takes the circle of radius rho_t with rho_t (1 - sin alpha_t) = rho (1 - sin alpha_n), which
ends the rack's straight flank at the same height and so puts the form circle where it is (the
fillet between is close, not exact).

Hand: a **right**-hand tooth turns counter-clockwise (seen from +z, the pair's frame of
``geometry.pair``) as the face coordinate z grows, by z tan(beta) / r at the reference radius
r; the section at z is the section at 0 turned by that angle (as ``fem.mesh3d.twist_rate``
with sign +1: its pinion is right-handed, its gear left). The two gears of an external pair
have opposite hands.

The face coordinate z runs along the common axis from -b/2 to +b/2, 0 at the middle of the
face (the faces of both gears are centred on each other; the pair's face width b is the
smaller of the two).

**Zone of action.** In the plane of action (tangent to both base cylinders) the contact is a
set of straight lines, each inclined at beta_b to the axis, spaced by the transverse base pitch
p_bt along the path of contact, inside the rectangle of the path of contact g_alpha (the
transverse one) times the face width b. The position is the house's cycle ratio c (one mesh
cycle is one base pitch; ``ltca`` and ``model`` use the same): pair k (pinion tooth k on gear
tooth k, in mesh order) touches at face coordinate z at distance

    u_k(c, z) = (c - k) p_bt + h z tan(beta_b)                (h = +1 right-hand pinion,
                                                                -1 left, 0 spur)

from the start of contact along the path, inside the zone where 0 <= u <= g_alpha, so pair 0
reaches the start of contact in the middle of the face at c = 0, as the spur pair's tooth 0
does. On the pinion's flank that is roll length s_1 = s_start + u; on the gear's, s_2 = T1T2 -
s_1 (``flank.active_rolls``). A line spans b tan(beta_b) of the path across the face, so the
overlap ratio eps_beta = b tan(beta_b) / p_bt = b sin(beta) / (pi m_n) counts how many base
pitches it covers (ISO 21771:2007). Summing the part of each line inside the rectangle gives
the total length of the contact lines L(c); its mean over a cycle is g_alpha b / (p_bt
cos(beta_b)) = b eps_alpha / cos(beta_b) (the zone's area over the lines' spacing p_bt
cos(beta_b); the mean length of the lines of contact as ISO 6336-1 takes it), and L(c) is
constant when eps_alpha or eps_beta is a whole number.

Helix angle 0 gives ``Gear`` and ``GearPair`` objects equal, field for field and bit for bit,
to the spur ones built from the same numbers: nothing is divided by cos(0) that it changes,
and alpha_t is alpha_n itself there, not arctan(tan(alpha_n)).
"""

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ..errors import InputError
from .gear import Gear
from .pair import GearPair

HANDS = ("left", "right")
MAX_HELIX = np.radians(45.0)


@dataclass(frozen=True)
class HelicalGear:
    """One external helical (or, at helix angle 0, spur) gear, given in the normal section.

    Parameters
    ----------
    teeth : int
        Number of teeth z.
    normal_module : float
        Normal module m_n, mm (the generating rack's module).
    normal_pressure_angle : float
        Normal pressure angle alpha_n, rad.
    tip_radius, root_radius : float
        Tip and root radii, mm.
    face_width : float
        Face width b, mm.
    helix_angle : float
        Helix angle beta at the reference circle, rad, in [0, 45 deg).
    hand : {"left", "right"} or None
        Hand of the helix; None exactly when beta is 0 (a spur gear has none).
    profile_shift : float
        Profile-shift coefficient x_n (of the normal module).
    thinning : float
        Tooth thinning at the reference circle in the normal section, mm.
    fillet_radius : float
        Tip radius rho of the generating rack, normal section, mm.
    name : str
        Config section name, used in error messages (``geometry.pinion``).
    """

    teeth: int
    normal_module: float
    normal_pressure_angle: float
    tip_radius: float
    root_radius: float
    face_width: float
    helix_angle: float = 0.0
    hand: str | None = None
    profile_shift: float = 0.0
    thinning: float = 0.0
    fillet_radius: float = 0.0
    name: str = "geometry.gear"

    def __post_init__(self):
        _check_helix(self)
        _ = self.transverse  # the transverse section's own checks (``Gear``)

    @property
    def spur(self) -> bool:
        return self.helix_angle == 0.0

    @cached_property
    def hand_sign(self) -> int:
        """+1 right-hand, -1 left-hand, 0 spur."""
        return 0 if self.spur else (1 if self.hand == "right" else -1)

    @cached_property
    def transverse_module(self) -> float:
        """m_t = m_n / cos(beta), mm (ISO 21771)."""
        return self.normal_module / np.cos(self.helix_angle)

    @cached_property
    def transverse_pressure_angle(self) -> float:
        """alpha_t from tan(alpha_t) = tan(alpha_n) / cos(beta), rad (ISO 21771)."""
        if self.spur:
            return self.normal_pressure_angle
        return float(np.arctan(np.tan(self.normal_pressure_angle) / np.cos(self.helix_angle)))

    @cached_property
    def base_helix_angle(self) -> float:
        """beta_b from sin(beta_b) = sin(beta) cos(alpha_n), rad (ISO 21771)."""
        return float(np.arcsin(np.sin(self.helix_angle) * np.cos(self.normal_pressure_angle)))

    @cached_property
    def transverse(self) -> Gear:
        """The transverse section as a spur ``Gear`` (see the module docstring)."""
        cos_b = np.cos(self.helix_angle)
        an, at = self.normal_pressure_angle, self.transverse_pressure_angle
        rho = self.fillet_radius
        if at != an:
            rho = rho * (1.0 - np.sin(an)) / (1.0 - np.sin(at))
        return Gear(self.teeth, self.transverse_module, at, self.tip_radius, self.root_radius,
                    self.face_width, self.profile_shift * cos_b, self.thinning / cos_b, rho,
                    self.name)

    @property
    def pitch_radius(self) -> float:
        """Reference radius r = m_t z / 2, mm."""
        return self.transverse.pitch_radius

    @property
    def base_radius(self) -> float:
        """Base radius r_b = r cos(alpha_t), mm."""
        return self.transverse.base_radius

    @cached_property
    def lead(self) -> float:
        """Lead p_z = 2 pi r / tan(beta), mm (the same at every radius); inf for spur."""
        return np.inf if self.spur else 2.0 * np.pi * self.pitch_radius / np.tan(self.helix_angle)

    @cached_property
    def axial_pitch(self) -> float:
        """Axial pitch p_x = pi m_n / sin(beta), mm; inf for spur (ISO 21771)."""
        return np.inf if self.spur else np.pi * self.normal_module / np.sin(self.helix_angle)


@dataclass(frozen=True)
class RollPoints:
    """Where pair k touches at given positions and face coordinates: the distance ``path``
    from the start of contact along the path (mm), the roll lengths on the pinion's and the
    gear's flank (mm), and ``inside``, whether the point lies in the zone of action."""

    path: np.ndarray
    pinion: np.ndarray
    gear: np.ndarray
    inside: np.ndarray


@dataclass(frozen=True)
class HelicalPair:
    """Pinion (driver) and gear, helical or spur, on centre distance ``centre_distance`` (mm).
    The transverse quantities are those of ``transverse``, a ``GearPair`` of the sections."""

    pinion: HelicalGear
    gear: HelicalGear
    centre_distance: float

    def __post_init__(self):
        _check_helical_pair(self)
        _ = self.transverse  # the transverse pair's checks (``GearPair``)

    @cached_property
    def transverse(self) -> GearPair:
        return GearPair(self.pinion.transverse, self.gear.transverse, self.centre_distance)

    @property
    def helix_angle(self) -> float:
        return self.pinion.helix_angle

    @property
    def base_helix_angle(self) -> float:
        return self.pinion.base_helix_angle

    @property
    def face_width(self) -> float:
        """The face width b both gears share, the smaller of the two, mm."""
        return min(self.pinion.face_width, self.gear.face_width)

    @property
    def transverse_base_pitch(self) -> float:
        """p_bt = pi m_t cos(alpha_t), mm."""
        return self.transverse.base_pitch

    @cached_property
    def normal_base_pitch(self) -> float:
        """p_bn = pi m_n cos(alpha_n) = p_bt cos(beta_b), mm (ISO 21771)."""
        return np.pi * self.pinion.normal_module * np.cos(self.pinion.normal_pressure_angle)

    @property
    def operating_pressure_angle(self) -> float:
        """Transverse operating pressure angle alpha_wt, rad."""
        return self.transverse.operating_pressure_angle

    @cached_property
    def operating_helix_angle(self) -> float:
        """beta_w at the operating pitch circle: tan(beta_w) = tan(beta_b) / cos(alpha_wt)."""
        return float(np.arctan(np.tan(self.base_helix_angle)
                               / np.cos(self.operating_pressure_angle)))

    @property
    def transverse_contact_ratio(self) -> float:
        """eps_alpha = g_alpha / p_bt, the transverse pair's contact ratio."""
        return self.transverse.contact_ratio

    @cached_property
    def overlap_ratio(self) -> float:
        """eps_beta = b sin(beta) / (pi m_n) (ISO 21771)."""
        return self.face_width * np.sin(self.helix_angle) / (np.pi * self.pinion.normal_module)

    @property
    def total_contact_ratio(self) -> float:
        """eps_gamma = eps_alpha + eps_beta."""
        return self.transverse_contact_ratio + self.overlap_ratio

    @cached_property
    def mean_contact_line_length(self) -> float:
        """Mean total length of the contact lines over a cycle, b eps_alpha / cos(beta_b), mm
        (ISO 6336-1)."""
        return self.face_width * self.transverse_contact_ratio / np.cos(self.base_helix_angle)

    def contact_line_length(self, position):
        """Total length (mm) of the contact lines inside the zone of action at cycle ratios
        ``position`` (any shape; periodic with period 1): the sum over the pairs of each
        line's part inside the rectangle g_alpha x b, inclined at beta_b to the axis."""
        c = np.mod(np.asarray(position, float), 1.0)
        g, b, p = self.transverse.path_of_contact, self.face_width, self.transverse_base_pitch
        t = np.tan(self.base_helix_angle)
        spread = b * t  # the path one line spans across the face
        k = np.arange(np.floor(-(g + spread) / p) - 1, np.ceil(1 + spread / p) + 2)
        mid = (c[..., None] - k) * p  # each line's distance along the path at z = 0
        if t == 0.0:
            across = np.where((mid >= 0.0) & (mid <= g), b, 0.0)
        else:
            lo = np.maximum(mid - 0.5 * spread, 0.0)
            hi = np.minimum(mid + 0.5 * spread, g)
            across = np.clip(hi - lo, 0.0, None) / t  # the line's extent along the face
        return across.sum(axis=-1) / np.cos(self.base_helix_angle)

    def path_position(self, position, face, tooth=0):
        """Distance (mm) from the start of contact along the path at which pair ``tooth``
        touches at cycle ratio ``position`` and face coordinate ``face`` (mm), broadcast:
        (c - k) p_bt + h z tan(beta_b)."""
        c, z = np.asarray(position, float), np.asarray(face, float)
        u = (c - tooth) * self.transverse_base_pitch
        h = self.pinion.hand_sign
        return u if h == 0 else u + h * z * np.tan(self.base_helix_angle)

    def roll_lengths(self, position, face, tooth=0) -> RollPoints:
        """Roll lengths (mm) on the pinion's and the gear's drive flank of pair ``tooth`` at
        ``position`` (cycle ratio) and ``face`` (mm from the middle of the face)."""
        u = self.path_position(position, face, tooth)
        t = self.transverse
        s1 = t.start_of_contact + u
        z = np.broadcast_to(np.asarray(face, float), np.shape(u))
        inside = (u >= 0.0) & (u <= t.path_of_contact) & (np.abs(z) <= 0.5 * self.face_width)
        return RollPoints(u, s1, t.line_of_action_length - s1, inside)


def _check_helix(g: HelicalGear):
    n, beta = g.name, g.helix_angle
    for field in ("normal_module", "face_width"):
        v = getattr(g, field)
        if not np.isfinite(v) or v <= 0:
            raise InputError(f"{n}.{field}", f"must be positive, got {v}")
    if not np.isfinite(beta) or not 0.0 <= beta < MAX_HELIX:
        raise InputError(f"{n}.helix_angle", f"must lie in [0, 45) degrees, got "
                         f"{np.degrees(beta):.6g}")
    if beta == 0.0 and g.hand is not None:
        raise InputError(f"{n}.hand", f"a spur gear (helix angle 0) has no hand, got {g.hand!r}")
    if beta != 0.0 and g.hand not in HANDS:
        raise InputError(f"{n}.hand", f"a helix angle of {np.degrees(beta):.6g} degrees needs "
                         f"a hand, one of {HANDS}, got {g.hand!r}")
    if not 0.0 < g.normal_pressure_angle < np.radians(45):
        raise InputError(f"{n}.normal_pressure_angle", "must lie in (0, 45) degrees")
    at = g.transverse_pressure_angle
    if at >= np.radians(45):
        raise InputError(f"{n}.helix_angle", f"makes the transverse pressure angle "
                         f"arctan(tan(alpha_n) / cos(beta)) {np.degrees(at):.4g} degrees: it "
                         "must stay below 45 (a smaller helix or pressure angle)")


def _check_helical_pair(pair: HelicalPair):
    p, g = pair.pinion, pair.gear
    if p.normal_module != g.normal_module or p.normal_pressure_angle != g.normal_pressure_angle:
        raise InputError("geometry.gear.normal_module", "pinion and gear must share the normal "
                         "module and the normal pressure angle (one rack cuts both)")
    if p.helix_angle != g.helix_angle:
        raise InputError("geometry.gear.helix_angle", f"must equal the pinion's "
                         f"({np.degrees(p.helix_angle):.6g} degrees): parallel axes mesh at "
                         "one helix angle")
    if p.hand is not None and p.hand == g.hand:
        raise InputError("geometry.gear.hand", f"an external pair's hands are opposite: the "
                         f"pinion is {p.hand}-handed, so the gear must be "
                         f"{'left' if p.hand == 'right' else 'right'}-handed")
