"""``fuzzygear sweep``: the dynamic transmission error and mesh-force factor against pinion
speed (sweep.csv, sweep.png).
"""

import sys
from contextlib import contextmanager, nullcontext
from pathlib import Path
from typing import Annotated

import typer

from ..errors import InputError
from ..output.atomic import output_folder
from ..processes import interruption
from .common import check_out, console, guard, parse_values, stopped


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
        "--rtol", help="settle: the integrator's relative tolerance (default: 1e-5, with "
        "LSODA)")] = None,
    method: Annotated[str, typer.Option(
        "--method", help="periodic: the steady states directly, every branch with its "
        "stability and the folds (default); run-up, run-down: time integration, each speed "
        "from the last one's state; settle: each speed integrated from the static state "
        "(--settle, --max-settle, --read, --rtol, --workers)")] = "periodic",
    steps: Annotated[int, typer.Option(
        "--steps", help="periodic, run-up, run-down: integration steps a mesh cycle")] = 256,
    fuzzy: Annotated[bool, typer.Option(
        "--fuzzy", help="the study's [fuzzy] parameters: the run-up's and run-down's DTE, RMS "
        "and force factor as fuzzy numbers at each speed, the jump and resonance speeds and the "
        "peak DTE, each parameter's influence (fuzzy_sweep.csv, _scalars.csv, _influence.csv, "
        ".nc, .png, report.html), through the study's run log (a rerun resumes)")] = False,
    mesh: Annotated[str | None, typer.Option(
        "--mesh", help="muboco: MUBOCO-PR's pseudo-rigid teeth; ltca: the LTCA's mesh law "
        "F(c, delta), both flanks (periodic, run-up, run-down); default: the case's "
        "dynamics.mesh")] = None,
):
    """Dynamic transmission error and mesh-force factor against pinion speed."""
    guard(check_out, out)  # before the sweep: a long one does not end on a name too long
    guard(_options, method, settle, max_settle, steps, mesh)
    if fuzzy:
        guard(_fuzzy, config, speeds, out, steps, workers, quiet, mesh)
        return
    if method != "settle":
        guard(_branches, config, speeds, out, method, steps, settle, max_settle, quiet, mesh)
        return
    guard(_sweep, config, speeds, out, settle, read, workers, quiet, rtol, max_settle, mesh)


METHODS = ("periodic", "run-up", "run-down", "settle")
MESHES = ("muboco", "ltca")


def _mesh_of(case, mesh, what):
    """The sweep's mesh (``--mesh``, else the case's ``dynamics.mesh``); refused where ``what``
    (a method the mesh law does not run) is asked with the law."""
    chosen = mesh or case.dynamics.mesh
    if chosen == "ltca" and what:
        field = "--mesh" if mesh else "dynamics.mesh"
        raise InputError(field, f"the mesh-law dynamics (ltca) run --method periodic, run-up or "
                         f"run-down, not {what}; use --mesh muboco there")
    return chosen


def _options(method, settle, max_settle, steps, mesh):
    if mesh not in (None, *MESHES):
        raise InputError("--mesh", f"must be muboco or ltca, got {mesh!r}")
    if method not in METHODS:
        raise InputError("--method", f"must be one of {', '.join(METHODS)}, got {method!r}")
    if settle < 1:
        raise InputError("--settle", "settle and read must be at least 1 cycle")
    if max_settle is not None and max_settle < settle:
        raise InputError("--max-settle", f"must be at least --settle ({settle}), got {max_settle}")
    if not 16 <= steps <= 100_000:
        raise InputError("--steps", f"must lie in [16, 100000], got {steps}")


