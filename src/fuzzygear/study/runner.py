"""Run or resume a fuzzy study: plan, evaluate what is missing into the run log, retransform,
export, draw, report."""

import contextlib
import sqlite3
import time
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from ..case.study import StudyConfig
from ..errors import Interrupted
from ..fuzzy import plan_transformation
from ..fuzzy.adaptive import refine
from ..fuzzy.transformation import evaluate, retransform
from ..output.atomic import output_folder, storage_error, storage_kind
from ..processes import stop_code, stop_words
from .lock import folder_lock
from .model import SteModel
from .progress import Progress
from .runlog import RunLog, saved_line


@dataclass
class StudyOutcome:
    result: object          # TransformationResult
    cycle_ratio: np.ndarray
    evaluated_now: int
    reused: int
    retried: int
    wall_s: float
    model_wall_s: float
    where: str
    files: dict
    fem: tuple | None = None  # FE reference (cycle_ratio, ste_um), shown with the results
    phases: dict = field(default_factory=dict)  # wall time of each phase, s
    probabilistic: object = None  # SobolResult of the Monte Carlo twin, or None


def make_plan(cfg: StudyConfig):
    f = cfg.fuzzy
    return plan_transformation(cfg.fuzzy_numbers(), f.levels, f.scheme, f.points, f.extended)


MAX_ATTEMPTS = 2  # a failed evaluation is retried once


def _todo(plan, log, max_attempts=MAX_ATTEMPTS, points=None):
    """Indices of the rows of ``points`` (default: the plan's) the log lacks or may retry."""
    return log.unsettled(plan.names, plan.points if points is None else points, max_attempts)


@contextlib.contextmanager
def study_folder(cfg: StudyConfig, out, new=False):
    """Hold the lock of ``out`` and refuse, before anything starts, a folder that cannot hold
    this study: a file, a path under a file, an unwritable folder, one in use by another study,
    or a run log that is damaged or another study's (unless ``new``). Creates nothing but the
    folder and its lock file."""
    out = output_folder(out)
    log = out / "runlog.sqlite"
    with folder_lock(out, lambda: saved_line(log) if log.is_file() else ""):
        if (log.exists() or log.is_symlink()) and not new:
            RunLog(log, cfg.fingerprint()).close()
        yield out


def run_study(cfg: StudyConfig, out, executor=None, where="in this process", quiet=True,
              new=False, config_text="", outputs=True, model=None,
              fem=None, locked=False, drawer=None) -> StudyOutcome:
    """Run (or resume) the study of ``cfg`` into folder ``out``.

    Every finished evaluation is committed to ``out/runlog.sqlite`` as it arrives; a rerun
    evaluates only what is missing, and a failed evaluation is retried once. ``model``
    replaces the STE model (any picklable callable of the fuzzy parameters' paths); ``fem``
    (cycle_ratio, ste_um) is an FE reference drawn in Fig 5 and set against the fuzzy STE in
    the report. ``locked``: the caller holds ``study_folder(cfg, out)`` already. ``drawer``:
    ``output.drawing.helpers(*drawing.OUTPUTS)``, which draw the figures and write the dataset when
    the runs' curves are small (``HAND_OVER``); otherwise, and by default, processes forked
    from this one write the dataset and draw.
    """
    t0 = time.perf_counter()
    if locked:
        return _run_locked(cfg, Path(out), executor, where, quiet, new, config_text, outputs,
                           model, fem, t0, drawer)
    with study_folder(cfg, out, new) as out:  # one study per folder, for its whole lifetime
        return _run_locked(cfg, out, executor, where, quiet, new, config_text, outputs, model,
                           fem, t0, drawer)


def pending_runs(cfg: StudyConfig, out=None) -> int:
    """How many of the study's evaluations the run log in ``out`` lacks (all: ``out=None``),
    counted in the log: every key in it is one of this study's points (its fingerprint says
    so), and a point is settled once it is ok or has failed every attempt ``_todo`` allows."""
    n = make_plan(cfg).n_evaluations
    path = None if out is None else Path(out) / "runlog.sqlite"
    if path is None or not path.exists():
        return n
    log = RunLog(path, cfg.fingerprint())
    try:
        return max(n - log.settled(MAX_ATTEMPTS), 0)
    finally:
        log.close()


