"""Command line: ``fuzzygear ste|params|study``. Units: mm, N, s, rad; STE in um.

Bad input gives one line naming the field and exit code 2.
"""

import sys
from pathlib import Path
from typing import Annotated

import typer

from .errors import ConvergenceError, InputError, Interrupted
from .output.atomic import output_folder
from .output.terminal import console as _console

app = typer.Typer(add_completion=False, no_args_is_help=True, rich_markup_mode=None,
                  help="MUBOCO-PR spur-gear transmission error with fuzzy uncertainty.")
console = _console()


def _fail(exc, code):
    # plain write: one line, never wrapped to the terminal width
    sys.stderr.write(f"error: {exc}\n")
    raise typer.Exit(code)


def _guard(fn, *args, **kw):
    """Bad input: one line, exit 2. A failed computation (no convergence, a failed CalculiX or
    integration run): one line, exit 1."""
    try:
        return fn(*args, **kw)
    except InputError as exc:
        _fail(exc, 2)
    except (ConvergenceError, RuntimeError) as exc:
        _fail(" ".join(str(exc).split()), 1)
    except Interrupted as exc:
        sys.stderr.write(f"{exc}\n")
        raise typer.Exit(130) from None
    except KeyboardInterrupt:  # every output is renamed into place whole: none is half-written
        sys.stderr.write("interrupted\n")
        raise typer.Exit(130) from None


@app.command()
def ste(
    config: Annotated[Path, typer.Argument(help="case TOML file")],
    out: Annotated[Path, typer.Option("--out", help="output folder")] = Path("out"),
    solver: Annotated[str | None, typer.Option(
        "--solver", help="static or dynamic (default: the config's solver.kind)")] = None,
):
    """Static transmission error over one mesh cycle, or solver.cycles of them: DIR/ste.csv and
    DIR/ste.png (over several cycles also DIR/ste_spectrum.png; for the dynamic solver
    DIR/dynamic.csv and DIR/dynamic.png with the time histories)."""
    if solver not in (None, "static", "dynamic"):
        _fail(InputError("--solver", f"must be static or dynamic, got {solver!r}"), 2)
    _guard(_ste, config, out, solver)


def _ste(config, out, solver):
    from .output import drawing

    # the figures' process imports matplotlib while this one loads the model's kernels
    with drawing.helper((*drawing.PLOTS, "fuzzygear.model.statics")) as drawer:
        _ste_with(config, out, solver, drawer)


def _ste_with(config, out, solver, drawer):
    from .case import build_model, load_case
    from .output.files import write_dynamic_csv, write_ste_outputs
    from .output.terminal import Column, show_table
    from .solve import solve_ste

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


@app.command()
def params(config: Annotated[Path, typer.Argument(help="case TOML file")]):
    """Analytic contact and joint stiffnesses behind the modal parameters."""
    _guard(_params, config)


def _params(config):
    from .analysis.params import modal_table
    from .case import build_model, load_case
    from .output.terminal import Column, show_table

    case = load_case(config)
    title, rows = modal_table(case, build_model(case))
    cols = (Column("quantity"), Column("value", right=True), Column("unit"), Column("source"))
    show_table(console, title, cols, rows)


@app.command()
def study(
    config: Annotated[Path, typer.Argument(help="study TOML file (case + [fuzzy])")],
    out: Annotated[Path, typer.Option("--out", help="output folder (run log, results)")] = Path(
        "out/study"),
    workers: Annotated[int | None, typer.Option("--workers", help="local processes "
                                                "(default: all cores)")] = None,
    scheduler: Annotated[str | None, typer.Option(
        "--scheduler", help="Dask scheduler address tcp://HOST:PORT "
        "(or DASK_SCHEDULER_ADDRESS)")] = None,
    plan: Annotated[bool, typer.Option("--plan", help="only say what the study needs")] = False,
    quiet: Annotated[bool, typer.Option("--quiet", help="plain progress lines, no bar")] = False,
    new: Annotated[bool, typer.Option("--new", help="start a new study in --out, keeping the "
                                      "old run log as .bak")] = False,
    fem_dir: Annotated[Path | None, typer.Option(
        "--fem", help="folder of a `fuzzygear fem` run, drawn over the runs (Fig 5) and "
        "reported against the fuzzy STE")] = None,
    verbose: Annotated[bool, typer.Option("--verbose", help="print the wall time of each "
                                          "phase")] = False,
):
    """Run or resume a fuzzy study (transformation method over MUBOCO-PR STE curves).

    Without --workers, a study whose runs take less than a worker's start-up runs in this
    process; a larger one on all cores."""
    if workers is not None and scheduler:
        _fail(InputError("--workers", "give --workers or --scheduler, not both"), 2)
    if plan:
        _guard(_plan, config, out, workers)
    else:
        _guard(_study, config, out, workers, scheduler, quiet, new, fem_dir, verbose)


