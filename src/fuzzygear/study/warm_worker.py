"""Imported by a local pool's fork server before it forks the workers (``execution``).

It loads the quasi-static kernel, so that every worker forked from the server inherits it. The
ahead-of-time kernel (``model.aot``) loads in a millisecond without numba. Where numba compiles
the kernel instead, a process's first compiled call also sets up numba's CPU target: it
imports and registers numba's implementations (and scipy.linalg), 0.4 s here, against 20 ms to
load a cached kernel; done once in the server, no worker pays it before its first result.
"""

from ..model.aot import kernel

if not kernel("solve_curve")[1]:
    from numba import njit

    @njit(cache=True)
    def _one(x):
        return x + 1.0

    _one(1.0)
