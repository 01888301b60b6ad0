"""How many local workers a study is worth: a pool pays each worker's start-up (imports and the
compiled kernels' loading) before its first result, so a study whose runs take less than that
runs faster in this process.

Where the kernels were not compiled ahead of time (``model.aot``), the first evaluation here
also compiles them if the numba cache is cold, once: the pool's workers then load them from the
cache instead of each compiling them.
"""

import os
import time
from dataclasses import dataclass

import fuzzygear

# a worker's start-up when this process compiled the kernels and so never timed their loading
COLD_WORKER_START_S = 1.5
# opening the run log, the transformation, study.nc, figures and report (measured here on
# studies of 241, 13,921 and 99,385 runs of 64 positions: 1.8, 2.7 and 8.4 s): a fixed part
# (the helpers' imports, drawing) and one per curve point
OUTPUTS_S = 1.8
OUTPUTS_PER_POINT_S = 1.0e-6


@dataclass(frozen=True)
class Estimate:
    """Time per evaluation and a worker's start-up, measured in this process (s)."""

    per_run_s: float
    start_s: float
    compiled: bool
    first_s: float = 0.0  # the first call: loading, or compiling, the kernels

    def wall_s(self, runs: int, workers: int) -> float:
        """Expected wall time of ``runs`` evaluations on ``workers`` local workers, s."""
        if workers <= 1:
            return runs * self.per_run_s
        return self.start_s + runs * self.per_run_s / workers


def measure(model, calls: int = 3) -> Estimate:
    """Call ``model()`` once (loading or compiling its kernels), then time ``calls`` more."""
    t0 = time.perf_counter()
    model()
    first = time.perf_counter() - t0
    t0 = time.perf_counter()
    for _ in range(calls):
        model()
    per = (time.perf_counter() - t0) / calls
    compiled = first > 10 * max(per, 1e-3) and _compiled_now()
    # a worker imports what this process imported and loads the kernels: the time since
    # fuzzygear's import plus the first call, less any compilation
    start = time.perf_counter() - fuzzygear.IMPORTED_AT - calls * per
    if compiled:
        start = start - first + COLD_WORKER_START_S
    return Estimate(per, max(start, 0.0), compiled, first)


def _compiled_now() -> bool:
    from ..model.aot import kernel

    solve_curve, ahead_of_time = kernel("solve_curve")
    return not ahead_of_time and bool(solve_curve.stats.cache_misses)


def choose_workers(est: Estimate, runs: int, workers=None) -> int:
    """``workers`` if given; else 1 or all cores, whichever finishes ``runs`` sooner."""
    if workers is not None:
        return workers
    cores = os.cpu_count() or 1
    return cores if est.wall_s(runs, cores) < est.wall_s(runs, 1) else 1


# quasi-static positions to solve (runs x positions a run) above which a local pool is chosen
# without timing a run first: at 2 to 6 us a position, 1.2 to 3.6 s of runs against a worker's
# start-up of about a second
POOL_POSITIONS = 6e5


def needs_timing(model, runs: int, kind: str, workers=None) -> bool:
    """Whether the choice of workers for ``runs`` evaluations of ``model`` (``SteModel``)
    waits on a timed run. It does not for ``workers`` given, on one core, for a dynamic
    solver's runs (each far longer than a worker's start-up: all cores) and for more than
    ``POOL_POSITIONS`` quasi-static positions to solve (all cores)."""
    cores = os.cpu_count() or 1
    return not (workers is not None or cores < 2 or kind != "static"
                or runs * len(model.cycle_ratio()) > POOL_POSITIONS)


def workers_for(model, runs: int, kind: str, workers=None) -> int:
    """How many local workers ``runs`` evaluations of ``model`` get, with the pool's fork
    server started at once where there will be a pool, so that its imports (and numba's set-up,
    where the kernels are numba's) overlap this process's work. Where the choice needs no timed run
    (``needs_timing``) none is made: it would load the kernels in this process, which then
    runs none; otherwise ``measure`` times one (compiling the kernels once if the cache is
    cold) and ``choose_workers`` decides."""
    from .execution import start_pool

    workers = decide_workers(model, runs, kind, workers)
    if workers > 1:
        start_pool()
    return workers


def decide_workers(model, runs: int, kind: str, workers=None, est=None) -> int:
    """The workers ``workers_for`` gives (without starting anything): ``choose_workers`` on
    ``est`` (timed here if None) where the choice ``needs_timing``, else the given workers or
    all cores."""
    if needs_timing(model, runs, kind, workers):
        return choose_workers(est or measure(model), runs)
    return workers or os.cpu_count() or 1


def outputs_s(runs: int, positions: int) -> float:
    """Expected time of a study's transformation and outputs, s (see ``OUTPUTS_S``)."""
    return OUTPUTS_S + OUTPUTS_PER_POINT_S * runs * positions


def process_age_s() -> float:
    """Seconds since this process started (Linux: /proc; elsewhere since fuzzygear's import)."""
    from pathlib import Path

    try:
        fields = Path("/proc/self/stat").read_text().rsplit(")", 1)[1].split()
        uptime = float(Path("/proc/uptime").read_text().split()[0])
        return uptime - int(fields[19]) / os.sysconf("SC_CLK_TCK")
    except (OSError, ValueError, IndexError):
        return time.perf_counter() - fuzzygear.IMPORTED_AT
