"""Flank modifications and manufacturing deviations of one gear (mm, rad).

Everything here is a deviation of the flank from the exact involute along its normal, as plus
material (positive: the flank stands proud of the involute and meets its mate earlier; a relief
is negative), against the roll length ``s`` (mm): the unwound length of the base-circle tangent
from its tangent point to the flank point, so ``s = sqrt(r^2 - rb^2)`` at radius r and the line
of action carries it one to one.

Profile (the same on every tooth and on both flanks):

* tip relief C_a from roll ``s_ta`` (default: the highest point of single-tooth contact, a
  "long" relief) to the tip, root relief C_f from the start of the active profile (SAP) to
  ``s_fa`` (default: the lowest point of single-tooth contact); each linear, parabolic, or an
  arc through both ends tangent to the involute at its start;
* profile crowning C_alpha: a parabola over the active profile, -C_alpha at both ends, 0 at its
  middle;
* profile slope: the modification C_Halpha and the deviation f_Halpha (ISO 1328-1), each
  linear over the active profile, + half its value at the tip, - half at the SAP;
* profile form deviation: a sinusoid of amplitude A and period P (roll length) from the SAP.

Per tooth: the single pitch deviations f_pt,k (ISO 1328-1: along the reference circle, in the
direction that moves tooth k's drive flank towards its mate; they sum to zero round the gear).
Tooth k's flanks sit at the cumulative deviation F_p,k = sum_(i<=k) f_pt,i (less its mean over
the teeth: a common offset only turns the gear); along the flank normal that is
F_p,k rb / r = F_p,k cos(alpha), plus material on the drive flank and minus on the back flank
(the tooth has turned).

Per gear: runout as an eccentricity e of the geometric centre from the axis of rotation, at
angle ``phase`` from tooth 0's centre line (counter-clockwise, in the gear's frame); the
contact sees it as the projection of the centre's displacement on the contact normal, so a
rigid pair's TE varies once per revolution with amplitude e (its radial part e sin(alpha_w)
changes the centre distance, its tangential part e cos(alpha_w) advances the teeth).
"""

from dataclasses import dataclass

import numpy as np

from ..errors import InputError

SHAPES = ("linear", "parabolic", "arc")


@dataclass(frozen=True)
class FlankSpec:
    """One gear's modifications and deviations, lengths in mm (see the module docstring).

    ``s_active`` is the active profile's roll range (SAP, tip); ``s_ta`` and ``s_fa`` the
    roll lengths where the tip relief starts and the root relief ends.
    """

    s_active: tuple
    tip_relief: float = 0.0
    s_ta: float = 0.0
    tip_shape: str = "linear"
    root_relief: float = 0.0
    s_fa: float = 0.0
    root_shape: str = "linear"
    crowning: float = 0.0
    slope: float = 0.0
    form_amplitude: float = 0.0
    form_period: float = 1.0
    pitch: tuple = ()  # F_p,k along the normal, per tooth (mm)
    runout: float = 0.0
    runout_phase: float = 0.0

    @property
    def perfect(self) -> bool:
        """No modification and no deviation at all."""
        return (self.tip_relief == 0 and self.root_relief == 0 and self.crowning == 0
                and self.slope == 0 and self.form_amplitude == 0 and self.runout == 0
                and not any(self.pitch))

    def profile(self, s):
        """Plus material (mm) of the profile at roll lengths ``s`` (mm): every tooth's."""
        s = np.asarray(s, float)
        sa, se = self.s_active
        length = se - sa
        u = (s - sa) / length - 0.5  # -0.5 at the SAP, 0.5 at the tip
        out = self.slope * u - self.crowning * (2.0 * u) ** 2
        if self.form_amplitude:
            out = out + self.form_amplitude * np.sin(2.0 * np.pi * (s - sa) / self.form_period)
        if self.tip_relief:
            out = out - relief(s - self.s_ta, se - self.s_ta, self.tip_relief, self.tip_shape)
        if self.root_relief:
            out = out - relief(self.s_fa - s, self.s_fa - sa, self.root_relief, self.root_shape)
        return out


def relief(x, extent, amount, shape):
    """Material removed by a relief of ``amount`` (mm) at distance ``x`` (mm of roll length)
    into it; ``amount`` at ``x = extent``, nothing for x <= 0."""
    x = np.clip(np.asarray(x, float), 0.0, None)
    if shape == "linear":
        return amount * x / extent
    if shape == "parabolic":
        return amount * (x / extent) ** 2
    # circular arc tangent to the involute at the relief's start, through (extent, amount)
    radius = (extent**2 + amount**2) / (2.0 * amount)
    return radius - np.sqrt(np.maximum(radius**2 - x**2, 0.0))


def roll_length(gear, diameter):
    return float(np.sqrt(max((0.5 * diameter) ** 2 - gear.base_radius**2, 0.0)))