def _monte_carlo(cfg, names, run):
    """The probabilistic twin: the Saltelli design's runs (through ``run``, the run log's) and
    their Sobol' indices and quantiles; None if a run failed (the report says so)."""
    from ..fuzzy.probabilistic import sobol_analysis, sobol_design

    s = cfg.study
    design = sobol_design(cfg.fuzzy_numbers(), s.sobol_samples, s.sobol_seed)
    curves, ok = run(design)
    if not ok.all():
        return None
    return sobol_analysis(names, curves, s.sobol_samples, s.sobol_seed)


def _retransform(plan, outputs, ok, failed, missing):
    failures = [(plan.parameters(i), err) for i, err in sorted(failed)]
    failures += [(plan.parameters(i), "not in the run log") for i in missing]
    if outputs is None:  # nothing succeeded: retransform says so, naming the first error
        outputs, ok = np.full((len(plan.points), 0), np.nan), np.zeros(len(plan.points), bool)
    return retransform(plan, outputs, ok, failures)


def _run_locked(cfg, out, executor, where, quiet, new, config_text, outputs, model, fem, t0,
                drawer=None):
    phases = {}
    plan = make_plan(cfg)
    ste = SteModel.from_case(cfg.case)
    model = model or ste
    log = RunLog(out / "runlog.sqlite", cfg.fingerprint(), config_text, new)
    closer = None
    try:
        todo = _todo(plan, log)
        reused = plan.n_evaluations - len(todo)
        prog = Progress(plan.n_evaluations, reused, quiet)
        names = plan.names

        def record(rows):
            def cb(idx, results):
                log.record(names, rows[idx], results)
                prog.advance(len(idx))
            return cb

        counts = {"evaluated": 0, "retried": 0}

        def run(points, todo):
            for attempt in range(MAX_ATTEMPTS):
                if attempt and not log.retryable(MAX_ATTEMPTS):
                    break  # nothing failed: no pass over every point's key for the retry
                if attempt:
                    todo = _todo(plan, log, points=points)
                    counts["retried"] += len(todo)
                    prog.total += len(todo)
                if len(todo) == 0:
                    break
                rows = points[todo]
                # results are committed a chunk at a time as each chunk returns: in-process
                # small chunks (a crash loses a few milliseconds of runs, a commit per run
                # would cost as much as the run), for pools larger ones (per-task overhead)
                size = 8 if executor is None else max(1, min(128, len(rows) // 64))
                # a chunk in one call where the model takes arrays (SteModel: one
                # static_ste_batch for a chunk's runs that share a built model)
                evaluate(model, names, rows, executor, batch=getattr(model, "batched", False),
                         chunksize=size, callback=record(rows), keep=False)
                counts["evaluated"] += len(todo)

        def through_log(new):
            # points beyond the plan (the adaptive scheme's refinements, the Monte Carlo
            # twin's design), run through the run log like the plan's
            todo = _todo(plan, log, points=new)
            prog.total += len(new)
            prog.advance(len(new) - len(todo))
            run(new, todo)
            curves, ok, _, _ = log.fill(names, new)
            return (curves if curves is not None else np.full((len(new), 0), np.nan)), ok

        errors = mc = None
        try:
            run(plan.points, todo)
            if plan.scheme == "adaptive":
                curves, ok, _, _ = log.fill(names, plan.points)
                if curves is not None:
                    plan, _, _, errors = refine(plan, curves, ok, through_log, cfg.fuzzy.rtol)
            if cfg.study.sobol_samples:
                mc = _monte_carlo(cfg, names, through_log)
        except KeyboardInterrupt as stop:
            prog.close()
            saved = log.settled(MAX_ATTEMPTS)
            raise Interrupted(f"{stop_words(stop)}: {saved}{_of(plan)} evaluations are saved "
                              f"in {log.path}; the same command resumes",
                              stop_code(stop)) from None
        except (sqlite3.Error, OSError) as exc:  # a commit that failed: a full disk, most likely
            kind = storage_kind(exc, out)
            if kind is None:
                raise
            prog.close()
            raise storage_error(kind, f"writing the run log {log.path} failed", exc,
                                log.saved_line(_total(plan))) from None
        finally:
            prog.close()
        phases["evaluations"] = time.perf_counter() - t0
        t1 = time.perf_counter()
        curves, ok, failed, missing = log.fill(names, plan.points)
        stats = log.stats()
        closer = log.close_later()  # its disk sync overlaps the transformation and outputs
    finally:
        if closer is None:
            log.close()
    try:
        evaluated, retried = counts["evaluated"], counts["retried"]
        res = _retransform(plan, curves, ok, failed, missing)
        if errors is not None:
            res = replace(res, error_estimate=errors)
        phases["transformation"] = time.perf_counter() - t1
        outcome = StudyOutcome(
            result=res, cycle_ratio=ste.cycle_ratio(), evaluated_now=evaluated, reused=reused,
            retried=retried, wall_s=0.0,
            model_wall_s=sum(s["wall_s"] for s in stats.values()), where=where, files={},
            fem=fem, phases=phases, probabilistic=mc,
        )
        if outputs:
            _outputs_or_say_why(outcome, cfg, out, config_text, quiet, t0, drawer)
        outcome.wall_s = time.perf_counter() - t0
        return outcome
    finally:
        closer.join()


def _outputs_or_say_why(outcome, cfg, out, config_text, quiet, t0, drawer):
    """``_write_outputs``, or, stopped by a signal or a full disk, the one line to say so:
    every output is the old one or the new one, whole, and the run log holds every
    evaluation, so the same command writes them again."""
    saved = (f"all {outcome.result.n_evaluations} evaluations are in "
             f"{out / 'runlog.sqlite'}")
    try:
        _write_outputs(outcome, cfg, out, config_text, quiet, t0, drawer)
    except KeyboardInterrupt as stop:
        raise Interrupted(f"{stop_words(stop)} while writing the outputs (each is the old one "
                          f"or the new one, whole): {saved}; the same command writes them "
                          "again", stop_code(stop)) from None
    except Exception as exc:  # a helper's error comes as its own type (netCDF's, PNG's)
        kind = storage_kind(exc, out)
        if kind is None:
            raise
        raise storage_error(kind, f"writing the outputs in {out} failed", exc,
                            saved) from None


# bytes of run curves up to which the whole result goes to the helpers (``_drawn``); above
# it the figures' helper gets it without them
HAND_OVER = 16e6


def _write_outputs(outcome, cfg, out, config_text, quiet, t0, drawer=None):
    import sys

    from ..output.report import write_report

    def phase(name, what, fn):
        if not quiet:
            sys.stderr.write(f"writing {what}\n")
        t = time.perf_counter()
        got = fn()
        outcome.phases[name] = time.perf_counter() - t
        return got

    drawn = None
    if drawer is not None:
        from concurrent.futures import BrokenExecutor

        try:
            drawn = phase("dataset and figures (at once)", "dataset and figures",
                          lambda: _drawn(drawer, outcome, cfg, out))
        except BrokenExecutor:  # the helper died (killed, out of memory): this process draws
            drawn = None
    if drawn is not None:
        outcome.files.update(drawn)
    else:
        outcome.files.update(phase("dataset and figures (at once)", "dataset and figures",
                                   lambda: _write_forked(outcome, cfg, out)))
    outcome.wall_s = time.perf_counter() - t0  # the report states the time up to itself
    outcome.files["report"] = phase(
        "report", out / "report.html",
        lambda: write_report(outcome, cfg, out / "report.html", config_text))


def _drawn(drawer, outcome, cfg, out):
    """The figures and the dataset by the ``drawer``'s two helpers (``output.drawing.helpers``): the
    slowest figure in the first, the other figures in a process it forks, the dataset in the
    second. A large study's curves stay here (``HAND_OVER``): pickled to the helpers, they
    would be held twice; the figures' helper is then handed the result without them and the
    runs Fig 5 draws (at most 400 a level), and a process forked from this one, which reads
    them in place, writes the dataset."""
    from ..output.curves import runs_by_level
    from ..output.drawing import forking, run_all

    figures, writer = drawer
    _influences(outcome)
    res = outcome.result
    large = res.outputs.nbytes > HAND_OVER
    task = (_dataset, (outcome, cfg, out / "study.nc"))
    if large:
        writing = forking({"dataset": task})
    else:
        writing = contextlib.nullcontext({"dataset": writer.submit(task[0], *task[1])})
    with writing as dataset:
        if large:
            args = _figure_args(outcome, cfg, out, replace(res, outputs=res.outputs[:0],
                                                           ok=res.ok[:0]), runs_by_level(res))
        else:
            args = _figure_args(outcome, cfg, out)
        done = run_all(figures, [(_draw, a) for a in args.values()])
        return {**dict(zip(args, done, strict=True)), "dataset": dataset["dataset"].result()}


def _influences(outcome):
    # computed here, once, they travel with the result, or are inherited by the processes
    # forked from this one (the summary needs them too); each process would otherwise compute
    # them again
    for method in ("hanss", "paper", "paper_unit_free"):
        outcome.result.influence(method)


def _write_forked(outcome, cfg, out):
    """The dataset and Figs 5-8 by processes forked from this one (``output.drawing.forked``), which
    read the curves in place: the dataset's first, then the slowest figure's. This process
    imports neither xarray nor matplotlib (writing the dataset itself took it 2.4 s of a
    5-parameter study here, about 1 s of which importing dask and distributed for no dask
    array)."""
    from ..output.drawing import forked

    _influences(outcome)
    tasks = {"dataset": (_dataset, (outcome, cfg, out / "study.nc"))}
    tasks.update((k, (_draw, a)) for k, a in _figure_args(outcome, cfg, out).items())
    return forked(tasks)


def _dataset(outcome, cfg, path):
    # imported where it runs: xarray, with pandas and dask, would cost this process 40 MiB
    from ..output.dataset import write_dataset

    return write_dataset(outcome, cfg, path)


FIGURES = {"runs": "fig5_runs.png", "fuzzy": "fig6_fuzzy_ste.png",
           "influence_levels": "fig7_influence_levels.png", "influence": "fig8_influence.png"}


def _draw(key, res, c, at, fem, path, quantiles=None, runs=None):
    from ..output import figures

    fig = {"runs": lambda: figures.plot_runs(res, c, fem=fem, runs=runs),
           "fuzzy": lambda: figures.figure_fuzzy_ste(res, c, at, quantiles),
           "influence_levels": lambda: figures.figure_influence_levels(res, c),
           "influence": lambda: figures.plot_influence(res, c)}[key]()
    figures.save(fig, path)
    return path


def _figure_args(outcome, cfg, out, res=None, runs=None):
    """``_draw``'s arguments for each figure, the slowest (Fig 7) first: it is the one drawn
    while the others are. ``res``: the result drawn (default: the outcome's); ``runs``: Fig
    5's (``curves.runs_by_level``), where ``res`` lacks the runs' curves."""
    res = outcome.result if res is None else res
    q = outcome.probabilistic.quantiles if outcome.probabilistic is not None else None
    return {k: (k, res, outcome.cycle_ratio, tuple(cfg.study.membership_at), outcome.fem,
                out / FIGURES[k], q, runs if k == "runs" else None)
            for k in sorted(FIGURES, key=lambda k: k != "influence_levels")}


def _total(plan):
    """The evaluations the study will have run: the plan's, but for the adaptive scheme, whose
    refinement adds runs until it has converged (None: not known while it runs)."""
    return None if plan.scheme == "adaptive" else plan.n_evaluations


def _of(plan):
    total = _total(plan)
    return "" if total is None else f" of {total}"
