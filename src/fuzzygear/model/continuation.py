"""Periodic steady states along speed: pseudo-arclength continuation through the turning points,
each point with its Floquet stability, and the speed sweep built on it (mm, N, s, rad; DTE um).

The fixed points x = P(x; om) of the mesh-cycle map (``periodic``) form curves in (x, om).
Near a resonance whose mesh softens as the contact opens the curve folds: over a band of
speeds it passes three times, two stable states and an unstable one between them, and a run-up
or run-down by time integration jumps at the folds. Continuation in om alone stops at a fold;
pseudo-arclength continuation (Keller, 1977; Nayfeh & Balachandran, Applied Nonlinear
Dynamics, 1995, sec. 6.9) follows the curve by its arc length s in scaled variables, a
predictor along the tangent and a Newton corrector on [x - P(x; om), t . (z - z_pred)] = 0,
with the step halved when the corrector does not converge and grown when it converges fast.
A fold is where the tangent's om component changes sign; it is located by bisection in s.

``periodic_sweep`` traces the curve over the requested speeds' range, splits it at its folds
into branches, each monotone in speed, and solves each requested speed on each branch that
covers it by Newton's method at that speed: every number reported is a converged fixed point
at the speed it is given for, never an interpolation between traced points.
"""

from dataclasses import dataclass, field, replace

import numpy as np

from . import resolution
from .damping import resolved
from .dynamics import DynamicSettings
from .passes import ABOVE, ANGLE_SCALE, beyond, counter, follow, run_pass, states_differ
from .periodic import SHOOT_TOL, STEPS, TAIL, CycleMap, SteadyState

FOLD_TOL = 2e-3  # relative: a fold's speed is bisected to this
TRACE_POINTS = 80  # points a trace takes at most
STALL_POINTS = 20  # points after which a trace that has not covered ``stall`` rad/s stops


@dataclass(frozen=True)
class PathPoint:
    state: SteadyState
    tangent_speed: float  # the tangent's om component (scaled): its sign changes at a fold


@dataclass(frozen=True)
class PeriodicSweep:
    """Steady states at the requested speeds on each branch: arrays, one entry a solution
    (``speeds`` may repeat where branches coexist): ``branch`` (0, 1, ...: the solutions at
    a speed in order of their DTE; -1: none converged), ``stable``, ``converged``, ``dte_pp``,
    ``dte_rms`` (um), ``force_factor``, ``max_multiplier`` (the largest Floquet multiplier's
    modulus); ``folds``: the speeds of the curve's turning points (rad/s), ``path``: the
    traced points (speed, DTE peak-to-peak, stable) for the figure; ``z1`` the driver's
    teeth; ``states`` each entry's ``SteadyState``."""

    speeds: np.ndarray
    branch: np.ndarray
    stable: np.ndarray
    converged: np.ndarray
    dte_pp: np.ndarray
    dte_rms: np.ndarray
    force_factor: np.ndarray
    max_multiplier: np.ndarray
    folds: np.ndarray
    path: np.ndarray
    z1: int
    states: tuple = ()
    passes: np.ndarray | None = None  # (speed, run-up DTE p-p, run-down DTE p-p) rows, um
    # (lowest, highest) speed, rad/s, of each band where the run-up and run-down differ and
    # the curve between them was not traced: its unstable states and folds are not reported
    untraced: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    # each state's steps a mesh cycle and its numbers' largest relative change from half as
    # many (``resolution``; None: all at the sweep's steps, unchecked)
    steps: np.ndarray | None = None
    resolution: np.ndarray | None = None

    @property
    def mesh_frequency(self):
        return self.z1 * self.speeds


