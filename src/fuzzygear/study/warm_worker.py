"""Imported by a local pool's fork server before it forks the workers (``execution``).

A process's first compiled call sets up numba's CPU target: it imports and registers numba's
implementations (and scipy.linalg), 0.4 s here, against 20 ms to load a cached kernel. Done
once in the server, it is inherited by every worker forked from it, so none pays it before its
first result.
"""

from numba import njit


@njit(cache=True)
def _one(x):
    return x + 1.0


_one(1.0)
