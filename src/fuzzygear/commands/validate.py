"""``fuzzygear validate``: MUBOCO-PR against the stored FE curves of a validation folder, as
one table (``analysis.validation``).
"""

import sys
from pathlib import Path
from typing import Annotated

import typer

from .common import guard


def validate_cmd(
    folder: Annotated[Path, typer.Argument(help="validation folder (validation.toml, cases/, "
                                           "fem/)")] = Path("validation"),
    parameters: Annotated[str, typer.Option(
        "--parameters",
        help="analytic (from geometry), paper (the paper's values), identified")] = "analytic",
    markdown: Annotated[bool, typer.Option("--markdown", help="a Markdown table")] = False,
):
    """MUBOCO-PR against the stored FE curves of a matrix of pairs: one table (um, %)."""
    guard(_validate, folder, parameters, markdown)


def _validate(folder, parameters, markdown):
    from ..analysis.validation import format_markdown, format_table, read_index, run_validation

    res = run_validation(folder, parameters)
    notes = {n: i["note"] for n, i in read_index(folder).items()}
    sys.stdout.write((format_markdown(res, notes) if markdown else format_table(res)) + "\n")
