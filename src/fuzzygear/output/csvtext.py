"""The text of a CSV table a user gives, checked the same way by every reader: the standard
library and ``errors`` only, so that the geometry's readers (a flank topography) may use it
as the output's do (a stored STE curve)."""

import csv
import io

from ..errors import InputError


def csv_rows(path, what, empty):
    """(the header, its names stripped; the non-blank rows as [(line number, cells)]) of the
    CSV file ``path``, refused (``InputError`` naming the file) where it is missing, a folder,
    unreadable, binary, not UTF-8, not CSV, empty, or names a column twice. ``what``: the
    table it should be ("an STE curve"); ``empty``: what an empty one lacks ("a curve needs a
    header (cycle_ratio,ste_um,...) and a row per position")."""
    name = str(path)
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        raise InputError(name, "no such file") from None
    except IsADirectoryError:
        raise InputError(name, "is a folder, not a CSV file") from None
    except PermissionError:
        raise InputError(name, "cannot be read: permission denied") from None
    if b"\0" in data:
        raise InputError(name, f"a binary file, not a CSV table of {what}")
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise InputError(name, f"not UTF-8 text (byte {exc.start}): not a CSV table of "
                         f"{what}") from None
    reader = csv.reader(io.StringIO(text))
    try:
        header = [h.strip() for h in next(reader, [])]
        rows = [(reader.line_num, cells) for cells in reader if any(x.strip() for x in cells)]
    except csv.Error as exc:
        raise InputError(name, f"line {reader.line_num}: not CSV ({exc})") from None
    if not any(header):
        raise InputError(name, f"empty: {empty}")
    twice = sorted({h for h in header if header.count(h) > 1})
    if twice:
        raise InputError(name, f"column {twice[0]} appears twice in the header")
    return header, rows


__all__ = ["csv_rows"]
