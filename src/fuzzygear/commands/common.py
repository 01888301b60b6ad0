"""What the commands share: the console they print on, the one-line refusal (exit 2),
failure (exit 1), storage failure (exit 75 or 2) or stop by a signal (130, 143) that ends a
command, and the options that several take (a ``fuzzygear fem`` folder, a list of values).
"""

import sqlite3
import sys
from pathlib import Path

import typer

from ..errors import (
    ConvergenceError,
    InputError,
    Interrupted,
    StorageError,
    storage_error,
    storage_kind,
)
from ..output.terminal import console as _console
from ..processes import stop_code, stop_words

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
    except KeyboardInterrupt as exc:  # every output is renamed into place whole
        sys.stderr.write(f"{stop_words(exc)}: no output is half-written\n")
        raise typer.Exit(stop_code(exc)) from None
    except (OSError, sqlite3.Error) as exc:
        failure = _unwritten(exc)
        fail(failure, failure.code)


def _unwritten(exc):
    """The ``StorageError`` of an output that could not be written, or ``exc`` raised again
    where it is no failure of the storage."""
    name = getattr(exc, "filename", None)
    kind = storage_kind(exc, Path(name).parent if name else None)
    if kind is None:
        raise exc
    what = f"cannot write {name}" if name else "cannot write an output"
    return storage_error(kind, what, exc, "no output is half-written (each is whole or absent)")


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
    """'a:b:n' (n values from a to b) or 'a,b,c'."""
    import numpy as np

    try:
        if ":" in text:
            a, b, n = text.split(":")
            return np.linspace(float(a), float(b), int(n))
        return np.array([float(v) for v in text.split(",")])
    except ValueError:
        raise InputError(option, f"give 'start:stop:count' or 'v1,v2,...' in {unit}") from None
