"""A spur gear pair on a given centre distance, with the checks that it can run (mm, rad).

Frame used throughout fuzzygear: pinion centre at the origin, gear centre at (a, 0). The pinion
turns counter-clockwise and drives the gear with its "+" flanks along the line of action from
T1 = rb1 e(-alpha_w) towards T2; the back ("-") flanks mesh along the mirror line.
"""

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ..errors import InputError
from .gear import Gear
from .involute import inv


@dataclass(frozen=True)
class GearPair:
    """Pinion (driver by default) and gear on centre distance ``centre_distance`` (mm)."""

    pinion: Gear
    gear: Gear
    centre_distance: float

    def __post_init__(self):
        _check_pair(self)

    @cached_property
    def rb_sum(self) -> float:
        return self.pinion.base_radius + self.gear.base_radius

    @cached_property
    def operating_pressure_angle(self) -> float:
        """Operating pressure angle alpha_w, from cos(alpha_w) = (rb1 + rb2)/a, rad."""
        return float(np.arccos(self.rb_sum / self.centre_distance))

    @cached_property
    def base_pitch(self) -> float:
        return self.pinion.base_pitch

    @cached_property
    def line_of_action_length(self) -> float:
        """Length T1T2 of the line of action between the base-circle tangent points, mm."""
        return self.centre_distance * np.sin(self.operating_pressure_angle)

    @cached_property
    def start_of_contact(self) -> float:
        """Distance from T1 along the line of action where contact starts (gear tip), mm."""
        g = self.gear
        return self.line_of_action_length - np.sqrt(g.tip_radius**2 - g.base_radius**2)

    @cached_property
    def end_of_contact(self) -> float:
        """Distance from T1 where contact ends (pinion tip), mm."""
        p = self.pinion
        return float(np.sqrt(p.tip_radius**2 - p.base_radius**2))

    @cached_property
    def path_of_contact(self) -> float:
        """Length of the path of contact g_alpha, mm."""
        return self.end_of_contact - self.start_of_contact

    @cached_property
    def contact_ratio(self) -> float:
        """Transverse contact ratio eps_alpha = g_alpha / p_b."""
        return self.path_of_contact / self.base_pitch

    @cached_property
    def working_pitch_radii(self):
        """Operating pitch radii (rw1, rw2), mm."""
        c = np.cos(self.operating_pressure_angle)
        return self.pinion.base_radius / c, self.gear.base_radius / c

    @cached_property
    def backlash(self) -> float:
        """Circumferential backlash at the operating pitch circle, j_wt, mm."""
        aw = self.operating_pressure_angle
        rw1, _ = self.working_pitch_radii
        p, g = self.pinion, self.gear
        space = 2.0 * np.pi / p.teeth - 2.0 * (p.half_base_angle - inv(aw))
        return rw1 * (space - 2.0 * (g.half_base_angle - inv(aw)) * g.teeth / p.teeth)

    @cached_property
    def normal_backlash(self) -> float:
        """Backlash along the line of action, j_bn = j_wt cos(alpha_w), mm."""
        return self.backlash * np.cos(self.operating_pressure_angle)

    @cached_property
    def gear_phase(self) -> float:
        """Angle eps2 (rad) added to the gear's tooth angles so that rigid "+" flanks touch
        at TE = theta1 rb1 + theta2 rb2 = 0."""
        aw = self.operating_pressure_angle
        p, g = self.pinion, self.gear
        return (
            self.rb_sum * inv(aw)
            - p.base_radius * p.half_base_angle
            - g.base_radius * g.half_base_angle
        ) / g.base_radius

    @cached_property
    def pinion_angle_at_start(self) -> float:
        """Pinion angle (rad) at which tooth 0's "+" flank is at the start of contact."""
        p = self.pinion
        return (
            self.start_of_contact / p.base_radius
            - p.half_base_angle
            - self.operating_pressure_angle
        )

    @cached_property
    def single_pair_fraction(self) -> float:
        """Fraction of a mesh cycle with one pair in contact (unloaded): 2 - eps_alpha."""
        return max(0.0, 2.0 - self.contact_ratio) if self.contact_ratio < 2 else 0.0

    def swapped(self) -> "GearPair":
        """The same pair with the roles of pinion and gear exchanged (the gear drives)."""
        return GearPair(self.gear, self.pinion, self.centre_distance)


def _check_pair(pair: GearPair):
    p, g, a = pair.pinion, pair.gear, pair.centre_distance
    if not np.isclose(p.base_pitch, g.base_pitch, rtol=1e-12):
        raise InputError(
            "geometry.gear.module", "pinion and gear must share module and pressure angle"
        )
    if not np.isfinite(a) or a <= pair.rb_sum:
        raise InputError(
            "geometry.centre_distance",
            f"must exceed the sum of the base radii ({pair.rb_sum:.4f} mm), got {a}",
        )
    if p.tip_radius + g.root_radius >= a:
        raise InputError(
            "geometry.centre_distance",
            f"pinion tip circle reaches the gear's root circle at a = {a} mm (no tip clearance)",
        )
    if g.tip_radius + p.root_radius >= a:
        raise InputError(
            "geometry.centre_distance",
            f"gear tip circle reaches the pinion's root circle at a = {a} mm (no tip clearance)",
        )
    if pair.backlash < -1e-9:
        raise InputError(
            "geometry.centre_distance",
            f"the pair cannot run at a = {a} mm: the teeth jam (backlash "
            f"{pair.backlash:.4g} mm < 0); increase it or thin the teeth",
        )
    if pair.start_of_contact < p.form_roll_length:
        raise InputError(
            "geometry.gear.tip_diameter",
            "tip interference: the gear's tip reaches the pinion's fillet below its form circle",
        )
    mate_start = pair.line_of_action_length - pair.end_of_contact
    if mate_start < g.form_roll_length:
        raise InputError(
            "geometry.pinion.tip_diameter",
            "tip interference: the pinion's tip reaches the gear's fillet below its form circle",
        )
    if p.tip_radius + g.tip_radius <= a:
        raise InputError(
            "geometry.centre_distance",
            f"{a} mm keeps the gears apart: the tip circles ({p.tip_radius:g} + "
            f"{g.tip_radius:g} mm) do not reach each other",
        )
    if pair.contact_ratio < 1.0:
        raise InputError(
            "geometry.tip_diameter",
            f"contact ratio {pair.contact_ratio:.4f} is below 1: the pair cannot transmit "
            "motion continuously (larger tip diameters needed)",
        )
