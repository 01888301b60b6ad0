"""Where evaluations run (``fuzzygear.study.execution``)."""

import sys


def _numba_set_up():
    return "numba.np.arraymath" in sys.modules  # imported by numba's first compiled call


def test_pool_workers_start_with_numba_set_up():
    """The fork server sets numba's target up once (``warm_worker``), so a worker's first task
    finds it done; a worker that had only imported the model would set it up on its first
    compiled call, about 0.4 s here, each worker on its own."""
    from fuzzygear.study.execution import study_executor

    with study_executor(2) as (ex, _):
        assert ex.submit(_numba_set_up).result()