def _branches(config, speeds, out, method, steps, settle, max_settle, quiet, mesh=None):
    """The sweep of steady states (``model.continuation``): sweep.csv with each state's
    branch and stability, sweep.png with the folds."""
    import numpy as np

    from ..case import build_model, dynamic_settings, load_case
    from ..model import continuation
    from ..model.sweep import default_speeds, mesh_properties, tangent_stiffness
    from ..output import figures
    from ..output.branches import figure_branches, write_branches_csv
    from ..study.progress import Progress

    w = None if speeds is None else _speeds(speeds)
    case = load_case(config)
    if _mesh_of(case, mesh, None) == "ltca":
        return _law_branches(case, w, out, method, steps, settle, max_settle, quiet)
    model = build_model(case)
    ds = dynamic_settings(case)
    if w is None:
        w = default_speeds(model, ds)
        sys.stderr.write(f"speeds {w[0]:.4g}:{w[-1]:.4g}:{w.size} rad/s (around the linear "
                         "mesh resonance)\n")
    bar = Progress(w.size * (2 if method == "periodic" else 1), quiet=quiet,
                   what="speeds of the run-up and run-down" if method == "periodic" else
                   "speeds")
    with _interruptible(bar, lambda: f"after {bar.done} steady states"):
        if method == "periodic":
            import multiprocessing as mp
            import os

            from ..processes import process_pool

            def tick(i, _):
                bar.advance(max(i - bar.done, 0))

            with process_pool(1, mp.get_context("fork")) if (os.cpu_count() or 1) > 1 \
                    and w.size > 1 else nullcontext() as ex:
                res = continuation.periodic_sweep(model, w, ds, steps, progress=tick,
                                                  executor=ex)
        else:
            res = continuation.integrated_pass(
                model, w, ds, steps, direction=method.split("-")[1], settle=settle,
                max_settle=max_settle or 300, progress=lambda i: bar.advance(i - bar.done))
    # the linear resonance from the tangent stiffness (a relief's unloaded TE is no
    # deflection), the default speeds' grid from the secant as before
    k_mesh, m_eq = tangent_stiffness(model), mesh_properties(model, ds)[1]
    report_damping(model, ds, float(np.median(w)), steps)
    output_folder(out)
    write_branches_csv(res, out / "sweep.csv")
    figures.save(figure_branches(res, np.sqrt(k_mesh / m_eq)), out / "sweep.png")
    _report(res, method, model.mesh_pair.pinion.teeth, np.sqrt(k_mesh / m_eq))
    console.print(f"wrote {out / 'sweep.csv'} and {out / 'sweep.png'}")


def _fuzzy(config, speeds, out, steps, workers, quiet, mesh=None):
    """The fuzzy sweep (``study.sweep``): its files and a summary line a pass."""
    import numpy as np

    from ..case import build_model
    from ..case.study import load_study
    from ..output.sweepreport import write_sweep_outputs
    from ..study.execution import study_executor
    from ..study.sweep import fuzzy_sweep

    if speeds is None:
        raise InputError("--speeds", "a fuzzy sweep needs its speeds (rad/s): 'a:b:n' or "
                         "'w1,w2,...'")
    w = _speeds(speeds)
    cfg = load_study(config, solver_kind="dynamic")
    _mesh_of(cfg.case, mesh, "a fuzzy sweep (--fuzzy)")
    with study_executor(workers) as (ex, where):
        res, outcome = fuzzy_sweep(cfg, w, out, ex, where, steps, quiet)
    z1 = build_model(cfg.case).mesh_pair.pinion.teeth
    write_sweep_outputs(res, out, cfg, outcome, z1, Path(config).read_text())
    console.print(f"{outcome.evaluated_now} evaluations run now, {outcome.reused} reused from "
                  f"the run log; wall time {outcome.wall_s:.3g} s")
    k = int(np.nanargmax(res.lower[-1, 0, 0])) if np.isfinite(res.lower[-1, 0, 0]).any() else 0
    for p, name in enumerate(("run-up", "run-down")):
        lo, up, crisp = res.lower[0, p, 0, k], res.upper[0, p, 0, k], res.lower[-1, p, 0, k]
        note = " (incomplete: some runs failed)" if res.incomplete.any() else ""
        support = (f"support [{lo:.4g}, {up:.4g}] µm" if np.isfinite(lo) and np.isfinite(up)
                   else "support not computed (a run found no stable state there)")
        crisp = f"crisp {crisp:.4g} µm" if np.isfinite(crisp) else "crisp not computed"
        console.print(f"DTE peak-to-peak at {res.speeds[k]:.5g} rad/s, {name}: {support}, "
                      f"{crisp}{note}")
    _scalar_lines(res)
    _crisp_steps(cfg, w, steps)
    for method in ("hanss", "paper_unit_free"):  # the raw one's ratios carry units
        sh = res.influence[method]
        shares = ", ".join(f"{n} " + (f"{v[0, 0, k]:.3f}" if np.isfinite(v[0, 0, k]) else
                                      sh.status((0, 0, k))) for n, v in sh.rho.items())
        console.print(f"influence ({method}) on the run-up's DTE at {res.speeds[k]:.5g} rad/s: "
                      f"{shares}")
    console.print(f"wrote {out / 'fuzzy_sweep.csv'}, fuzzy_sweep_scalars.csv, "
                  "fuzzy_sweep_influence.csv, fuzzy_sweep.nc, fuzzy_sweep.png and report.html")


