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
        help="MUBOCO-PR's: analytic (from geometry), paper (the paper's values), identified "
        "(on one case of each family), ltca (identified on the case's LTCA curves)")
    ] = "analytic",
    markdown: Annotated[bool, typer.Option("--markdown", help="a Markdown table")] = False,
    ltca: Annotated[bool, typer.Option("--ltca/--no-ltca", help="the loaded tooth contact "
                                       "analysis beside MUBOCO-PR")] = True,
):
    """MUBOCO-PR and the loaded tooth contact analysis against the stored FE curves of a
    matrix of pairs: one table (um, %)."""
    guard(_validate, folder, parameters, markdown, ltca)


def _validate(folder, parameters, markdown, ltca):
    from ..analysis.validation import (
        format_ltca_markdown,
        format_markdown,
        format_table,
        read_index,
        run_validation,
    )

    res = run_validation(folder, parameters, ltca)
    notes = {n: i["note"] for n, i in read_index(folder).items()}
    text = format_markdown(res, notes) if markdown else format_table(res)
    if markdown and ltca:
        text += "\n\n" + format_ltca_markdown(res, notes)
    sys.stdout.write(text + "\n")
