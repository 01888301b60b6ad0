"""Involute gear geometry: single gears, spur and helical pairs and their checks (mm, rad)."""

from .gear import Gear
from .helical import HelicalGear, HelicalPair
from .involute import flank_points, inv, inv_inverse, roll_angle
from .pair import GearPair

__all__ = ["Gear", "GearPair", "HelicalGear", "HelicalPair", "flank_points", "inv", "inv_inverse",
           "roll_angle"]
