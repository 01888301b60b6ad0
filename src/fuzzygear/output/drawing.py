"""A process that imports the drawing and export libraries while the model runs.

Importing matplotlib and xarray costs more than a small study's model runs (0.6 and 0.9 s
here). A command forks this process before it loads the model's kernels, so that on a machine
with a second core both happen at once; the outputs are then drawn and written from the
results handed to it (pickled: it started before they existed), by itself and by processes it
forks, which inherit its imports. ``forking`` is that fork, with the tasks read from the memory
the processes fork with: a large study's own process forks its outputs' writers with it too.
"""

import multiprocessing as mp
import os
import sys
from contextlib import ExitStack, contextmanager

from ..processes import process_pool

PLOTS = ("fuzzygear.output.figures",)
# a study's helpers: one for the figures, one for the dataset, so that matplotlib's import
# (0.9 s here) and xarray's with the netCDF-4 library's (0.6 s) run side by side
OUTPUTS = (PLOTS, ("fuzzygear.output.dataset",))


@contextmanager
def helper(modules=PLOTS):
    """The helper process for the duration of the block, or None where there is no second
    core or no fork (the caller then draws and writes in-process). Enter it before any thread
    starts."""
    if (os.cpu_count() or 1) < 2 or "fork" not in mp.get_all_start_methods():
        yield None
        return
    # killed, not waited for, when a signal or an error ends the block; it dies with this
    # process however that ends (``processes.process_pool``)
    with process_pool(1, mp.get_context("fork"), _ready, (tuple(modules),)) as ex:
        ex.submit(_nothing)  # start it now
        yield ex


@contextmanager
def helpers(*groups):
    """One ``helper`` a group of modules, all started at once: a tuple of them, or None where
    ``helper`` gives None."""
    with ExitStack() as stack:
        exs = tuple(stack.enter_context(helper(g)) for g in groups)
        yield None if None in exs else exs


def run_all(ex, tasks, n=2):
    """Results of ``tasks`` [(function, args), ...] (in their order), run by the helper ``ex``
    and n - 1 processes it forks, the first task first."""
    return ex.submit(_fan_out, tasks, n).result()


def _nothing():
    return None


def _ready(modules):
    import importlib

    from ..processes import die_with_parent

    die_with_parent()
    keep_dask_out()
    for name in modules:
        mod = importlib.import_module(name)
        warm = getattr(mod, "warm_up", None)
        if warm is not None:
            warm()


def keep_dask_out():
    """Keep dask out of a process that has no dask array (a helper, or one forked to write the
    outputs): xarray imports dask, if installed, to tell dask arrays from others (a second
    here, and distributed on a netCDF write). Not where dask is imported already, nor where
    xarray is: it has then found dask installed, remembers it, and would fail to import it."""
    if "xarray" not in sys.modules:
        sys.modules.setdefault("dask", None)


def _fan_out(tasks, n):
    if n < 2 or len(tasks) < 2:
        return [fn(*args) for fn, args in tasks]
    # the first task to a forked process, the rest here as it runs
    with forking({0: tasks[0]}) as first:
        rest = [fn(*args) for fn, args in tasks[1:]]
        return [first[0].result(), *rest]


def forked(tasks):
    """``{key: fn(*args)}`` of ``tasks`` {key: (fn, args)}, run in their order by as many processes
    forked from this one as there are cores (``forking``), or here, on one core."""
    if min(len(tasks), os.cpu_count() or 1) < 2 or "fork" not in mp.get_all_start_methods():
        return {k: fn(*args) for k, (fn, args) in tasks.items()}
    with forking(tasks) as futures:
        return {k: f.result() for k, f in futures.items()}


@contextmanager
def forking(tasks):
    """{key: future} of ``tasks`` {key: (fn, args)}, submitted in their order to processes
    forked from this one, one a task up to the number of cores; the processes read the tasks'
    data from the memory they fork with (passed as task arguments, every run's curves would be
    pickled once per task), die with it and keep dask out. Leaving the block waits for them."""
    global _FORKED
    _FORKED = tasks
    try:
        with process_pool(min(len(tasks), os.cpu_count() or 1), mp.get_context("fork"),
                          _forked_ready) as ex:
            yield {k: ex.submit(_forked_task, k) for k in tasks}
    finally:
        _FORKED = None


_FORKED = None


def _forked_ready():
    from ..processes import die_with_parent

    die_with_parent()
    keep_dask_out()


def _forked_task(key):
    fn, args = _FORKED[key]
    return fn(*args)
