"""``fuzzygear identify``: MUBOCO-PR's stiffnesses fitted to a reference curve, a
``fuzzygear fem`` run's or the loaded tooth contact analysis' at several torques
(``analysis.identify``).
"""

from pathlib import Path
from typing import Annotated

import typer

from ..errors import InputError
from .common import console, fail, guard, read_fem


def identify(
    config: Annotated[Path, typer.Argument(help="case TOML file")],
    fem_dir: Annotated[Path | None, typer.Option("--fem", help="folder of a `fuzzygear fem` "
                                                 "run (with --from fem)")] = None,
    source: Annotated[str, typer.Option(
        "--from", help="fem: the FE curve of --fem; ltca: the loaded tooth contact analysis at "
        "0.5, 1 and 1.5 times the torque (no FE needed)")] = "fem",
    with_k_con: Annotated[bool, typer.Option("--k-con", help="also fit k_con")] = False,
    with_joint: Annotated[bool, typer.Option("--joint", help="also fit the joint radius")] = False,
):
    """Least-squares k_phi (optionally k_con, joint radius) matching the FE or the LTCA STE."""
    if source not in ("fem", "ltca"):
        fail(InputError("--from", f"must be fem or ltca, got {source!r}"), 2)
    if source == "fem" and fem_dir is None:
        fail(InputError("--fem", "missing: give the folder of a `fuzzygear fem` run, or "
                        "--from ltca"), 2)
    guard(_identify, config, fem_dir, source, with_k_con, with_joint)


def _identify(config, fem_dir, source, with_k_con, with_joint):
    from ..analysis.identify import identify_curves, ltca_curves
    from ..case import build_model, load_case

    case = load_case(config)
    if source == "fem":
        fe = read_fem(fem_dir, case.load.torque)
        curves = [(case.load.torque, fe.cycle_ratio, fe.ste_um)]
    else:
        curves = ltca_curves(case)
    which = ("k_phi",) + (("k_con",) if with_k_con else ()) + (("joint",) if with_joint else ())
    res = identify_curves(build_model(case), curves, which)
    for p in res.names:
        console.print(f"{p}: config {res.initial[p]:.5g} -> identified {res.identified[p]:.5g}")
    over = "" if source == "fem" else (" over the LTCA curves at " + ", ".join(
        f"{t:g}" for t, *_ in curves) + " N mm")
    console.print(f"RMS STE residual{over}: {res.rms_before:.4f} µm before, "
                  f"{res.rms_after:.4f} µm after")
    if source == "ltca":
        lines = [f"{p} = {res.identified[p]:.6g}" for p in res.names]
        console.print("to run MUBOCO-PR (statics, dynamics, studies) with them, set in the case "
                      "file: " + "; ".join(lines))