def _plan(config, out, workers):
    from .case.study import load_study
    from .study.summary import plan_lines

    for line in plan_lines(load_study(config), out, workers):
        console.print(line)


def _study(config, out, workers, scheduler, quiet, new, fem_dir, verbose):
    import time
    from contextlib import nullcontext

    from .case.study import load_study
    from .output import drawing
    from .study.execution import study_executor
    from .study.model import SteModel
    from .study.runner import pending_runs, run_study, study_folder
    from .study.schedule import workers_for
    from .study.summary import summary_lines

    cfg = load_study(config)
    text = Path(config).read_text()
    fem = None
    if fem_dir:
        table = _read_fem(fem_dir, cfg.load.torque)
        fem = (table.cycle_ratio, table.ste_um)
    # the folder is checked and locked before any worker starts: a refusal is one line
    with study_folder(cfg, out, new), drawing.helpers(*drawing.OUTPUTS) as drawer:
        t0 = time.perf_counter()
        todo = pending_runs(cfg, None if new else out)
        fe = cfg.solver.kind == "fem"
        if fe and todo:
            from .fem.run import ccx_path, check_gmsh

            ccx_path()
            check_gmsh()
        if todo and not scheduler and not fe:  # an FE run takes long: all cores, no timing
            workers = workers_for(SteModel.from_case(cfg.case), todo, cfg.solver.kind, workers)
        warm = time.perf_counter() - t0
        # everything in the run log already: no worker, no cluster, no kernel
        where_run = (study_executor(workers, scheduler) if todo
                     else nullcontext((None, "in this process")))
        with where_run as (ex, where):
            if todo:
                sys.stderr.write(f"running {where}\n")
            oc = run_study(cfg, out, ex, where, quiet=quiet, new=new, config_text=text,
                           fem=fem, locked=True, drawer=drawer)
    phases = {"kernels and estimate": warm, **oc.phases} if verbose else None
    for line in summary_lines(cfg, oc, phases):
        console.print(line)


@app.command()
def fem(
    config: Annotated[Path, typer.Argument(help="case TOML file")],
    out: Annotated[Path, typer.Option("--out", help="output folder")] = Path("out/fem"),
    positions: Annotated[int | None, typer.Option("--positions", help="mesh positions "
                                                  "(default: fem.positions)")] = None,
    jobs: Annotated[int, typer.Option("--jobs", help="positions solved at once")] = 1,
):
    """Finite-element reference STE (gmsh + CalculiX, plane strain contact): DIR/fem_ste.csv."""
    _guard(_fem, config, out, positions, jobs)


def _fem(config, out, positions, jobs):
    import time

    import numpy as np

    from .case import build_model, fem_settings, load_case
    from .fem.reference import fem_ste
    from .fem.run import ccx_path, check_gmsh
    from .output.files import write_fem_csv

    ccx_path()
    check_gmsh()
    case = load_case(config)
    output_folder(out)
    n = positions or case.fem.positions
    if n < 1 or jobs < 1:
        raise InputError("--positions", "positions and jobs must be at least 1")
    settings, material = fem_settings(case)
    model = build_model(case)
    cycles = np.arange(n) / n
    t = time.perf_counter()
    results = fem_ste(model, material, settings, cycles, out, jobs)
    wall = time.perf_counter() - t
    rows = [r for r in results if "error" not in r]
    failed = [r for r in results if "error" in r]
    for r in failed:
        console.print(f"position {r['cycle_ratio']:.4f} failed: {r['error']}")
    if not rows:
        raise RuntimeError(f"every position failed (errors in {out}/pos_*/error.txt)")
    write_fem_csv(rows, case.load.torque, out / "fem_ste.csv")
    s = np.array([r["ste_um"] for r in rows])
    console.print(f"FE STE over {len(rows)} of {n} positions: mean {s.mean():.4f} µm, "
                  f"peak-to-peak {np.ptp(s):.4f} µm, min {s.min():.4f}, max {s.max():.4f} "
                  f"({rows[0]['nodes']} nodes at the first position, {wall:.0f} s)")
    console.print(f"wrote {out / 'fem_ste.csv'}; decks and results under {out}/pos_*")
    if failed:
        console.print(f"{len(failed)} positions failed and are left out of fem_ste.csv "
                      "(errors in their error.txt); run the same command again to retry them")


