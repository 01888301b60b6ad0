"""Files written by the commands (CSV with units in the column names)."""

import csv
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InputError
from .atomic import atomic_open
from .csvtext import csv_rows


def write_sweep_csv(res, path):
    """``sweep.csv``: pinion speed and mesh frequency (rad/s), DTE peak-to-peak and RMS (um),
    dynamic mesh-force factor, the drift between the first and last cycle read (% of the
    DTE peak-to-peak; ``SweepResult.drift``) and the mesh cycles settled before reading."""
    nan = np.full(res.speeds.size, np.nan)
    drift = res.drift if res.drift is not None else nan
    settled = res.settled if res.settled is not None else nan
    with atomic_open(path, "w", newline="") as fh:
        wr = csv.writer(fh)
        wr.writerow(["speed_rad_s", "mesh_frequency_rad_s", "dte_pp_um", "dte_rms_um",
                     "mesh_force_factor", "drift_pct", "settled_cycles"])
        for row in zip(res.speeds, res.mesh_frequency, res.dte_pp, res.dte_rms,
                       res.force_factor, 100.0 * drift, settled, strict=True):
            wr.writerow([f"{v:.8g}" for v in row])
    return path


def write_ste_csv(result, path):
    """``ste.csv``: cycle_ratio, ste_um, pairs_in_contact, angles (rad), the driver's rotation
    since the start (deg), the teeth in contact (driver/driven tooth numbers, in mesh order, of
    each loaded drive-flank pair), pair forces (N) and load shares.

    Written a block of rows at a time, each row by one format string (what ``csv.writer``
    writes: no field here needs quoting), in time linear in the rows: a row at a time it was
    quadratic (each row recomputed the whole ``pairs_in_contact`` and ``ste_um``), 118 s for
    the 40,960 positions of 640 mesh cycles."""
    path = Path(path)
    cols = ["cycle_ratio", "ste_um", "pairs_in_contact", "theta1_rad", "theta2_rad",
            "driver_rotation_deg", "teeth_in_contact"]
    cols += [f"force_pair_{k}_N" for k in result.teeth]
    cols += [f"back_force_pair_{k}_N" for k in result.teeth]
    cols += [f"share_pair_{k}" for k in result.teeth]
    n, pairs = result.cycle_ratio.size, len(result.teeth)
    z1 = result.teeth_per_gear[0]
    rotation = 360.0 * result.cycle_ratio / z1 if z1 else np.full(n, np.nan)
    numbers = (result.cycle_ratio, result.ste_um, result.pairs_in_contact, result.theta1,
               result.theta2, rotation)
    share = result.load_sharing  # each a property computed once, not once a block
    d1, d2 = result.tooth_numbers() if z1 else (None, None)
    row = ",".join(["%.6f", "%.8g", "%d", "%.12g", "%.12g", "%.8g", "%s"]
                   + ["%.8g"] * (2 * pairs) + ["%.6g"] * pairs) + "\r\n"
    with atomic_open(path, "w", newline="") as fh:
        fh.write(",".join(cols) + "\r\n")
        for start in range(0, n, ROWS):
            part = slice(start, start + ROWS)
            table = np.column_stack([v[part] for v in numbers] + [
                result.force[part], result.back_force[part], share[part]])
            teeth = (_teeth_in_contact(d1[part], d2[part], result.force[part]) if z1
                     else [""] * len(table))
            fh.write("".join(row % (*r[:6], t, *r[6:])
                             for r, t in zip(table.tolist(), teeth, strict=True)))
    return path


ROWS = 8192  # rows formatted at once: a few MB of text, whatever the number of positions


def _teeth_in_contact(d1, d2, force):
    """"d1/d2 ..." of each row: the tooth numbers of the pairs whose drive flanks carry
    ``force``."""
    names = np.char.add(np.char.add(d1.astype(str), "/"), d2.astype(str))
    names = np.where(force > 0, names, "")
    return [" ".join(filter(None, cells)) for cells in names.tolist()]


