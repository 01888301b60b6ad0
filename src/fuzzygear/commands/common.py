"""What the commands share: the console they print on, the one-line refusal (exit 2),
failure (exit 1), storage failure (exit 75 or 2) or stop by a signal (130, 143) that ends a
command, and the options that several take (a ``fuzzygear fem`` folder, a list of values).
"""

import errno
import os
import sqlite3
import sys
from pathlib import Path

import typer

from ..errors import ConvergenceError, InputError, Interrupted, StorageError
from ..output.atomic import storage_error, storage_kind
from ..output.terminal import console as _console
from ..processes import interruption, stop_code, stop_words

console = _console()


def fail(exc, code):
    """End the command with ``error: exc`` on stderr and exit code ``code``."""
    # plain write: one line, never wrapped to the terminal width
    sys.stderr.write(f"error: {exc}\n")
    raise typer.Exit(code)


def guard(fn, *args, **kw):
    """Bad input: one line, exit 2. A failed computation (no convergence, a failed CalculiX or
    integration run): one line, exit 1. A disk that is full or failing: one line, exit 75
    (EX_TEMPFAIL); one that cannot be written: exit 2 (``errors.StorageError``). Ctrl-C or
    SIGTERM: one line, exit 130 or 143."""
    try:
        return fn(*args, **kw)
    except InputError as exc:
        fail(exc, 2)
    except StorageError as exc:
        fail(exc, exc.code)
    except (ConvergenceError, RuntimeError) as exc:
        fail(" ".join(str(exc).split()), 1)
    except Interrupted as exc:
        sys.stderr.write(f"{exc}\n")
        raise typer.Exit(exc.code) from None
    except (KeyboardInterrupt, SystemError) as exc:  # every output is renamed into place whole
        stop = interruption(exc)
        if stop is None:
            raise
        sys.stderr.write(f"{stop_words(stop)}: no output is half-written\n")
        raise typer.Exit(stop_code(stop)) from None
    except (OSError, sqlite3.Error) as exc:
        if getattr(exc, "errno", None) == errno.ENAMETOOLONG:  # a name given, not the disk
            fail(InputError(_cut(exc.filename or "a file name"), "too long for the file "
                            "system (a name takes at most 255 bytes on most)"), 2)
        failure = _unwritten(exc)
        fail(failure, failure.code)


def _cut(text, most=60):
    """``text`` (a path) cut to ``most`` characters, for a line that names it."""
    text = str(text)
    return text if len(text) <= most else text[:most - 3] + "..."


def _unwritten(exc):
    """The ``StorageError`` of an output that could not be written, or ``exc`` raised again
    where it is no failure of the storage."""
    name = getattr(exc, "filename", None)
    kind = storage_kind(exc, Path(name).parent if name else None)
    if kind is None:
        raise exc
    what = f"cannot write {name}" if name else "cannot write an output"
    return storage_error(kind, what, exc, "no output is half-written (each is whole or absent)")


def check_out(path, option="--out"):
    """Refuse (``InputError`` naming ``option``) an output folder the file system cannot name:
    a part of it longer than the bytes a name may have there (NAME_MAX, 255 on most), or the
    whole longer than a path may be (PATH_MAX, 4096). Checked before anything is computed, so
    that a long run does not end on it; nothing is created."""
    full = Path(os.path.abspath(path))
    # the nearest folder that is there says the limits (os.path.isdir: False on any error)
    there = next(p for p in (*full.parents, Path("/")) if os.path.isdir(p))
    name_max, path_max = _limit(there, "PC_NAME_MAX", 255), _limit(there, "PC_PATH_MAX", 4096)
    for part in full.parts:
        if len(os.fsencode(part)) > name_max:
            raise InputError(option, f"the name {_cut(part, 24)} is {len(os.fsencode(part))} "
                             f"bytes, longer than the {name_max} a name may have here")
    if len(os.fsencode(str(full))) >= path_max:
        raise InputError(option, f"{_cut(full)} is {len(os.fsencode(str(full)))} bytes, "
                         f"longer than the {path_max - 1} a path may have here")
    return path


def _limit(folder, name, default):
    try:
        return os.pathconf(folder, name)
    except (OSError, ValueError):
        return default


def stopped(exc, done, saved):
    """The ``Interrupted`` of a command stopped by ``exc`` (Ctrl-C, SIGTERM): one line of what
    was ``done`` (or nothing, "") and what is ``saved``."""
    return Interrupted(f"{stop_words(exc)} {done}".rstrip() + f": {saved}", stop_code(exc))


def read_fem(fem_dir, torque=None):
    """The ``SteTable`` of a ``fuzzygear fem`` folder; refused when it was computed at a torque
    other than ``torque`` (N mm) (a file without the torque column, written by hand, is not
    checked)."""
    from ..output.files import read_ste_csv

    path = Path(fem_dir) / "fem_ste.csv"
    if not path.is_file():
        raise InputError("--fem", f"{path} not found: run `fuzzygear fem` first")
    table = read_ste_csv(path)
    if torque is not None and table.torques and table.torques != {float(torque)}:
        raise InputError("--fem", f"{path} is at torque {sorted(table.torques)} N mm, the "
                         f"config's is {torque:g} N mm: rerun `fuzzygear fem` with this config")
    return table


def parse_values(text, option="--speeds", unit="rad/s"):
    """The values of an option given as 'a:b:n' (n values from a to b) or 'a,b,c' (in
    ``unit``); refused (``InputError`` naming ``option``) where it is neither, a count is
    below 1 or a value is not a finite number (``nan``, ``inf``: no computation takes one)."""
    import numpy as np

    form = f"give 'start:stop:count' or 'v1,v2,...' in {unit}"
    parts = text.split(":") if ":" in text else text.split(",")
    if ":" in text and len(parts) != 3:
        raise InputError(option, f"{text!r}: {form}")
    try:
        values = [float(v) for v in (parts[:2] if ":" in text else parts)]
        count = int(parts[2]) if ":" in text else len(values)
    except ValueError:
        raise InputError(option, f"{text!r}: {form}") from None
    for v, given in zip(values, parts, strict=False):
        if not np.isfinite(v):
            raise InputError(option, f"{given.strip()} is not allowed: each value must be a "
                             f"finite number ({unit})")
    if count < 1:
        raise InputError(option, f"{text!r}: the count must be at least 1")
    return np.linspace(*values, count) if ":" in text else np.array(values)