class _Tracer:
    """The corrector and tangent of the continuation on ``cm`` over [lo, hi] rad/s."""

    def __init__(self, cm: CycleMap, lo, hi):
        self.cm, self.lo, self.hi = cm, lo, hi
        self.ws = max(hi - lo, 0.05 * hi)  # one speed: a scale of 5 % of it
        n = cm.n
        # the speeds' unit is the range's: the driven gear's speed follows om one for one
        self.xs = np.r_[np.full(n, ANGLE_SCALE), np.full(n, self.ws)]

    def system(self, x, w):
        """(residual, Jacobian (2n, 2n + 1), states run) in scaled variables at (x, w)."""
        cm = self.cm
        y, te, ft, J, failed = cm.run(x, w, monodromy=True)
        if failed or not np.isfinite(y).all():
            return None
        dw = 1e-6 * w
        yw = cm.run(x, w + dw)[0]
        xs = self.xs
        r = (y - x) / xs
        A = np.empty((x.size, x.size + 1))
        A[:, :-1] = (J - np.eye(x.size)) * xs[None, :] / xs[:, None]
        A[:, -1] = (yw - y) / dw * self.ws / xs
        mult = np.linalg.eigvals(J)
        state = SteadyState(w, x.copy(), te, ft, mult, True, 0, cm.static_force, J)
        return r, A, state

    def tangent(self, A, previous=None, sense=1.0):
        """The unit null vector of A (scaled), oriented along ``previous`` (else om up, or down
        for ``sense`` -1)."""
        n = A.shape[0]
        B = np.vstack([A, previous if previous is not None else np.r_[np.zeros(n), sense]])
        t = np.linalg.solve(B, np.r_[np.zeros(n), 1.0])
        return t / np.linalg.norm(t)

    def correct(self, x, w, t, ds, max_iter=8):
        """The point at arc length ``ds`` along ``t`` from (x, w): (x, w, A, state) or None."""
        xs = self.xs
        u0 = np.r_[x / xs, w / self.ws]
        up = u0 + ds * t
        u = up.copy()
        full, A, state = True, None, None
        for _ in range(max_iter):
            xi, wi = u[:-1] * xs, u[-1] * self.ws
            if not wi > 0:
                return None
            out = self.system(xi, wi) if full else self._check(xi, wi, state)
            if out is None:
                return None
            r, A, state = out[0], A if out[1] is None else out[1], out[2]
            f = np.r_[r, t @ (u - up)]
            size = np.max(np.abs(r)) * ANGLE_SCALE
            if size < SHOOT_TOL and abs(f[-1]) < 1e-10:
                return xi, wi, A, state
            u = u - np.linalg.solve(np.vstack([A, t]), f)
            full = size > TAIL  # as ``CycleMap.steady``: the next run only checks
        return None

    def _check(self, x, w, last):
        """(residual, None, state) at (x, w) by one cycle without its derivatives: the state's
        multipliers ``last``'s, the iterate's before."""
        cm = self.cm
        y, te, ft, _, failed = cm.run(x, w)
        if failed or not np.isfinite(y).all():
            return None
        state = SteadyState(w, x.copy(), te, ft, last.multipliers, True, 0, cm.static_force,
                            last.jacobian)
        return (y - x) / self.xs, None, state


def trace(cm: CycleMap, lo, hi, start: SteadyState, ds=0.1, max_points=400, reach=0.3,
          sense=1.0, stall=0.0):
    """The curve of fixed points from ``start`` until om leaves [lo - reach (hi - lo),
    hi + reach (hi - lo)]: past the range, so that a fold just outside it, where a branch
    turns back into it, is found; first towards higher speeds (``sense`` 1) or lower (-1); it
    stops after ``STALL_POINTS`` points that span less than ``stall`` rad/s (a curve that
    wiggles finer than the speeds asked). A list of ``PathPoint`` and the fold speeds
    (bisected)."""
    tr = _Tracer(cm, lo, hi)
    out = tr.system(start.y0, start.speed)
    if out is None:
        return [], []
    _, A, state = out
    t = tr.tangent(A, sense=sense)
    path = [PathPoint(start, float(t[-1]))]
    x, w = start.y0, start.speed
    folds = []
    ds_min, ds_max = 1e-4, 1.0
    span = max(hi - lo, 0.10 * hi / max(reach, 1e-9))
    bottom, top = lo - reach * span, hi + reach * span
    while len(path) < max_points and bottom <= w <= top:
        if len(path) == STALL_POINTS and _span(path) < stall:
            break  # turning finer than the speeds asked: it would take thousands of points
        got = tr.correct(x, w, t, ds)
        if got is None:
            ds *= 0.5
            if ds < ds_min:
                break
            continue
        xn, wn, A, state = got
        tn = tr.tangent(A, t)
        if np.sign(tn[-1]) != np.sign(t[-1]):
            folds.append((len(path), _bisect_fold(tr, x, w, t, ds)))
        x, w, t = xn, wn, tn
        path.append(PathPoint(state, float(t[-1])))
        ds = min(ds * 1.5, ds_max)
    return path, sorted(f for i, f in _real_folds(path, folds) if not _through(cm, path, i, f))