def _crisp_steps(cfg, speeds, steps):
    """Say how far the crisp run's states move when resolved (``study.sweepcheck``): a line,
    and a warning where the bands' numbers may be off by more than the tolerance."""
    import numpy as np

    from ..model.resolution import TOL
    from ..study.sweepcheck import crisp_resolution

    change, need = crisp_resolution(cfg, speeds, steps)
    if not np.isfinite(change):
        return
    if change > TOL:
        sys.stderr.write(f"warning: at {steps} steps a mesh cycle the crisp run's stable states "
                         f"move by up to {100 * change:.2g} % (DTE, RMS or force factor) when "
                         f"resolved, at up to {need} steps: the bands are no closer than that; "
                         f"--steps {need} resolves the crisp run\n")
    else:
        console.print(f"steps a mesh cycle: {steps} (the crisp run's stable states within "
                      f"{100 * change:.2g} % of themselves resolved)")


def _scalar_lines(res):
    """A line a scalar of the fuzzy sweep: its support, the grid speeds it stands for, its
    crisp value; "not computed" where a run has none (never a NaN printed)."""
    import numpy as np

    from ..output.branches import SCALAR_UNITS, SCALARS
    from ..output.sweepreport import SCALAR_LABELS, within

    for i, s in enumerate(SCALARS):
        unit = SCALAR_UNITS[s].replace("um", "µm")
        lo, up, crisp = res.scalar_lower[0, i], res.scalar_upper[0, i], res.scalar_lower[-1, i]
        if np.isfinite(lo) and np.isfinite(up):
            a, b = within(res, i, lo, up)
            text = f"support [{lo:.5g}, {up:.5g}] {unit}" + (
                f" (within {a:.5g} to {b:.5g} rad/s)" if np.isfinite(a) else "")
        else:
            text = "support not computed (a run has none in the range)"
        text += f", crisp {crisp:.5g} {unit}" if np.isfinite(crisp) else ", crisp not computed"
        console.print(f"{SCALAR_LABELS[s]}: {text}")


UNDER_DAMPED = 0.01  # of critical: a mesh mode damped less is named as under-damped


def report_damping(model, settings, speed, steps=256):
    """Say the damping a dynamic run has: c_phi where it follows from the mesh damping ratio,
    the bodies' damping, and the mesh mode's frequency and damping ratio; a warning where it
    is (nearly) undamped: then a response near resonance is set by the contact's loss alone,
    and the run's numbers by damping the case does not have."""
    from ..model.damping import resolved
    from ..model.periodic import CycleMap, mesh_mode

    cm = CycleMap(resolved(model, settings), settings, steps)
    d, m = model.damping, cm.model
    if d is not None and d.mesh_ratio is not None:
        console.print(f"damping: c_phi = {m.tooth.c_phi:.4g} N mm s/rad from "
                      f"model.damping.mesh_ratio = {100 * d.mesh_ratio:g} % of critical (the "
                      "case gives neither c_phi nor c_con)")
    if m.body is not None:
        console.print(f"body damping: {m.body.c_pinion:.4g} (pinion), {m.body.c_gear:.4g} "
                      "(gear) N mm s/rad from model.damping.body_ratio = "
                      f"{100 * (d.body_ratio if d else 0.0):g} % of critical")
    wn, zeta = mesh_mode(cm, speed)
    zeta = max(zeta, 0.0) if zeta > -1e-12 else zeta  # an undamped model's rounding: 0
    console.print(f"mesh mode (linearised at the static state): {wn:.5g} rad/s, damping "
                  f"ratio {100 * zeta:.3g} % of critical")
    if not zeta >= UNDER_DAMPED:
        sys.stderr.write(f"warning: the mesh mode is damped at {100 * zeta:.3g} % of critical "
                         "(model.tooth.c_phi, model.contact.c_con): an undamped or "
                         "under-damped model, whose response near resonance the damping it "
                         "lacks would set; gear meshes are usually modelled with 2 to 10 % "
                         "of critical (leave c_phi and c_con unset for "
                         "model.damping.mesh_ratio's)\n")
    return zeta


