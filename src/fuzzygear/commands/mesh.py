"""``fuzzygear mesh``: the mesh law F(c, delta) and its local stiffness from the loaded TE over
a range of torques, both flanks (``analysis.meshlaw``); from a fuzzy study, the band of the
mesh stiffness and the loaded TE at the case's torque (``analysis.meshlaw_fuzzy``).
"""

from pathlib import Path
from typing import Annotated

import typer

from ..errors import InputError
from ..output.atomic import output_folder
from .common import check_out, console, fail, guard, parse_values


def mesh(
    config: Annotated[Path, typer.Argument(help="case TOML file (with --fuzzy: a study file)")],
    torques: Annotated[str, typer.Option("--torques", help="load torques on the driven gear, "
                                         "N mm, > 0: 'start:stop:count' or 't1,t2,...' (at "
                                         "least 3, holding the case's load.torque)")],
    positions: Annotated[int, typer.Option("--positions", help="positions of the mesh "
                                           "cycle")] = 64,
    solver: Annotated[str, typer.Option("--solver", help="ltca (loaded tooth contact "
                                        "analysis) or static (MUBOCO-PR)")] = "ltca",
    coast: Annotated[bool | None, typer.Option(
        "--coast/--no-coast", help="the coast flank too (the same torques reversed, on the "
        "back flanks; default: yes, and with --fuzzy the case's flank alone)")] = None,
    fuzzy: Annotated[bool, typer.Option(
        "--fuzzy", help="the study's [fuzzy] parameters: the mean and local mesh stiffness and "
        "the loaded TE at the case's torque as fuzzy numbers (fuzzy_mesh.csv, .nc, .png), "
        "through the study's run log (a rerun resumes)")] = False,
    workers: Annotated[int | None, typer.Option("--workers", help="with --fuzzy: runs at "
                                                "once (default: all cores)")] = None,
    quiet: Annotated[bool, typer.Option("--quiet", help="with --fuzzy: plain progress lines, "
                                        "no bar")] = False,
    new: Annotated[bool, typer.Option("--new", help="with --fuzzy: start a new study in --out "
                                      "(the old run log kept as a .bak file)")] = False,
    out: Annotated[Path, typer.Option("--out", help="output folder")] = Path("out/mesh"),
):
    """Mesh law: force against mesh deflection at each position, both flanks, and its local
    stiffness (mesh_law.csv, .nc, .png); with --fuzzy its band (fuzzy_mesh.csv, .nc, .png)."""
    if solver not in ("static", "ltca"):
        fail(InputError("--solver", f"must be static or ltca, got {solver!r}"), 2)
    if positions < 2:
        fail(InputError("--positions", f"must be >= 2, got {positions}"), 2)
    if fuzzy and coast:
        fail(InputError("--coast", "a fuzzy mesh law's band is at the case's torque, on its "
                        "flank alone: leave --coast out with --fuzzy"), 2)
    alone = [n for n, given in (("--workers", workers is not None), ("--quiet", quiet),
                                ("--new", new)) if given]
    if alone and not fuzzy:
        fail(InputError(alone[0], "only with --fuzzy: a single law runs in this process"), 2)
    guard(check_out, out)
    if fuzzy:
        guard(_fuzzy, config, torques, positions, solver, workers, quiet, new, out)
        return
    guard(_mesh, config, torques, positions, solver, coast is not False, out)


def _torques(text):
    """The magnitudes of ``--torques`` (N mm), or the refusal naming it."""
    import numpy as np

    t = parse_values(text, "--torques", "N mm")
    if np.any(t <= 0):
        raise InputError("--torques", "torques must be positive (N mm): --coast takes them "
                         "reversed on the back flanks")
    if np.unique(t).size < t.size:
        twice = next(x for x in t if np.sum(t == x) > 1)
        raise InputError("--torques", f"{twice:g} N mm is given twice: the torques must differ")
    return t


def _mesh(config, torques, positions, solver, coast, out):
    import numpy as np

    from ..analysis.meshlaw import case_stiffness, mesh_law
    from ..analysis.meshlaw_files import plot_mesh_law, write_mesh_csv, write_mesh_dataset
    from ..case import load_case
    from ..output import figures

    t = _torques(torques)
    case = load_case(config)
    law = mesh_law(case, np.concatenate([-t, t]) if coast else t, positions, solver,
                   option="--torques")
    k = case_stiffness(law)
    output_folder(out)
    write_mesh_csv(law, out / "mesh_law.csv")
    write_mesh_dataset(law, out / "mesh_law.nc")
    figures.save(plot_mesh_law(law), out / "mesh_law.png")
    console.print(f"mesh stiffness at {law.case_torque:g} N mm ({solver}): mean "
                  f"{k.mean():.6g} N/µm, {k.min():.6g} to {k.max():.6g} N/µm over the cycle")
    console.print(f"wrote {out / 'mesh_law.csv'}, {out / 'mesh_law.nc'} and "
                  f"{out / 'mesh_law.png'}")


def _fuzzy(config, torques, positions, solver, workers, quiet, new, out):
    """The band (``analysis.meshlaw_fuzzy``) through the study's runner: its files and a
    summary line a quantity."""
    import numpy as np

    from ..analysis.meshlaw_files import plot_fuzzy_mesh, write_fuzzy_mesh
    from ..analysis.meshlaw_fuzzy import MeshModel
    from ..case.study import load_study
    from ..output import figures
    from ..study.execution import study_executor
    from ..study.runner import run_study

    t = _torques(torques)
    cfg = load_study(config, solver_kind=solver)
    model = MeshModel.from_study(cfg, t, positions, solver)
    with study_executor(workers, preload="fuzzygear.analysis.meshlaw_fuzzy") as (ex, where):
        outcome = run_study(model.study(cfg), out, ex, where, quiet, new=new, outputs=False,
                            model=model)
    band = model.band(outcome.result)
    write_fuzzy_mesh(band, out)
    figures.save(plot_fuzzy_mesh(band), out / "fuzzy_mesh.png")
    console.print(f"{outcome.evaluated_now} evaluations run now, {outcome.reused} reused from "
                  f"the run log; wall time {outcome.wall_s:.3g} s {where}")
    note = " (incomplete: some runs failed)" if band.incomplete.any() else ""
    lo, up = band.lower, band.upper

    def support(a, b, unit):
        return (f"support [{a:.6g}, {b:.6g}] {unit}" if np.isfinite(a) and np.isfinite(b)
                else "support not computed (a run failed)")

    console.print(f"mean mesh stiffness at {band.case_torque:g} N mm ({solver}): "
                  f"{support(lo['mean_stiffness'][0], up['mean_stiffness'][0], 'N/µm')}, "
                  f"crisp {band.crisp('mean_stiffness'):.6g} N/µm{note}")
    for q, what, unit in (("stiffness", "local mesh stiffness", "N/µm"),
                          ("te", "loaded TE", "µm")):
        span = support(np.min(lo[q][0]), np.max(up[q][0]), unit)
        crisp = band.crisp(q)
        console.print(f"{what} over the cycle: {span}, crisp {crisp.min():.6g} to "
                      f"{crisp.max():.6g} {unit}{note}")
    for method, by_name in band.influence.items():
        shares = ", ".join(f"{n} {float(np.squeeze(v['mean_stiffness'])):.3f}"
                           for n, v in by_name.items())
        console.print(f"influence ({method}) on the mean mesh stiffness: {shares}")
    console.print(f"wrote {out / 'fuzzy_mesh.csv'}, fuzzy_mesh.nc and fuzzy_mesh.png")
