"""Where evaluations run: in-process, a local process pool, or a Dask distributed cluster.

All three are ``concurrent.futures`` executors (or None), so the study has one code path.
"""

import multiprocessing as mp
import os
import re
from contextlib import contextmanager

from ..errors import InputError
from ..processes import process_pool

MODEL = "fuzzygear.study.model"  # what a study's workers import before their first task

# a scheduler's address as distributed takes it: [protocol://]host:port, the host a name, an
# IPv4 address or a bracketed IPv6 one
_ADDRESS = re.compile(r"^(?:(?:tcp|tls|ws|wss|ucx)://)?(?:[A-Za-z0-9_.-]+|\[[0-9A-Fa-f:.]+\])"
                      r":(\d{1,5})$")


def scheduler_address(address, field="--scheduler"):
    """``address`` checked as a Dask scheduler's, ``tcp://HOST:PORT`` (``HOST:PORT``; tls,
    ws, wss and ucx likewise): refused with one line (``InputError``) before anything starts,
    where distributed gave a traceback of 199 lines."""
    m = _ADDRESS.match(address.strip())
    if m is None or not 0 < int(m.group(1)) < 65536:
        raise InputError(field, f"{address!r} is not a Dask scheduler address: give "
                                "tcp://HOST:PORT (port 1 to 65535; tls://, ws://, wss:// or "
                                "ucx:// likewise)")
    return address.strip()


@contextmanager
def study_executor(workers=None, scheduler=None, preload=MODEL):
    """Yield (executor or None, description).

    ``scheduler`` (or the environment's DASK_SCHEDULER_ADDRESS) selects a Dask cluster;
    otherwise a local process pool of ``workers`` processes (all cores by default); one worker
    runs in this process. ``preload``: the module the pool's workers import before their first
    task.
    """
    field = "--scheduler" if scheduler else "DASK_SCHEDULER_ADDRESS"
    scheduler = scheduler or os.environ.get("DASK_SCHEDULER_ADDRESS")
    if scheduler:
        scheduler = scheduler_address(scheduler, field)
        from distributed import Client

        try:
            client = Client(scheduler, timeout="20s")
        except (OSError, ValueError, TypeError) as exc:
            raise InputError(field, f"cannot reach Dask scheduler {scheduler}: "
                                    f"{exc}") from None
        try:
            n = len(client.scheduler_info().get("workers", {}))
            yield client.get_executor(), f"on the Dask cluster {scheduler} ({n} workers)"
        finally:
            client.close()
        return
    n = workers or os.cpu_count() or 1
    if n < 1:
        raise InputError("--workers", f"must be >= 1, got {n}")
    if n == 1:
        yield None, "in this process"
        return
    # the workers end with this process however it ends, and are killed, not waited for,
    # when a signal or an error ends the block (``processes.process_pool``)
    with process_pool(n, _fork_server(preload)) as ex:
        yield ex, f"on a local process pool ({n} workers)"


def start_pool(preload=MODEL):
    """Start the local pool's fork server now, before ``study_executor`` needs it (it uses the
    same server), so that its imports (and numba's set-up, where the kernels are numba's) run
    while this process goes on."""
    from multiprocessing import forkserver

    _fork_server(preload)
    forkserver.ensure_running()


def _fork_server(preload):
    # forkserver: workers fork from a clean server that has already imported the model and
    # loaded its kernel (warm_worker: once, not once per worker), so they start fast and never
    # inherit this process's threads
    # one BLAS thread per worker: with n workers on n cores, OpenBLAS's own threads (the
    # integrator's LU solves) spin against each other and a dynamic run took 6x as long
    for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(var, "1")
    ctx = mp.get_context("forkserver")
    ctx.set_forkserver_preload([preload, "fuzzygear.study.warm_worker"])
    return ctx