def _span(path):
    w = [p.state.speed for p in path]
    return max(w) - min(w)


def _real_folds(path, folds):
    """The folds (index of the point after, speed), less a sign of the tangent's speed that
    flips at one point only and back at the next (a tangent taken near another singular
    point, not a turn)."""
    flips = {i for i, _ in folds}
    out = []
    for i, f in folds:
        if f is None or (i + 1) in flips or (i - 1) in flips:
            continue
        if not out or f > out[-1][1] * (1 + 2 * FOLD_TOL) or f < out[-1][1] * (1 - 2 * FOLD_TOL):
            out.append((i, f))
    return out


def _through(cm, path, i, f):
    """Whether the branch the trace came along runs on in speed past the fold ``f`` it found
    after ``path[i - 1]``: Newton's method from that point's tangent (``passes.follow``)
    lands on the branch beyond the fold. Then the tangent's turn was a kink of the curve
    (a contact that starts or ends grazing, where the map is not smooth), not a fold: the
    reference pair's run-up passes 436-439 rad/s in 0.1 rad/s steps, its DTE falling, where
    a trace once turned at 436.3."""
    before = path[i - 1]
    sense = np.sign(before.tangent_speed)
    if sense == 0:
        return False
    beyond = f * (1 + sense * 3 * FOLD_TOL)
    return follow(cm, before.state, beyond)[0] is not None


def _bisect_fold(tr, x, w, t, ds):
    """The speed at the fold between (x, w) and its point at arc length ``ds``: bisected in
    arc length until the bracket in speed is within ``FOLD_TOL``; the extreme speed reached."""
    lo, hi = 0.0, ds
    best = None
    for _ in range(30):
        mid = 0.5 * (lo + hi)
        got = tr.correct(x, w, t, mid)
        if got is None:
            break
        xm, wm, A, _ = got
        tm = tr.tangent(A, t)
        best = wm if best is None else (max(best, wm) if t[-1] > 0 else min(best, wm))
        if np.sign(tm[-1]) == np.sign(t[-1]):
            lo = mid
        else:
            hi = mid
        if (hi - lo) * tr.ws < FOLD_TOL * w:
            break
    return best


def _branches(path):
    """Indices of ``path`` split where the tangent's speed component changes sign and keeps
    it (a one-point flip is not a turn: ``_real_folds``)."""
    sign = np.sign([p.tangent_speed for p in path])
    for i in range(1, len(sign) - 1):
        if sign[i] != sign[i - 1] and sign[i + 1] == sign[i - 1]:
            sign[i] = sign[i - 1]
    out, cur = [], [0]
    for i in range(1, len(path)):
        if sign[i] != sign[i - 1]:
            out.append(cur)
            cur = [i]
        else:
            cur.append(i)
    out.append(cur)
    return out


