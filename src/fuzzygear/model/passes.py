"""The run-up and the run-down of a speed sweep of periodic steady states (mm, N, s, rad):
the states an experiment reaches when it changes speed in small steps, each speed's Newton
iteration (``periodic.CycleMap.steady``) started from the branch's tangent at the speed
before; where a branch ends (a fold) the motion is integrated at the new speed until it has
settled, as the experiment's jump, and Newton started there. ``continuation`` traces the
curve between the two passes where they differ.
"""

import numpy as np

from .periodic import CycleMap

ANGLE_SCALE = 1e-5  # rad: the scaled variables' unit of the angles (a TE of about 1 um)
ABOVE = 0.15  # of the range (at least 10 % of the top speed): how far above it a fold is sought
PASS_STEP = 0.05  # relative: a pass's speed step where its branch bends
PASS_MAX = 0.15  # and where it runs straight (Newton converging in FAST iterations or fewer)
FAST = 4
SETTLE = 30  # mesh cycles a pass integrates where its branch ends (a jump), at most
MIN_SETTLE = 10  # and at least


def counter(progress, offset, total):
    return None if progress is None else (lambda i: progress(offset + i, total))


def run_pass(cm: CycleMap, speeds, progress=None, first=None, fallback=None, trail=None,
             mirror=None):
    """The states at ``speeds`` in their order, as a run-up or run-down reaches them: from
    each state the next, through intermediate speeds (not reported; ``_walk``: ``PASS_STEP``
    to ``PASS_MAX`` apart), by Newton's method from the branch's tangent; where the branch
    ends (a fold: Newton fails or lands off the tangent), the motion is integrated at the new
    speed from the last state until settled (``_settled``), as the experiment's jumps, and
    Newton started there.
    The first state from ``first`` (a state at another speed) or, as one after a failure,
    from the static state; where neither converges at the first speed, from ``fallback`` (the
    run-up's state there, where the run-down starts as the experiment does).

    ``trail`` (a list) receives, for each state, whether it was reached from the one before
    along its branch, with no jump. ``mirror``: a run-up's states and trail at the same
    speeds ascending, for a run-down (``speeds`` descending): where the run-down's state is
    the run-up's and the run-up came to it from the speed below along its branch, the
    run-down's state there is the run-up's (the same branch, followed back), copied rather
    than solved again."""
    out, last, step, copy = [], first, PASS_STEP, None
    for p, om in enumerate(speeds):
        st, joined = None, False
        if copy is not None:
            st, copy, joined = copy, None, True
        elif last is not None:
            st, step, joined = _walk(cm, last, om, step)
        if st is None:
            st = cm.steady(om)
            if not st.converged:
                st = cm.steady(om, settle=20)
        if not st.converged and not out and fallback is not None and fallback.converged:
            st = cm.steady(om, fallback.y0, y0_speed=fallback.speed)
        out.append(st)
        if trail is not None:
            trail.append(joined and st.converged)
        last = st if st.converged else None
        if mirror is not None and last is not None:
            copy = _mirrored(cm, mirror, len(speeds) - 1 - p, last)
        if progress:
            progress(len(out))
    return out


def _mirrored(cm, mirror, i, st):
    """The run-up's state below index ``i`` (ascending) where ``st`` is its state at ``i`` and
    it came there from below along its branch (``run_pass``'s ``mirror``); else None."""
    states, trail = mirror
    if i > 0 and trail[i] and states[i - 1].converged and not states_differ(cm, st, states[i]):
        return states[i - 1]
    return None