def _read_fem(fem_dir, torque=None):
    """The ``SteTable`` of a ``fuzzygear fem`` folder; refused when it was computed at a torque
    other than ``torque`` (N mm) (a file without the torque column, written by hand, is not
    checked)."""
    from .output.files import read_ste_csv

    path = Path(fem_dir) / "fem_ste.csv"
    if not path.is_file():
        raise InputError("--fem", f"{path} not found: run `fuzzygear fem` first")
    table = read_ste_csv(path)
    if torque is not None and table.torques and table.torques != {float(torque)}:
        raise InputError("--fem", f"{path} is at torque {sorted(table.torques)} N mm, the "
                         f"config's is {torque:g} N mm: rerun `fuzzygear fem` with this config")
    return table


@app.command()
def compare(
    config: Annotated[Path, typer.Argument(help="case TOML file")],
    fem_dir: Annotated[Path, typer.Option("--fem", help="folder of a `fuzzygear fem` run")],
):
    """MUBOCO-PR against the FE reference: plot and mean, peak-to-peak, RMS differences."""
    _guard(_compare, config, fem_dir)


def _compare(config, fem_dir):
    import json

    from .analysis.identify import differences, share_differences
    from .case import build_model, load_case
    from .model import static_ste
    from .output import figures
    from .output.atomic import write_text

    case = load_case(config)
    fe = _read_fem(fem_dir, case.load.torque)
    c, fem_um, fem_shares = fe.cycle_ratio, fe.ste_um, fe.shares
    res = static_ste(build_model(case), cycle=c)
    mod_shares = {int(k): res.load_sharing[:, i] for i, k in enumerate(res.teeth)}
    d = differences(res.ste_um, fem_um)
    # a fem_ste.csv without pair forces (written by hand, or by an older version) has no shares
    d["load_share_rms"] = share_differences(mod_shares, fem_shares) if fem_shares else None
    fig, (ax, ax2) = figures.subplots(2, 1, figsize=(7, 7))
    ax.plot(c, res.ste_um, "o-", label="MUBOCO-PR")
    ax.plot(c, fem_um, "kx--", label="FEM (CalculiX)")
    ax.set_xlabel("mesh cycle ratio")
    ax.set_ylabel("STE (µm)")
    ax.legend()
    figures.plot_shares_along_path(c, mod_shares, ax=ax2, label="MUBOCO-PR", marker="o")
    figures.plot_shares_along_path(c, fem_shares, ax=ax2, label="FEM (CalculiX)", color="k",
                                 marker="x", linestyle="--")
    figures.save(fig, Path(fem_dir) / "compare.png")
    write_text(Path(fem_dir) / "compare.json", json.dumps(d, indent=1))
    shares = (f"load share RMS {d['load_share_rms']:.4f}" if fem_shares
              else "no FE load shares in the file")
    console.print(f"MUBOCO-PR - FEM: mean {d['mean']:+.4f} µm, peak-to-peak "
                  f"{d['peak_to_peak']:+.4f} µm, RMS {d['rms']:.4f} µm; {shares}")
    console.print(f"wrote {Path(fem_dir) / 'compare.png'} and {Path(fem_dir) / 'compare.json'}")


@app.command()
def identify(
    config: Annotated[Path, typer.Argument(help="case TOML file")],
    fem_dir: Annotated[Path, typer.Option("--fem", help="folder of a `fuzzygear fem` run")],
    with_k_con: Annotated[bool, typer.Option("--k-con", help="also fit k_con")] = False,
    with_joint: Annotated[bool, typer.Option("--joint", help="also fit the joint radius")] = False,
):
    """Least-squares k_phi (optionally k_con, joint radius) matching the FE STE."""
    _guard(_identify, config, fem_dir, with_k_con, with_joint)


def _identify(config, fem_dir, with_k_con, with_joint):
    from .analysis.identify import identify as fit
    from .case import build_model, load_case

    case = load_case(config)
    fe = _read_fem(fem_dir, case.load.torque)
    c, fem_um = fe.cycle_ratio, fe.ste_um
    which = ("k_phi",) + (("k_con",) if with_k_con else ()) + (("joint",) if with_joint else ())
    res = fit(build_model(case), c, fem_um, which)
    for p in res.names:
        console.print(f"{p}: config {res.initial[p]:.5g} -> identified {res.identified[p]:.5g}")
    console.print(f"RMS STE residual: {res.rms_before:.4f} µm before, {res.rms_after:.4f} µm "
                  "after")


