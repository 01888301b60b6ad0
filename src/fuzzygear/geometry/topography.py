"""Measured or per-tooth flanks: a topography grid of deviations over roll length and face
width, read from a CSV file (units: mm; the file's deviations in um).

**The file** is a CSV table in long format, one point a row, with one header row naming its
columns (units in the names; the order of columns and rows is free, blank lines are skipped):

=================  ===========================================================================
``roll_mm``        roll length s = sqrt(r^2 - r_b^2) of the point, mm; or instead
``diameter_mm``    its diameter 2 r, mm (a measuring machine's profile axis), turned into s
``face_mm``        face coordinate z, mm from the middle of the face (-b/2 at face end I)
``deviation_um``   the flank's deviation from the exact involute helicoid there, um, plus
                   material (the flank proud of it; a relief or wear is negative), along the
                   normal in the transverse plane, as ``geometry.flank`` and ``geometry.lead``
``tooth``          optional: the tooth (0 .. z - 1, in mesh order, as ``pitch_deviations``);
                   without it the grid is every tooth's
``flank``          optional: ``+`` (the drive flank when the pinion turns counter-clockwise,
                   ``geometry.gear``) or ``-``; without it the grid is both flanks'
=================  ===========================================================================

For example (one tooth's drive flank, a 3 x 2 grid)::

    tooth,flank,roll_mm,face_mm,deviation_um
    3,+,17.8,-10,-4.0
    3,+,25.6,-10,-1.5
    ...

Each (tooth, flank) grid must be whole: every roll length with every face coordinate exactly
once (the spacing may vary), two values at least along each, spanning the active flank, from
the start of the active profile to the tip and from face end to face end (to 1 um). A measuring
machine's trace covers its evaluation range only (ISO 1328-1 trims the ends): extend it to the
flank's ends before, the reader does not guess what lies beyond. Flanks without a grid are
exact. Between the points the deviation is bilinear (``scipy.interpolate.RegularGridInterpolator``).

A file that is not this (binary, not UTF-8, missing or unknown columns, a cell that is not a
finite number, a tooth or flank out of range, a point twice or a grid with holes, one that does
not cover the flank) is refused with one line naming the file and the line.
"""

from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..output.csvtext import csv_rows

COVER = 1e-3  # mm: how near the grid must come to each end of the flank
FLANKS = ("+", "-")
KNOWN = ("roll_mm", "diameter_mm", "face_mm", "deviation_um", "tooth", "flank")


@dataclass(frozen=True, eq=False)
class FlankGrid:
    """One flank's deviations ``values`` (mm, shape (roll.size, face.size)) on the ascending
    roll lengths ``roll`` and face coordinates ``face`` (mm)."""

    roll: np.ndarray
    face: np.ndarray
    values: np.ndarray

    @cached_property
    def _interpolate(self):
        from scipy.interpolate import RegularGridInterpolator

        return RegularGridInterpolator((self.roll, self.face), self.values, method="linear")

    def __call__(self, s, z):
        """Plus material (mm) at roll lengths ``s`` and face coordinates ``z`` (mm, broadcast),
        bilinear; points within ``COVER`` beyond the grid take its edge."""
        s, z = np.broadcast_arrays(np.asarray(s, float), np.asarray(z, float))
        pts = np.stack([np.clip(s, self.roll[0], self.roll[-1]),
                        np.clip(z, self.face[0], self.face[-1])], axis=-1)
        return self._interpolate(pts)


@dataclass(frozen=True)
class Topography:
    """A gear's flank grids by (tooth, flank); a key's tooth or flank is None where the file
    gave the grid to every tooth or both flanks. ``source``: the file."""

    grids: dict
    source: str = ""

    def grid(self, tooth, flank):
        """The grid of ``tooth``'s ``flank`` (``+`` or ``-``), or None: an exact flank."""
        for key in ((tooth, flank), (tooth, None), (None, flank), (None, None)):
            if key in self.grids:
                return self.grids[key]
        return None

    def deviation(self, tooth, flank, s, z):
        """Plus material (mm) of ``tooth``'s ``flank`` at roll lengths ``s`` and face
        coordinates ``z`` (mm); 0 on a flank without a grid."""
        g = self.grid(tooth, flank)
        return np.zeros(np.broadcast_shapes(np.shape(s), np.shape(z))) if g is None else g(s, z)


def read_topography(path, s_active, face_width, base_radius=None, teeth=None) -> Topography:
    """Read and check a flank topography CSV file (module docstring).

    Parameters
    ----------
    path : str or Path
        The file.
    s_active : tuple of float
        The active flank's roll lengths (start of the active profile, tip), mm, that each grid
        must span.
    face_width : float
        b, mm: each grid must span -b/2 to b/2.
    base_radius : float, optional
        r_b, mm, needed for a ``diameter_mm`` column.
    teeth : int, optional
        z: the teeth a ``tooth`` column may name are 0 .. z - 1.

    Raises
    ------
    InputError
        Naming the file and the line, and what is allowed.
    """
    path = Path(path)
    header, rows = _rows(path)
    col = _columns(path, header, base_radius)
    points = {}  # (tooth, flank) -> {(s, z): (value, line)}
    for n, cells in rows:
        if len(cells) != len(header):
            raise InputError(str(path), f"line {n} has {len(cells)} cells, the header "
                             f"{len(header)}")
        key, s, z, v = _point(path, n, cells, col, base_radius, teeth)
        grid = points.setdefault(key, {})
        if (s, z) in grid:
            raise InputError(str(path), f"line {n}: the point ({s:g}, {z:g}) mm is given "
                             f"twice{_which(key)} (first on line {grid[(s, z)][1]})")
        grid[(s, z)] = (v, n)
    if not points:
        raise InputError(str(path), "a header and no rows: a topography needs a row per point")
    if (len({k[0] is None for k in points}) > 1) or (len({k[1] is None for k in points}) > 1):
        raise InputError(str(path), "blank and given tooth or flank cells mixed")
    grids = {key: _grid(path, key, pts, s_active, face_width) for key, pts in points.items()}
    return Topography(grids, str(path))


