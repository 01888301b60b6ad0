"""The steps a mesh cycle needs: the periodic states' resolution checked by doubling it (mm, N,
s, rad; DTE um).

The trapezoidal rule of ``_periodic_kernel`` integrates a mesh cycle on a fixed step. The DTE
and its RMS converge fast (within 0.01 % at 256 steps on every pair measured), but the peak
contact force feels the teeth's highest modes, which on a pair with stiff, light teeth make
over 100 oscillations a mesh period: at 256 steps the force factor of the 25/47 pair is 4.9 %
off Radau's. Richardson's idea in its simplest, a posteriori form (Hairer, Norsett & Wanner,
Solving ODEs I, sec. II.4): a state is solved again at twice the steps from itself (its start
state does not depend on the steps) and the relative change of its DTE peak-to-peak, RMS and
force factor taken as its error; while the change exceeds ``TOL``, the state is solved at
twice the steps again, up to ``MAX_STEPS``. Every state is checked, each on its own: which
the teeth's modes upset is not known beforehand (on the 25/47 pair at one speed the low
branch's and not the high one's; on the reference pair 12 of 152 states from 300 to 400
rad/s change by more than 0.4 % from 256 to 512 steps, all in the force factor). The finer
state is kept: more accurate than its change says, at no cost.

A change can be small by chance while the teeth's highest mode is not resolved at all (the
25/47 pair at 645 rad/s: its force factor 1.6042, 1.6057, 1.6148, 1.6289, 1.6289 at 256 to
4096 steps, the mode making 100 oscillations a mesh cycle), so a state is also refined until
the steps give that mode ``PER_OSCILLATION`` steps an oscillation (the undamped highest
natural frequency of the model linearised about its static state).
"""

import numpy as np

TOL = 4e-3  # relative change at twice the steps a state's numbers may show
PER_OSCILLATION = 8  # steps an oscillation of the highest mode, at least
MAX_STEPS = 4096


def with_steps(cm, steps):
    """``cm`` (a ``periodic.CycleMap`` or ``meshdynamics.LawCycleMap``) on ``steps`` steps a
    mesh cycle: a copy, its model shared."""
    from copy import copy

    out = copy(cm)
    out.steps = int(steps)
    return out


def change(a, b) -> float:
    """The largest relative difference of DTE peak-to-peak, RMS and force factor of two states
    (inf if ``b`` did not converge)."""
    if not b.converged:
        return np.inf
    pairs = ((a.dte_pp, b.dte_pp), (a.dte_rms, b.dte_rms), (a.force_factor, b.force_factor))
    return max(abs(x - y) / max(abs(y), 1e-12) for x, y in pairs)


def resolve(cm, states, tol=TOL, max_steps=MAX_STEPS):
    """(states, steps, changes): each of ``states`` (found on ``cm``) solved again by Newton's
    method from itself at twice the steps (or at once at the power of two the highest mode
    asks, ``PER_OSCILLATION`` steps an oscillation of ``cm.highest_frequency``), and again at
    twice those while its numbers change by more than ``tol`` (``change``), at most
    ``max_steps``; the finer state, its steps and its last change (NaN for a state that had
    not converged). A state that converges on the coarser steps but not the finer is
    returned unconverged: a state near where it stops existing, never reported as the
    response."""
    maps, out, steps, changes = {}, [], [], []
    for s in states:
        n, last, cur, base = cm.steps, np.nan, s, cm.steps
        least = PER_OSCILLATION * cm.highest_frequency / (cm.z1 * s.speed)
        while cur.converged and 2 * n <= max_steps:
            # straight to the steps the highest mode asks: the change from the coarser
            # state, larger than from half the steps, is the stricter check
            m = 2 * n
            while m < least and 2 * m <= max_steps:
                m *= 2
            fine = maps.setdefault(m, with_steps(cm, m)).steady(cur.speed, cur.y0)
            last, cur, base, n = change(cur, fine), fine, n, m
            if not last > tol and n >= least:
                break
        if cur.converged and last > tol and base < n // 2:
            # at the most steps, the change from far coarser ones says little of these: the
            # change from half of them does
            half = maps.setdefault(n // 2, with_steps(cm, n // 2)).steady(cur.speed, cur.y0)
            last = change(half, cur) if half.converged else last
        out.append(cur)
        steps.append(n)
        changes.append(last)
    return out, np.array(steps), np.array(changes)


__all__ = ["MAX_STEPS", "PER_OSCILLATION", "TOL", "change", "resolve", "with_steps"]