def _parse_values(text, option="--speeds", unit="rad/s"):
    """'a:b:n' (n values from a to b) or 'a,b,c'."""
    import numpy as np

    try:
        if ":" in text:
            a, b, n = text.split(":")
            return np.linspace(float(a), float(b), int(n))
        return np.array([float(v) for v in text.split(",")])
    except ValueError:
        raise InputError(option, f"give 'start:stop:count' or 'v1,v2,...' in {unit}") from None


@app.command()
def sweep(
    config: Annotated[Path, typer.Argument(help="case TOML file")],
    speeds: Annotated[str | None, typer.Option(
        "--speeds", help="pinion speeds, rad/s: 'start:stop:count' or 'w1,w2,...' (default: 11 "
        "speeds from 0.5 to 1.5 times the linear mesh resonance)")] = None,
    out: Annotated[Path, typer.Option("--out", help="output folder")] = Path("out/sweep"),
    settle: Annotated[int, typer.Option("--settle", help="mesh cycles settled at least before "
                                        "reading; more until the TE repeats to 1 %")] = 30,
    max_settle: Annotated[int | None, typer.Option(
        "--max-settle", help="mesh cycles settled at most (default: 4 x --settle)")] = None,
    read: Annotated[int, typer.Option("--read", help="mesh cycles read")] = 4,
    workers: Annotated[int | None, typer.Option("--workers", help="speeds run at once "
                                                "(default: all cores)")] = None,
    quiet: Annotated[bool, typer.Option("--quiet", help="plain progress lines, no bar")] = False,
    rtol: Annotated[float | None, typer.Option(
        "--rtol", help="integrator relative tolerance (default: 1e-5, with LSODA)")] = None,
):
    """Dynamic transmission error and mesh-force factor against pinion speed."""
    _guard(_sweep, config, speeds, out, settle, read, workers, quiet, rtol, max_settle)


def _sweep(config, speeds, out, settle, read, workers, quiet, rtol, max_settle):
    import os

    import numpy as np

    from .case import build_model, dynamic_settings, load_case
    from .model.sweep import default_speeds, speed_sweep
    from .output import figures
    from .output.files import write_sweep_csv
    from .study.execution import study_executor
    from .study.progress import Progress

    w = None if speeds is None else _parse_values(speeds)
    if w is not None and (w.size == 0 or np.any(w <= 0)):
        raise InputError("--speeds", "speeds must be positive")
    if settle < 1 or read < 1:
        raise InputError("--settle", "settle and read must be at least 1 cycle")
    if max_settle is not None and max_settle < settle:
        raise InputError("--max-settle", f"must be at least --settle ({settle}), got {max_settle}")
    if rtol is not None and not 0 < rtol < 1:
        raise InputError("--rtol", f"must lie in (0, 1), got {rtol:g}")
    case = load_case(config)
    model = build_model(case)
    if w is None:
        w = default_speeds(model, dynamic_settings(case))
        sys.stderr.write(f"speeds {w[0]:.4g}:{w[-1]:.4g}:{w.size} rad/s (around the linear "
                         "mesh resonance)\n")
    n = min(workers or os.cpu_count() or 1, w.size)
    with study_executor(n, preload="fuzzygear.model.sweep") as (ex, where):
        sys.stderr.write(f"{w.size} speeds {where}\n")
        bar = Progress(w.size, quiet=quiet, what="speeds")
        try:
            res = speed_sweep(model, w, dynamic_settings(case), settle, read,
                              progress=lambda i, _: bar.advance(i - bar.done), executor=ex,
                              rtol=rtol, max_settle=max_settle)
        finally:
            bar.close()
    output_folder(out)
    write_sweep_csv(res, out / "sweep.csv")
    figures.save(figures.figure_sweep(res), out / "sweep.png")
    console.print(f"mean mesh stiffness {res.k_mesh:.4e} N/mm, equivalent mass "
                  f"{res.m_eq:.4e} t: sqrt(k/m) = {res.natural_frequency:.5g} rad/s")
    console.print(f"settled {res.settled.min()} to {res.settled.max()} mesh cycles before "
                  f"reading {read}")
    console.print(f"largest DTE at mesh frequency {res.peak_mesh_frequency:.5g} rad/s "
                  f"({res.peak_mesh_frequency / res.natural_frequency:.3f} of sqrt(k/m))")
    if res.peak_at_end:
        z1 = model.mesh_pair.pinion.teeth
        sys.stderr.write(f"warning: the largest DTE is at the {res.peak_at_end} speed of the "
                         "range, so the peak may lie beyond it; the linear resonance is at "
                         f"pinion speed {res.natural_frequency / z1:.4g} rad/s\n")
    bad = res.unsettled()
    if bad.size:
        i = bad[np.argmax(res.drift[bad])]
        sys.stderr.write(f"warning: at {bad.size} of the speeds the TE still changes between the "
                         f"first and last cycle read, by up to {100 * res.drift[i]:.1f} % of its "
                         f"peak-to-peak (at {res.speeds[i]:.4g} rad/s), after {res.settled[i]} "
                         "cycles of settling: a larger --max-settle gives their steady state "
                         "(drift_pct in sweep.csv)\n")
    console.print(f"wrote {out / 'sweep.csv'} and {out / 'sweep.png'}")