def periodic_sweep(model, speeds, settings=None, steps=STEPS, progress=None, executor=None,
                   cycle_map=None, resolve=True) -> PeriodicSweep:
    """The periodic steady states at ``speeds`` (rad/s) on every branch found (module
    docstring). A run-up (each speed's Newton iteration from the state of the speed below,
    the first from the static state) and a run-down (from the top speed's state reached from
    the static one, down) give the stable states an experiment reaches, run up or down in
    small steps; where they differ, two stable states coexist and the curve between them is
    traced by continuation, through its folds, for the unstable branch and the jump speeds;
    each requested speed the trace covers is solved on it. ``executor`` (a
    ``concurrent.futures`` executor) traces above the range beside the run-down; ``progress(done,
    total)`` counts the passes' speeds. ``cycle_map``: the map to sweep in place of
    ``model``'s (``meshdynamics.LawCycleMap``: the mesh-law model; ``model`` then unused).
    ``resolve``: the states are solved again at twice the steps, four times, ... where
    ``steps`` do not resolve them (``resolution``: the result's ``steps`` and
    ``resolution``); the traced path and the passes' DTE stay at ``steps``."""
    speeds = np.unique(np.asarray(speeds, float))
    cm = _map(model, settings, steps, cycle_map)
    total = 2 * speeds.size
    lo, hi = float(speeds[0]), float(speeds[-1])
    trail = []
    up = run_pass(cm, speeds, counter(progress, 0, total), trail=trail)
    paths, folds = [], []
    top = up[-1]
    above = None
    if top.converged:  # a fold just above the range: the run-up would jump there
        args = (cm, lo, hi, top, 0.1, TRACE_POINTS // 2, ABOVE)
        above = executor.submit(trace, *args) if executor is not None else trace(*args)
    first = beyond(cm, top, lo, hi) if top.converged else None
    down = run_pass(cm, speeds[::-1], counter(progress, speeds.size, total), first, top,
                    mirror=(up, trail))
    if above is not None:
        path, f = above.result() if executor is not None else above
        paths.append(path)
        folds += f
    if progress:
        progress(total, total)
    down = down[::-1]
    rows = []
    for st in (*up, *down):
        if st.converged:
            _keep(cm, st.speed, st, rows)
    differ = [i for i in range(speeds.size) if states_differ(cm, up[i], down[i])]
    untraced = np.zeros((0, 2))
    if differ and not _covered(paths, speeds[differ]):
        a, b = max(differ[0] - 1, 0), min(differ[-1] + 1, speeds.size - 1)
        if up[a].converged:
            path, f = trace(cm, speeds[a], speeds[b], up[a], reach=0.1,
                            max_points=TRACE_POINTS, stall=(speeds[b] - speeds[a]) / (b - a))
            paths.append(path)
            folds += f
        if not _covered(paths, speeds[differ]):
            untraced = np.array([[speeds[differ[0]], speeds[differ[-1]]]])
    for path in paths:
        for idx in _branches(path):
            _solve_branch(cm, path, idx, speeds, rows)
    res = _result(cm, speeds, rows, paths, folds)
    pp = [[s.dte_pp if s.converged else np.nan for s in p] for p in (up, down)]
    res = replace(res, passes=np.column_stack([speeds, *pp]), untraced=untraced)
    return _resolved(cm, res) if resolve else res


def _resolved(cm, res):
    """``res`` with its states at the steps ``resolution.resolve`` finds enough."""
    states, steps, change = resolution.resolve(cm, res.states)
    return replace(_restated(res, states), steps=steps, resolution=change)


def _restated(res, states):
    """``res`` with its states (and their numbers) replaced by ``states``, one for one."""
    ok = np.array([s.converged for s in states])

    def col(f):
        return np.array([f(s) if s.converged else np.nan for s in states])

    return replace(res, stable=np.array([s.stable for s in states]) & ok, converged=ok,
                   branch=np.where(ok, res.branch, -1), dte_pp=col(lambda s: s.dte_pp),
                   dte_rms=col(lambda s: s.dte_rms), force_factor=col(lambda s: s.force_factor),
                   max_multiplier=col(lambda s: float(np.max(np.abs(s.multipliers)))),
                   states=tuple(states))


def _covered(paths, speeds):
    """Whether the traced paths pass every one of ``speeds`` twice or more (a fold's both
    sides)."""
    w = np.concatenate([[p.state.speed for p in path] for path in paths]) if paths else []
    return len(w) > 1 and all(np.sum(np.diff(np.sign(np.asarray(w) - om)) != 0) >= 2
                              for om in speeds)


def _keep(cm, om, st, rows):
    """Append (om, st) to ``rows`` unless the same state at om is there."""
    if not any(r[0] == om and np.max(np.abs(r[1].y0 - st.y0)[:cm.n]) < 1e-3 * ANGLE_SCALE
               for r in rows):
        rows.append((om, st))


def _solve_branch(cm, path, idx, speeds, rows):
    """Newton at each of ``speeds`` that the branch ``idx`` of ``path`` covers, from its
    nearest point; a solution already found is kept once."""
    ws = np.array([path[i].state.speed for i in idx])
    for om in speeds:
        if not ws.min() * (1 - 1e-12) <= om <= ws.max() * (1 + 1e-12):
            continue
        near = path[idx[int(np.argmin(np.abs(ws - om)))]].state
        st = cm.steady(om, near.y0, y0_speed=near.speed)
        if st.converged:
            _keep(cm, om, st, rows)


def _result(cm, speeds, rows, paths, folds):
    for om in speeds:  # a speed no branch reached: flagged, never reported as a response
        if not any(r[0] == om for r in rows):
            rows.append((om, cm.steady(om, settle=20)))
    rows.sort(key=lambda r: (r[0], r[1].dte_pp if r[1].converged else np.inf))
    st = [r[1] for r in rows]
    ok = np.array([s.converged for s in st])

    def col(f):
        return np.array([f(s) if s.converged else np.nan for s in st])

    branch = _label(rows)
    pts = np.array([(p.state.speed, p.state.dte_pp, p.state.stable) for path in paths
                    for p in path]) if paths else np.zeros((0, 3))
    found = []
    for f in sorted(folds):  # the same fold from two traces once
        if not found or f > found[-1] * (1 + 2 * FOLD_TOL):
            found.append(f)
    return PeriodicSweep(np.array([r[0] for r in rows]), branch,
                         np.array([s.stable for s in st]), ok, col(lambda s: s.dte_pp),
                         col(lambda s: s.dte_rms), col(lambda s: s.force_factor),
                         col(lambda s: float(np.max(np.abs(s.multipliers)))),
                         np.array(found), pts, cm.z1, tuple(st))


def _label(rows):
    """Branch numbers by rank at each speed: 0 the lowest DTE, 1 the next, ...; -1 where
    nothing converged."""
    out, last, rank = [], None, 0
    for om, st in rows:
        rank = rank + 1 if om == last else 0
        last = om
        out.append(rank if st.converged else -1)
    return np.array(out)


def integrated_pass(model, speeds, settings=None, steps=STEPS, direction="up", settle=30,
                    max_settle=300, tol=1e-3, progress=None, start=None, cycle_map=None
                    ) -> PeriodicSweep:
    """The experiment's procedure by time integration (``_periodic_kernel``'s steps): a run-up
    (``direction`` "up") or run-down ("down"), each speed starting from the previous speed's
    final state (the first from ``start``, a state at that speed, or the static state),
    integrated at least ``settle`` mesh cycles
    and on until a cycle's TE repeats the one before to ``tol`` of its peak-to-peak, at most
    ``max_settle``. A speed that does not repeat is reported unconverged (its motion is not
    period-1, or not yet settled), never as a response. ``cycle_map``: as ``periodic_sweep``'s."""
    speeds = np.unique(np.asarray(speeds, float))
    order = speeds if direction == "up" else speeds[::-1]
    cm = _map(model, settings, steps, cycle_map)
    rows, y, last = [], None if start is None else start.y0, order[0]
    for om in order:
        y = cm.static_start(om) if y is None else y * np.r_[np.ones(cm.n),
                                                             np.full(cm.n, om / last)]
        prev, ok = None, False
        for k in range(max_settle):
            y, te, ft, _, failed = cm.run(y, om)
            if failed:
                break
            if prev is not None and k + 1 >= settle:
                ok = np.max(np.abs(te - prev)) <= tol * max(np.ptp(te), 1e-12)
                if ok:
                    break
            prev = te
        state = SteadyState(float(om), y, te, ft, np.full(1, np.nan), bool(ok), k + 1,
                            cm.static_force)
        rows.append((float(om), state))
        last = om
        if progress:
            progress(len(rows))
    rows.sort(key=lambda r: r[0])
    st = [r[1] for r in rows]
    ok = np.array([s.converged for s in st])

    def col(f):
        return np.array([f(s) if s.converged else np.nan for s in st])

    return PeriodicSweep(np.array([r[0] for r in rows]), np.where(ok, 0, -1), ok, ok,
                         col(lambda s: s.dte_pp), col(lambda s: s.dte_rms),
                         col(lambda s: s.force_factor), np.full(len(st), np.nan),
                         np.zeros(0), np.zeros((0, 3)), cm.z1, tuple(st))


def _map(model, settings, steps, cycle_map):
    """``cycle_map``, or the cycle map of ``model`` with the damping its ratios ask."""
    if cycle_map is not None:
        return cycle_map
    return CycleMap(resolved(model, settings or DynamicSettings()), settings, steps)


def run_up_and_down(model, speeds, settings=None, steps=STEPS, cycle_map=None):
    """The run-up's and the run-down's steady states at ``speeds`` (rad/s, ascending), as
    ``periodic_sweep`` finds them (``converged`` False where none was found; the run-down
    from the state the run-up jumps to just above the range, ``passes.beyond``, else from the
    top speed's static state), without the unstable branch: a fuzzy sweep's run.
    ``cycle_map``: as ``periodic_sweep``'s."""
    speeds = np.unique(np.asarray(speeds, float))
    cm = _map(model, settings, steps, cycle_map)
    trail = []
    up = run_pass(cm, speeds, trail=trail)
    first = beyond(cm, up[-1], speeds[0], speeds[-1]) if up[-1].converged else None
    return up, run_pass(cm, speeds[::-1], None, first, up[-1], mirror=(up, trail))[::-1]