@dataclass(frozen=True)
class FlankInput:
    """One gear's flank keys as the config gives them (diameters in mm, None: default)."""

    tip_relief: float = 0.0
    tip_relief_start: float | None = None
    tip_relief_shape: str = "linear"
    root_relief: float = 0.0
    root_relief_end: float | None = None
    root_relief_shape: str = "linear"
    profile_crowning: float = 0.0
    profile_slope_modification: float = 0.0
    profile_slope_deviation: float = 0.0
    profile_form_amplitude: float = 0.0
    profile_form_period: float | None = None
    pitch_deviations: tuple | None = None
    pitch_deviation_random: float = 0.0
    pitch_seed: int = 0
    runout: float = 0.0
    runout_phase: float = 0.0


def active_rolls(pair, side):
    """Roll lengths (SAP, tip) of ``side``'s active profile and of its single-contact points
    (lowest, highest), mm."""
    la, pb = pair.line_of_action_length, pair.base_pitch
    s0, s1 = pair.start_of_contact, pair.end_of_contact  # from T1, pinion roll lengths
    if side == "pinion":
        return (s0, s1), (s1 - pb, s0 + pb)
    return (la - s1, la - s0), (la - s0 - pb, la - s1 + pb)


def flank_spec(pair, side, given: FlankInput) -> FlankSpec:
    """Resolve and check ``side``'s flank keys on ``pair``: one-line errors name the key."""
    g = getattr(pair, side)
    key = f"geometry.{side}"
    (sa, se), (lpsc, hpsc) = active_rolls(pair, side)
    for name in ("tip_relief", "root_relief", "profile_crowning", "profile_form_amplitude",
                 "runout", "pitch_deviation_random"):
        if getattr(given, name) < 0:
            raise InputError(f"{key}.{name}", f"must be >= 0 mm, got {getattr(given, name):g}")
    s_ta = hpsc if given.tip_relief_start is None else roll_length(g, given.tip_relief_start)
    s_fa = lpsc if given.root_relief_end is None else roll_length(g, given.root_relief_end)
    if given.tip_relief and not sa < s_ta < se:
        raise InputError(f"{key}.tip_relief_start", "must lie on the active profile, between "
                         f"the diameters {_d(g, sa):.3f} and {_d(g, se):.3f} mm (SAP to tip), "
                         f"got {_d(g, s_ta):.3f}")
    if given.root_relief and not sa < s_fa < se:
        raise InputError(f"{key}.root_relief_end", "must lie on the active profile, between "
                         f"the diameters {_d(g, sa):.3f} and {_d(g, se):.3f} mm, got "
                         f"{_d(g, s_fa):.3f}")
    if given.tip_relief and given.root_relief and s_fa >= s_ta:
        raise InputError(f"{key}.root_relief_end", "the root relief must end below the tip "
                         "relief's start")
    for name in ("tip_relief_shape", "root_relief_shape"):
        if getattr(given, name) not in SHAPES:
            raise InputError(f"{key}.{name}", f"must be one of {SHAPES}")
    period = given.profile_form_period or (se - sa) / 3.0
    if period <= 0:
        raise InputError(f"{key}.profile_form_period", "must be > 0 mm")
    pitch = _pitch(g, key, given)
    spec = FlankSpec(
        s_active=(sa, se), tip_relief=given.tip_relief, s_ta=s_ta,
        tip_shape=given.tip_relief_shape, root_relief=given.root_relief, s_fa=s_fa,
        root_shape=given.root_relief_shape, crowning=given.profile_crowning,
        slope=given.profile_slope_modification + given.profile_slope_deviation,
        form_amplitude=given.profile_form_amplitude, form_period=period,
        pitch=tuple(_positions(pitch) * g.base_radius / g.pitch_radius), runout=given.runout,
        runout_phase=given.runout_phase)
    if not spec.perfect:
        from .bounds import check_profile

        check_profile(g, key, spec, given)  # no more than the tooth can take
    return spec


def _positions(f):
    """Cumulative pitch deviations F_p,k of single ones f_pt,k, about their mean: turning every
    tooth by the same angle turns the gear, which the TE does not see."""
    cum = np.cumsum(f)
    return cum - cum.mean()


def _pitch(g, key, given):
    """Single pitch deviations f_pt,k (mm) of the gear's teeth."""
    if given.pitch_deviations is not None and given.pitch_deviation_random:
        raise InputError(f"{key}.pitch_deviations", "give a list or pitch_deviation_random, "
                         "not both")
    if given.pitch_deviations is not None:
        f = np.asarray(given.pitch_deviations, float)
        if f.size != g.teeth:
            raise InputError(f"{key}.pitch_deviations", f"needs one value per tooth ({g.teeth}),"
                             f" got {f.size}")
        if abs(f.sum()) > 1e-9 + 1e-9 * np.abs(f).sum():
            raise InputError(f"{key}.pitch_deviations", f"must sum to zero round the gear (the "
                             f"pitches close the circle), got {f.sum():.3g} mm")
        return f
    if given.pitch_deviation_random:
        # uniform within +-A, the mean removed so that the pitches close the circle
        f = np.random.default_rng(given.pitch_seed).uniform(
            -given.pitch_deviation_random, given.pitch_deviation_random, g.teeth)
        return f - f.mean()
    return np.zeros(g.teeth)


def _d(g, s):
    return 2.0 * float(np.hypot(g.base_radius, s))
