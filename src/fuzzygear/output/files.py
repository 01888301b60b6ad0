"""Files written by the commands (CSV with units in the column names)."""

import csv
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .atomic import atomic_open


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


def read_ste_csv(path) -> SteTable:
    """Read an ``ste.csv`` or ``fem_ste.csv`` (one pass over the file)."""
    with Path(path).open() as fh:
        rows = list(csv.DictReader(fh))
    ks = [int(name[len("share_pair_"):]) for name in (rows[0] if rows else ())
          if name.startswith("share_pair_")]
    return SteTable(
        np.array([float(r["cycle_ratio"]) for r in rows]),
        np.array([float(r["ste_um"]) for r in rows]),
        np.array([int(r["pairs_in_contact"] or -1) for r in rows]),
        {k: np.array([float(r[f"share_pair_{k}"]) for r in rows]) for k in ks},
        {float(r["torque_Nmm"]) for r in rows if r.get("torque_Nmm")})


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