def _rows(path):
    header, rows = csv_rows(path, "a flank topography", "a topography needs a header "
                            "(roll_mm,face_mm,deviation_um) and a row per point")
    return header, [(n, [c.strip() for c in cells]) for n, cells in rows]


def _columns(path, header, base_radius):
    unknown = [h for h in header if h not in KNOWN]
    if unknown:
        raise InputError(str(path), f"line 1: unknown column {unknown[0]!r}: the columns are "
                         f"{', '.join(KNOWN)}")
    twice = sorted({h for h in header if header.count(h) > 1})
    if twice:
        raise InputError(str(path), f"line 1: column {twice[0]} appears twice")
    axis = [h for h in ("roll_mm", "diameter_mm") if h in header]
    if len(axis) != 1:
        raise InputError(str(path), "line 1: needs one of roll_mm and diameter_mm, got "
                         f"{len(axis)}")
    missing = [h for h in ("face_mm", "deviation_um") if h not in header]
    if missing:
        raise InputError(str(path), f"line 1: no column {missing[0]}: a topography needs "
                         f"{axis[0]}, face_mm, deviation_um")
    if axis[0] == "diameter_mm" and base_radius is None:
        raise InputError(str(path), "line 1: a diameter_mm column needs the gear's base "
                         "radius to turn diameters into roll lengths")
    return {h: i for i, h in enumerate(header)}


def _number(path, n, cells, col, name):
    text = cells[col[name]]
    try:
        v = float(text)
    except ValueError:
        v = np.nan
    if not np.isfinite(v):
        raise InputError(str(path), f"line {n}: {name} {text!r} is not a finite number")
    return v


def _point(path, n, cells, col, base_radius, teeth):
    if "roll_mm" in col:
        s = _number(path, n, cells, col, "roll_mm")
    else:
        d = _number(path, n, cells, col, "diameter_mm")
        if 0.5 * d < base_radius:
            raise InputError(str(path), f"line {n}: diameter_mm {d:g} lies inside the base "
                             f"circle ({2 * base_radius:.4f} mm): no involute there")
        s = float(np.sqrt((0.5 * d) ** 2 - base_radius**2))
    z = _number(path, n, cells, col, "face_mm")
    v = 1e-3 * _number(path, n, cells, col, "deviation_um")
    tooth = flank = None
    if "tooth" in col:
        text = cells[col["tooth"]]
        if not text.isdigit() or (teeth is not None and int(text) >= teeth):
            top = f"0 .. {teeth - 1}" if teeth is not None else "a whole number >= 0"
            raise InputError(str(path), f"line {n}: tooth {text!r} must be {top}")
        tooth = int(text)
    if "flank" in col:
        flank = cells[col["flank"]]
        if flank not in FLANKS:
            raise InputError(str(path), f"line {n}: flank {flank!r} must be + or -")
    return (tooth, flank), s, z, v


def _which(key):
    tooth, flank = key
    parts = ([f"tooth {tooth}"] if tooth is not None else []) + (
        [f"flank {flank}"] if flank is not None else [])
    return f" on {', '.join(parts)}" if parts else ""


def _grid(path, key, pts, s_active, face_width):
    """The whole grid of one flank's points, or the refusal naming its first hole."""
    roll = np.array(sorted({s for s, _ in pts}))
    face = np.array(sorted({z for _, z in pts}))
    where = _which(key)
    if roll.size < 2 or face.size < 2:
        raise InputError(str(path), f"the grid{where} has {roll.size} roll length(s) and "
                         f"{face.size} face coordinate(s): bilinear needs two of each at least")
    if len(pts) != roll.size * face.size:
        hole = next((s, z) for s in roll for z in face if (s, z) not in pts)
        raise InputError(str(path), f"the grid{where} is not whole: {roll.size} roll lengths "
                         f"by {face.size} face coordinates need {roll.size * face.size} points, "
                         f"got {len(pts)} (none at roll {hole[0]:g} mm, face {hole[1]:g} mm)")
    values = np.array([[pts[(s, z)][0] for z in face] for s in roll])
    half = 0.5 * face_width
    for name, lo, hi, need_lo, need_hi in (("roll", roll[0], roll[-1], *s_active),
                                           ("face", face[0], face[-1], -half, half)):
        if lo > need_lo + COVER or hi < need_hi - COVER:
            raise InputError(str(path), f"the grid{where} spans {name} {lo:g} to {hi:g} mm, "
                             f"short of the active flank's {need_lo:.4f} to {need_hi:.4f} mm")
    return FlankGrid(roll, face, values)
