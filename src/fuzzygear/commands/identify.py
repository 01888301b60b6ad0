"""``fuzzygear identify``: MUBOCO-PR's stiffnesses fitted to a ``fuzzygear fem`` curve
(``analysis.identify``).
"""

from pathlib import Path
from typing import Annotated

import typer

from .common import console, guard, read_fem


def identify(
    config: Annotated[Path, typer.Argument(help="case TOML file")],
    fem_dir: Annotated[Path, typer.Option("--fem", help="folder of a `fuzzygear fem` run")],
    with_k_con: Annotated[bool, typer.Option("--k-con", help="also fit k_con")] = False,
    with_joint: Annotated[bool, typer.Option("--joint", help="also fit the joint radius")] = False,
):
    """Least-squares k_phi (optionally k_con, joint radius) matching the FE STE."""
    guard(_identify, config, fem_dir, with_k_con, with_joint)


def _identify(config, fem_dir, with_k_con, with_joint):
    from ..analysis.identify import identify as fit
    from ..case import build_model, load_case

    case = load_case(config)
    fe = read_fem(fem_dir, case.load.torque)
    c, fem_um = fe.cycle_ratio, fe.ste_um
    which = ("k_phi",) + (("k_con",) if with_k_con else ()) + (("joint",) if with_joint else ())
    res = fit(build_model(case), c, fem_um, which)
    for p in res.names:
        console.print(f"{p}: config {res.initial[p]:.5g} -> identified {res.identified[p]:.5g}")
    console.print(f"RMS STE residual: {res.rms_before:.4f} µm before, {res.rms_after:.4f} µm "
                  "after")
