"""The helper process that draws and writes outputs (``fuzzygear.drawing``)."""

import os

import pytest

from fuzzygear import drawing


def _pid_and(x):
    return os.getpid(), x


def test_helper_runs_the_tasks_in_their_order_in_two_processes():
    with drawing.helper(()) as ex:
        if ex is None:
            pytest.skip("no second core or no fork here")
        out = drawing.run_all(ex, [(_pid_and, (k,)) for k in range(5)])
    assert [x for _, x in out] == [0, 1, 2, 3, 4]
    pids = {pid for pid, _ in out}
    # the first task in the helper's forked process, the rest in the helper: neither is this one
    assert len(pids) == 2 and os.getpid() not in pids
    assert out[0][0] != out[1][0] and len({pid for pid, _ in out[1:]}) == 1


def test_helper_keeps_dask_out():
    import sys

    with drawing.helper(()) as ex:
        if ex is None:
            pytest.skip("no second core or no fork here")
        seen = ex.submit(_dask_blocked).result()
    assert seen  # in the helper, xarray cannot import it
    assert sys.modules.get("dask", "absent") is not None  # this process is untouched


def _dask_blocked():
    import sys

    return "dask" in sys.modules and sys.modules["dask"] is None
