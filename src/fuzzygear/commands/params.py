"""``fuzzygear params``: the table of the analytic stiffnesses behind the modal parameters
(``analysis.params``).
"""

from pathlib import Path
from typing import Annotated

import typer

from .common import console, guard


def params(config: Annotated[Path, typer.Argument(help="case TOML file")]):
    """Analytic contact and joint stiffnesses behind the modal parameters."""
    guard(_params, config)


def _params(config):
    from ..analysis.params import modal_table
    from ..case import build_model, load_case
    from ..output.terminal import Column, show_table

    case = load_case(config)
    title, rows = modal_table(case, build_model(case))
    cols = (Column("quantity"), Column("value", right=True), Column("unit"), Column("source"))
    show_table(console, title, cols, rows)
