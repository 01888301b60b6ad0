"""What the commands print: lines that never wrap, tables that fit or fall back to text.

Output piped to a file or another program has no width: a rich console would wrap it at 80
columns mid-phrase. Lines are therefore printed unwrapped (the terminal folds them if it must),
and a table is drawn only on a terminal wide enough for its natural width; otherwise it is
plain aligned text, one row per line, that a user can grep or paste.
"""

import sys
from dataclasses import dataclass

from rich.console import Console
from rich.measure import Measurement
from rich.table import Table


@dataclass(frozen=True)
class Column:
    """A table column: its header and whether its cells are right-aligned (numbers)."""

    header: str
    right: bool = False


def console(stderr=False):
    """A console whose lines never wrap and whose markup is off (``[fuzzy]`` stays text)."""
    return Console(stderr=stderr, soft_wrap=True, markup=False, highlight=False)


def table_text(title, columns, rows):
    """``rows`` as plain text: the title, the headers, then one aligned line per row."""
    cells = [[c.header for c in columns]] + [list(r) for r in rows]
    widths = [max(len(r[i]) for r in cells) for i in range(len(columns))]

    def line(r):
        return "  ".join(v.rjust(w) if c.right else v.ljust(w)
                         for v, w, c in zip(r, widths, columns, strict=True)).rstrip()

    return "\n".join([title, line(cells[0])] + [line(r) for r in cells[1:]])


def rich_table(title, columns, rows):
    t = Table(title=title)
    for c in columns:
        t.add_column(c.header, justify="right" if c.right else "left", no_wrap=True)
    for r in rows:
        t.add_row(*r)
    return t


def show_table(out, title, columns, rows):
    """Draw the table on ``out`` (a rich Console) if it is a terminal that fits it whole,
    else write it as plain text."""
    rows = [tuple(str(v) for v in r) for r in rows]
    t = rich_table(title, columns, rows)
    if out.is_terminal and Measurement.get(out, out.options, t).maximum <= out.width:
        out.print(t)
    else:
        out.file.write(table_text(title, columns, rows) + "\n")


def error_line(text):
    """One line on stderr, whitespace folded: a refusal or a failure."""
    sys.stderr.write(f"error: {' '.join(str(text).split())}\n")