def write_ste_outputs(result, out, drawer=None, extra=()):
    """``ste.csv`` and ``ste.png`` (over several mesh cycles: the STE against the driver's
    rotation, and ``ste_spectrum.png``) into folder ``out``, and the ``extra`` figures
    [(plot function's name in ``figures``, its arguments, path)]; the figures by the ``drawer``
    (``drawing.helper``) if given. Returns (files, mesh cycles)."""
    out = Path(out)
    cycles = 1 if result.mesh_cycle is None else int(result.mesh_cycle.max()) + 1
    files = [write_ste_csv(result, out / "ste.csv")]
    if cycles == 1:
        figures = [("plot_ste", (result,), out / "ste.png")]
    else:
        from ..model.spectrum import ste_spectrum

        figures = [("plot_ste_rotation", (result,), out / "ste.png"),
                   ("plot_spectrum", (ste_spectrum(result),), out / "ste_spectrum.png")]
    figures = [*extra, *figures]
    if drawer is None:
        done = [draw_named(*f) for f in figures]
    else:
        from .drawing import run_all

        done = run_all(drawer, [(draw_named, f) for f in figures])
    return files + done[len(extra):], cycles


def draw_named(name, args, path):
    """Save ``figures.<name>(*args)`` as ``path``; returns the path."""
    from . import figures

    figures.save(getattr(figures, name)(*args), path)
    return path


def write_fem_csv(rows, torque, path):
    """``fem_ste.csv``, the columns of ``ste.csv`` that the FE model gives: cycle_ratio, ste_um,
    pairs_in_contact, the normal force of each pair (N, pairs numbered as in ``ste.csv``) and
    its share, then the mesh size and the torque (N mm)."""
    path = Path(path)
    ks = sorted({k for r in rows for k in r["pairs"]})
    cols = ["cycle_ratio", "ste_um", "pairs_in_contact"]
    cols += [f"force_pair_{k}_N" for k in ks] + [f"share_pair_{k}" for k in ks]
    cols += ["nodes", "torque_Nmm"]
    with atomic_open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(cols)
        for r in rows:
            force = dict(zip(r["pairs"], r["pair_force_N"], strict=True))
            total = sum(force.values()) or 1.0
            row = [f"{r['cycle_ratio']:.6f}", f"{r['ste_um']:.8g}", r["pairs_in_contact"]]
            row += [f"{force.get(k, 0.0):.8g}" for k in ks]
            row += [f"{force.get(k, 0.0) / total:.6g}" for k in ks]
            w.writerow(row + [r["nodes"], f"{torque:g}"])
    return path


@dataclass(frozen=True)
class SteTable:
    """An ``ste.csv`` or ``fem_ste.csv`` read back: arrays over its rows; ``shares`` maps pair k
    to its load share (empty when the file has no share columns), ``torques`` the distinct
    torques (N mm) of a ``fem_ste.csv`` (empty without that column)."""

    cycle_ratio: np.ndarray
    ste_um: np.ndarray
    pairs_in_contact: np.ndarray
    shares: dict
    torques: set


NEEDED = ("cycle_ratio", "ste_um")
SHARE = "share_pair_"


def read_ste_csv(path) -> SteTable:
    """Read and check an ``ste.csv`` or ``fem_ste.csv`` over one mesh cycle: a reference curve
    that ``compare``, ``identify --fem``, ``study --fem`` and ``validate`` put MUBOCO-PR
    against.

    Raises
    ------
    InputError
        Naming the file, the line and the column, and what is allowed, for a file that is
        empty, binary or not UTF-8, has no rows or misses ``cycle_ratio`` or ``ste_um``, or a
        cell that is not a finite number or out of its range: cycle ratio in [0, 1) and each
        once; pairs in contact a whole number >= 0 (or -1 or blank: not known); load share in
        [0, 1]; torque > 0 N mm (or blank: written by hand).
    """
    path = Path(path)
    header, rows = _csv_rows(path)
    missing = [c for c in NEEDED if c not in header]
    if missing:
        raise InputError(str(path), f"no column {', '.join(missing)} in its header (line 1: "
                         f"{', '.join(header)[:80]}): a curve needs {', '.join(NEEDED)}")
    if not rows:
        raise InputError(str(path), "a header and no rows: a curve needs a row per position")
    cell = _Cells(path, header, rows)
    c = cell.numbers("cycle_ratio", lambda v: 0.0 <= v < 1.0,
                     "must lie in [0, 1) (the position in one mesh cycle)")
    _no_repeats(path, c, cell.lines)
    ste = cell.numbers("ste_um", None, "")
    pairs = (cell.counts("pairs_in_contact") if "pairs_in_contact" in header
             else np.full(c.size, -1))
    shares = {k: cell.numbers(name, lambda v: 0.0 <= v <= 1.0, "must lie in [0, 1]")
              for k, name in _share_columns(path, header)}
    torques = (cell.numbers("torque_Nmm", lambda v: v > 0.0, "must be > 0 N mm (the FE "
                            "reference is computed at a positive load torque)", blank=True)
               if "torque_Nmm" in header else np.array([]))
    return SteTable(c, ste, pairs, shares, {float(t) for t in torques if not np.isnan(t)})


