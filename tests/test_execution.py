"""Where evaluations run (``fuzzygear.study.execution``)."""

import sys


def _kernel_state():
    from fuzzygear.model.aot import kernel

    # numba.np.arraymath: imported by numba's first compiled call
    return kernel("solve_curve")[1], "numba" in sys.modules, "numba.np.arraymath" in sys.modules


def test_pool_workers_start_with_the_kernel_loaded():
    """The fork server loads the kernel once (``warm_worker``), so a worker's first task finds
    it loaded: the ahead-of-time one without numba at all, or else numba's target set up,
    which a worker that had only imported the model would do on its first compiled call,
    about 0.4 s here, each worker on its own."""
    from fuzzygear.study.execution import study_executor

    with study_executor(2) as (ex, _):
        ahead_of_time, numba, set_up = ex.submit(_kernel_state).result()
    assert (not numba) if ahead_of_time else set_up