def _walk(cm, last, om, step):
    """(the state at ``om`` reached from ``last`` on its branch (``follow``) or, where the
    branch ends, where the motion goes (``_settled``), in equal relative steps of at most
    ``step``, or None; the step to go on with; whether it came with no jump). The step grows
    by half after a state found in ``FAST`` Newton iterations or fewer, up to ``PASS_MAX``,
    and is ``PASS_STEP`` again after one that took more or a jump: small where the branch
    bends or ends, long where it is straight."""
    joined = True
    while last is not None:
        n = int(np.ceil(abs(np.log(om / last.speed)) / np.log1p(step) - 1e-9))
        w = om if n <= 1 else last.speed * (om / last.speed) ** (1.0 / n)
        st, end = follow(cm, last, w)
        if st is None:
            st, step, joined = _settled(cm, end, w), PASS_STEP, False
        else:
            step = min(1.5 * step, PASS_MAX) if st.iterations <= FAST else PASS_STEP
        last = st
        if w == om:
            return st, step, joined
    return None, step, False


def follow(cm, last, w, depth=2):
    """(the state at ``w`` on ``last``'s branch or None where it ends before, the last state
    on it reached), the step halved up to ``depth`` times."""
    st = _on_branch(cm, last, w)
    if st is not None:
        return st, st
    if depth > 0:
        mid = _on_branch(cm, last, 0.5 * (last.speed + w))
        if mid is not None:
            return follow(cm, mid, w, depth - 1)
    return None, last


def _settled(cm, last, w):
    """Where the motion from ``last`` goes at ``w``: settled until the mesh mode's free
    vibration has decayed to 5 % (``_settle_cycles``: a jump's transient dies over tens of
    cycles near resonance, a few far below it), then Newton; settled ``3 SETTLE`` cycles
    more and Newton if that fails; or None."""
    y = last.y0.copy()
    y[cm.n:] *= w / last.speed
    for cycles in (_settle_cycles(cm, w), 3 * SETTLE):
        y = cm.settle(y, w, cycles)
        st = cm.steady(w, y)
        if st.converged:
            return st
    return None


def _settle_cycles(cm, w):
    """Mesh cycles at ``w`` over which the linear mesh mode's free vibration decays to
    exp(-3): zeta omega_n T a cycle, T = pitch / w; at least ``MIN_SETTLE``, at most
    ``SETTLE`` (and ``SETTLE`` where the mode is not known)."""
    decay = cm.damping_ratio * cm.natural_frequency * cm.pitch / w
    if not np.isfinite(decay) or decay <= 0:
        return SETTLE
    return int(np.clip(np.ceil(3.0 / decay), MIN_SETTLE, SETTLE))


def beyond(cm, top, lo, hi):
    """The state the run-up jumps to where its branch ends above the range (followed in the
    pass's steps as far as ``ABOVE`` of the range, at least 10 % of the top speed): the
    run-down's start; None where the branch runs on."""
    reach = hi + max(ABOVE * (hi - lo), 0.10 * hi)
    last = top
    for w in (*_between(top.speed, reach), reach):
        st, end = follow(cm, last, w)
        if st is None:
            return _settled(cm, end, w)
        last = st
    return None


def _on_branch(cm, last, w):
    """Newton at ``w`` from ``last``'s tangent; None unless it converges near the tangent's
    guess (else it has left the branch: a fold lies between)."""
    try:
        guess = last.y0 + (w - last.speed) * cm.slope(last)
    except np.linalg.LinAlgError:
        return None
    st = cm.steady(w, guess)
    step = np.max(np.abs(guess - last.y0)[:cm.n])
    if st.converged and np.max(np.abs(st.y0 - guess)[:cm.n]) <= 0.5 * step + ANGLE_SCALE:
        return st
    return None


def _between(a, b):
    """Speeds strictly between a and b, geometrically spaced at most ``PASS_STEP`` apart."""
    n = int(np.ceil(abs(np.log(b / a)) / np.log1p(PASS_STEP)))
    return a * (b / a) ** (np.arange(1, n) / n) if n > 1 else np.zeros(0)


def states_differ(cm, a, b):
    return (a is not None and b is not None and a.converged and b.converged
            and np.max(np.abs(a.y0 - b.y0)[:cm.n]) > 1e-3 * ANGLE_SCALE)


__all__ = ["beyond", "counter", "follow", "run_pass", "states_differ"]