def _csv_rows(path):
    """The header (names stripped) and the non-blank rows [(line number, cells)] of ``path``
    (``csvtext.csv_rows``)."""
    return csv_rows(path, "an STE curve", "a curve needs a header (cycle_ratio,ste_um,...) "
                    "and a row per position")


class _Cells:
    """The columns of a CSV table, checked cell by cell: an error names the file, the line and
    the column."""

    def __init__(self, path, header, rows):
        self.path, self.index = path, {h: i for i, h in enumerate(header)}
        self.lines = [n for n, _ in rows]
        for n, cells in rows:
            if len(cells) != len(header):
                raise InputError(str(path), f"line {n} has {len(cells)} cells, the header "
                                 f"{len(header)}")
        self.rows = rows

    def _where(self, n, name):
        return f"line {n}, column {name}"

    def numbers(self, name, ok, allowed, blank=False):
        """Column ``name`` as floats: each finite and ``ok(value)`` (else ``allowed`` is
        said); blank cells are NaN where ``blank``, refused otherwise."""
        out = np.empty(len(self.rows))
        for i, (n, cells) in enumerate(self.rows):
            text = cells[self.index[name]].strip()
            if blank and not text:
                out[i] = np.nan
                continue
            try:
                v = float(text)
            except ValueError:
                raise InputError(str(self.path), f"{self._where(n, name)}: {text[:20]!r} is not "
                                 "a number") from None
            if not np.isfinite(v):
                raise InputError(str(self.path), f"{self._where(n, name)}: {text} is not "
                                 "allowed: a finite number is")
            if ok is not None and not ok(v):
                raise InputError(str(self.path), f"{self._where(n, name)}: {text} {allowed}")
            out[i] = v
        return out

    def counts(self, name):
        """Column ``name`` as whole numbers >= 0; -1 or a blank cell is -1 (not known)."""
        out = np.empty(len(self.rows), int)
        for i, (n, cells) in enumerate(self.rows):
            text = cells[self.index[name]].strip()
            if not text:
                out[i] = -1
                continue
            if not (text.isdigit() or text == "-1"):
                raise InputError(str(self.path), f"{self._where(n, name)}: {text[:20]!r} is "
                                 "not allowed: a whole number >= 0 is (or -1 or blank: not "
                                 "known)")
            out[i] = int(text)
        return out


def _no_repeats(path, cycle, lines):
    """Refuse a cycle ratio given twice (a curve has one STE at each position)."""
    seen = {}
    for c, n in zip(cycle.tolist(), lines, strict=True):
        if c in seen:
            raise InputError(str(path), f"line {n}, column cycle_ratio: {c:g} is given twice "
                             f"(also line {seen[c]}): each position once")
        seen[c] = n


def _share_columns(path, header):
    """[(pair k, column name)] of the ``share_pair_K`` columns."""
    out = []
    for name in header:
        if name.startswith(SHARE):
            try:
                out.append((int(name[len(SHARE):]), name))
            except ValueError:
                raise InputError(str(path), f"column {name}: not share_pair_K with K a pair's "
                                 "whole number") from None
    return out


def write_dynamic_csv(result, path):
    """``dynamic.csv``: time (s), angles (rad), speeds (rad/s), STE (um), load torque (N mm),
    contact forces (N)."""
    path = Path(path)
    cols = ["time_s", "theta1_rad", "theta2_rad", "omega1_rad_s", "omega2_rad_s", "ste_um",
            "load_torque_Nmm"]
    cols += [f"{side}force_pair_{k}_N" for k in result.teeth for side in ("", "back_")]
    with atomic_open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(cols)
        for i in range(result.t.size):
            w.writerow([f"{result.t[i]:.9g}", f"{result.theta1[i]:.12g}",
                        f"{result.theta2[i]:.12g}", f"{result.omega1[i]:.9g}",
                        f"{result.omega2[i]:.9g}", f"{result.te[i] * 1e3:.8g}",
                        f"{result.load_torque[i]:.9g}",
                        *(f"{v:.8g}" for v in result.force[i])])
    return path