def _report(res, method, z1, natural):
    """The sweep's summary lines: states and their stability, folds, the largest DTE."""
    import numpy as np

    ok, st = res.converged, res.converged & res.stable
    speeds = np.unique(res.speeds)
    console.print(f"{ok.sum()} steady states at {speeds.size} speeds ({st.sum()} stable, "
                  f"{(ok & ~res.stable).sum()} unstable); linear mesh resonance at pinion "
                  f"speed {natural / z1:.5g} rad/s")
    if method == "periodic":
        folds = ", ".join(f"{f:.5g} rad/s" for f in res.folds) or "none in the range"
        console.print(f"folds (a run-up or run-down jumps there): {folds}")
        _report_steps(res)
        for a, b in res.untraced:
            sys.stderr.write(f"warning: from {a:.5g} to {b:.5g} rad/s the run-up and the "
                             "run-down reach different states and the curve between them "
                             "turns finer than the speeds asked: its unstable states and folds "
                             "there are not reported (ask more speeds in that band)\n")
    if st.any():
        i = int(np.flatnonzero(st)[np.argmax(res.dte_pp[st])])
        console.print(f"largest stable DTE: {res.dte_pp[i]:.4g} µm peak-to-peak at "
                      f"{res.speeds[i]:.5g} rad/s (force factor {res.force_factor[i]:.4g})")
    none = [w for w in speeds if not (st & (res.speeds == w)).any()]
    if none:
        what = ("no stable period-1 steady state was found" if method == "periodic" else
                "the motion did not repeat from one mesh cycle to the next")
        sys.stderr.write(f"warning: at {len(none)} of {speeds.size} speeds {what} (first "
                         f"{none[0]:.5g} rad/s): a subharmonic, quasi-periodic or chaotic "
                         "motion, or one not settled; no response is reported there "
                         "(sweep.csv: stable 0 or converged 0)\n")


def _report_steps(res):
    """The steps a mesh cycle the states are at and their numbers' change from half as many
    (``model.resolution``); a warning for the states whose change is above its tolerance."""
    import numpy as np

    from ..model.resolution import TOL

    if res.resolution is None or not np.isfinite(res.resolution).any():
        return
    ok = np.isfinite(res.resolution)
    lo, hi = int(res.steps[ok].min()), int(res.steps[ok].max())
    console.print(f"steps a mesh cycle: {lo if lo == hi else f'{lo} to {hi}'} (each state's "
                  "DTE, RMS and force factor within "
                  f"{100 * np.nanmax(res.resolution[ok]):.2g} % of its own at half its steps)")
    bad = ok & (res.resolution > TOL)
    if bad.any():
        sys.stderr.write(f"warning: {bad.sum()} states still change by up to "
                         f"{100 * res.resolution[bad].max():.2g} % from {hi // 2} to {hi} "
                         "steps a mesh cycle: their force factor is resolved no better "
                         "(sweep.csv: resolution)\n")