@app.command()
def harris(
    config: Annotated[Path, typer.Argument(help="case TOML file")],
    torques: Annotated[str, typer.Option("--torques", help="load torques, N mm: "
                                         "'start:stop:count' or 't1,t2,...'")],
    relief: Annotated[str, typer.Option("--relief", help="tip-relief amounts on both gears, "
                                        "mm: 'r1,r2,...' (or 'start:stop:count')")],
    out: Annotated[Path, typer.Option("--out", help="output folder")] = Path("out/harris"),
):
    """Harris map: peak-to-peak STE against torque for each tip relief (harris.csv, .png)."""
    _guard(_harris, config, torques, relief, out)


def _harris(config, torques, relief, out):
    import numpy as np

    from .analysis.harris import harris_map, plot_harris, write_harris_csv
    from .case import load_case
    from .output import figures

    t = _parse_values(torques, "--torques", "N mm")
    r = _parse_values(relief, "--relief", "mm")
    if t.size == 0 or np.any(t <= 0):
        raise InputError("--torques", "torques must be positive (N mm)")
    if r.size == 0 or np.any(r < 0):
        raise InputError("--relief", "relief amounts must be >= 0 (mm)")
    hm = harris_map(load_case(config), t, r)
    output_folder(out)
    write_harris_csv(hm, out / "harris.csv")
    figures.save(plot_harris(hm), out / "harris.png")
    for i, amount in enumerate(hm.reliefs):
        j = int(np.argmin(hm.peak_to_peak_um[i]))
        console.print(f"tip relief {1e3 * amount:g} µm: smallest peak-to-peak "
                      f"{hm.peak_to_peak_um[i, j]:.4f} µm at {hm.torques[j]:g} N mm")
    console.print(f"wrote {out / 'harris.csv'} and {out / 'harris.png'}")


@app.command("validate")
def validate_cmd(
    folder: Annotated[Path, typer.Argument(help="validation folder (validation.toml, cases/, "
                                           "fem/)")] = Path("validation"),
    parameters: Annotated[str, typer.Option(
        "--parameters",
        help="analytic (from geometry), paper (the paper's values), identified")] = "analytic",
    markdown: Annotated[bool, typer.Option("--markdown", help="a Markdown table")] = False,
):
    """MUBOCO-PR against the stored FE curves of a matrix of pairs: one table (um, %)."""
    _guard(_validate, folder, parameters, markdown)


def _validate(folder, parameters, markdown):
    from .analysis.validation import format_markdown, format_table, read_index, run_validation

    res = run_validation(folder, parameters)
    notes = {n: i["note"] for n, i in read_index(folder).items()}
    sys.stdout.write((format_markdown(res, notes) if markdown else format_table(res)) + "\n")


def main():
    """The console entry point. It ends the process without the interpreter's teardown of
    numba, scipy, matplotlib and xarray (about a second here): every output is closed and
    renamed into place, the run log committed and closed, the pools shut down, before."""
    try:
        app()
        code = 0
    except KeyboardInterrupt:
        sys.stderr.write("interrupted\n")
        code = 130
    except SystemExit as exc:
        code = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
    _exit(code)


def _exit(code):
    import logging
    import os

    if os.environ.get("FUZZYGEAR_REPORT_PEAK"):  # for bench/bench_study.py
        import resource

        own = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
        kids = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
        sys.stderr.write(f"PEAK_KB {own} {kids}\n")
    logging.shutdown()
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(code)


if __name__ == "__main__":
    main()
