"""``fuzzygear ste``: the STE of a case by its solver, over one mesh cycle or more (ste.csv
and its figures; the dynamic run's time histories).
"""

from pathlib import Path
from typing import Annotated

import typer

from ..errors import InputError
from ..output.atomic import output_folder
from .common import console, fail, guard


def ste(
    config: Annotated[Path, typer.Argument(help="case TOML file")],
    out: Annotated[Path, typer.Option("--out", help="output folder")] = Path("out"),
    solver: Annotated[str | None, typer.Option(
        "--solver", help="static, dynamic (MUBOCO-PR) or ltca (loaded tooth contact analysis; "
        "default: the config's solver.kind)")] = None,
):
    """Static transmission error over one mesh cycle, or solver.cycles of them: DIR/ste.csv and
    DIR/ste.png (over several cycles also DIR/ste_spectrum.png; for the dynamic solver
    DIR/dynamic.csv and DIR/dynamic.png with the time histories)."""
    if solver not in (None, "static", "dynamic", "ltca"):
        fail(InputError("--solver", f"must be static, dynamic or ltca, got {solver!r}"), 2)
    guard(_ste, config, out, solver)


def _ste(config, out, solver):
    from ..output import drawing

    # the figures' process imports matplotlib while this one loads the model's kernels
    with drawing.helper((*drawing.PLOTS, "fuzzygear.model.statics")) as drawer:
        _ste_with(config, out, solver, drawer)


def _ste_with(config, out, solver, drawer):
    from ..case import build_model, load_case
    from ..output.files import write_dynamic_csv, write_ste_outputs
    from ..output.terminal import Column, show_table
    from ..solve import solve_ste

    case = load_case(config)
    model = build_model(case)
    res = solve_ste(case, solver)
    output_folder(out)
    extra = ()
    if hasattr(res, "ste"):
        write_dynamic_csv(res, out / "dynamic.csv")
        extra = (("figure_dynamic", (res,), out / "dynamic.png"),)
        res_dyn, res = res, res.ste
    files, cycles = write_ste_outputs(res, out, drawer, extra)
    if extra:
        console.print(f"dynamic run: {res_dyn.n_steps} steps; wrote {out / 'dynamic.csv'} and "
                      f"{out / 'dynamic.png'}")
    s = res.summary()
    keys = ("mean", "peak_to_peak", "min", "max")
    over = "one mesh cycle" if cycles == 1 else f"{cycles} mesh cycles"
    show_table(console, f"STE over {over} ({len(res.cycle_ratio)} positions, torque "
               f"{model.torque:g} N mm)", [Column(f"{k} (µm)", right=True) for k in keys],
               [[f"{s[k]:.4f}" for k in keys]])
    console.print("wrote " + ", ".join(str(f) for f in files))