def _sweep(config, speeds, out, settle, read, workers, quiet, rtol, max_settle, mesh=None):
    import os

    import numpy as np

    from ..case import build_model, dynamic_settings, load_case
    from ..model.damping import resolved
    from ..model.sweep import default_speeds, speed_sweep
    from ..output import figures
    from ..output.files import write_sweep_csv
    from ..study.execution import study_executor
    from ..study.progress import Progress

    w = None if speeds is None else _speeds(speeds)
    if settle < 1 or read < 1:
        raise InputError("--settle", "settle and read must be at least 1 cycle")
    if max_settle is not None and max_settle < settle:
        raise InputError("--max-settle", f"must be at least --settle ({settle}), got {max_settle}")
    if rtol is not None and not 0 < rtol < 1:
        raise InputError("--rtol", f"must lie in (0, 1), got {rtol:g}")
    case = load_case(config)
    _mesh_of(case, mesh, "settle")
    model = case_model = build_model(case)
    if w is None:
        w = default_speeds(model, dynamic_settings(case))
        sys.stderr.write(f"speeds {w[0]:.4g}:{w[-1]:.4g}:{w.size} rad/s (around the linear "
                         "mesh resonance)\n")
    model = resolved(model, dynamic_settings(case))  # once: every speed shares its damping
    n = min(workers or os.cpu_count() or 1, w.size)
    with study_executor(n, preload="fuzzygear.model.sweep") as (ex, where):
        sys.stderr.write(f"{w.size} speeds {where}\n")
        bar = Progress(w.size, quiet=quiet, what="speeds")
        with _interruptible(bar, lambda: f"after {bar.done} of {w.size} speeds"):
            res = speed_sweep(model, w, dynamic_settings(case), settle, read,
                              progress=lambda i, _: bar.advance(i - bar.done), executor=ex,
                              rtol=rtol, max_settle=max_settle)
    report_damping(case_model, dynamic_settings(case), float(np.median(w)))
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


def _law_branches(case, w, out, method, steps, settle, max_settle, quiet):
    """The sweep on the LTCA's mesh law (``analysis.meshdynamics``): the same sweep.csv and
    sweep.png as MUBOCO-PR's."""
    import numpy as np

    from ..analysis.meshdynamics import default_speeds, describe, law_dynamics, law_sweep
    from ..output import figures
    from ..output.branches import figure_branches, write_branches_csv
    from ..study.progress import Progress

    dyn = law_dynamics(case, steps=steps)
    console.print(describe(dyn))
    cm = dyn.cycle_map
    if w is None:
        w = default_speeds(dyn)
        sys.stderr.write(f"speeds {w[0]:.4g}:{w[-1]:.4g}:{w.size} rad/s (around the mesh law's "
                         "linear mesh resonance)\n")
    periodic = method == "periodic"
    bar = Progress(w.size * (2 if periodic else 1), quiet=quiet, what="speeds")
    tick = (lambda i, _: bar.advance(max(i - bar.done, 0))) if periodic else \
        (lambda i: bar.advance(i - bar.done))
    with _interruptible(bar, lambda: f"after {bar.done} steady states"):
        res = law_sweep(dyn, w, method, tick, settle=settle, max_settle=max_settle or 300)
    if dyn.ratio < UNDER_DAMPED:
        sys.stderr.write(f"warning: the mesh is damped at {100 * dyn.ratio:.3g} % of critical: "
                         "an undamped or under-damped model (model.damping.mesh_ratio)\n")
    output_folder(out)
    write_branches_csv(res, out / "sweep.csv")
    figures.save(figure_branches(res, cm.natural_frequency), out / "sweep.png")
    _report(res, method, cm.z1, cm.natural_frequency)
    console.print(f"wrote {out / 'sweep.csv'} and {out / 'sweep.png'}")
    return np.unique(res.speeds).size


def _speeds(text):
    """The pinion speeds of ``--speeds`` (rad/s): positive, each once, ascending (a sweep runs
    its own run-up and run-down; a range given downwards would read as one of them)."""
    import numpy as np

    w = parse_values(text, "--speeds", "rad/s")
    if w.size == 0 or np.any(w <= 0):
        raise InputError("--speeds", "speeds must be positive")
    if np.any(np.diff(w) <= 0):
        raise InputError("--speeds", f"{text!r}: give the speeds ascending, each once (the "
                         "sweep runs up and down itself; --method run-down for a run-down)")
    return w


@contextmanager
def _interruptible(bar, after):
    """The progress ``bar`` closed at the end, and a Ctrl-C or signal during the work one line
    saying how far it got (``after()``, read then) and that nothing is saved."""
    try:
        yield
    except (KeyboardInterrupt, SystemError) as exc:  # SystemError: one in a compiled call
        stop = interruption(exc)
        if stop is None:
            raise
        raise stopped(stop, after(), "none is saved (sweep.csv is written when every speed "
                      "is done); the same command runs them again") from None
    finally:
        bar.close()
