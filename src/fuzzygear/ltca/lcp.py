"""The loaded contact problem of many positions at once: contact forces and the driven gear's
lag that carry the torque (mm, N, rad).

At each position, with the candidates' rigid gaps g (mm), their arms a (mm: the gap's decrease
per radian of the driven gear's lag beta) and their compliance C (mm/N), the forces F solve the
complementarity problem

    r = g + C F - a beta >= 0,   F >= 0,   F . r = 0,   a . F = T,

the stationarity conditions of min 1/2 F'CF + g'F subject to a'F = T and F >= 0, whose multiplier
of the torque balance is beta. The near field of each contact (``nearfield.near_field``) adds
a secant compliance that depends on its force, updated between solves until the forces settle.

An active-set method on all positions together (the problems are a few candidates each, and
one batched linear solve a step serves them all): the candidates in contact solve the linear
system with the torque balance; a negative force leaves the set, the most overlapping gap joins
it, until neither happens. The result is then checked against the conditions above (every
force and lag finite, the forces non-negative, no gap closed past the tolerance, every loaded
contact closed, the torque balanced): a position that fails any is an error naming it, as is
one whose active set returns to one it left (cycling) or that does not settle.
"""

import numpy as np

from ..errors import ConvergenceError

MAX_STEPS = 60  # active-set changes and near-field updates together, at most
GAP_CHECK = 1e-6  # of the largest deflection: the gap residual the check allows (1e-5 um here)


class ContactError(ConvergenceError):
    """A position's contact problem that did not settle or failed its check: ``position``
    its index among those solved together, ``reason`` what went wrong, ``where`` the position
    in the user's terms (its cycle ratio and driver angle)."""

    def __init__(self, position: int, reason: str, where: str | None = None):
        self.position, self.reason = position, reason
        super().__init__(f"the contact problem {where or f'of position {position}'}: {reason}")


def solve(C, g, arm, torque, near, tol=1e-9):
    """Forces (P, m) and lags (P,) of the positions' problems.

    Parameters
    ----------
    C : (P, m, m) compliance, mm/N; g : (P, m) gaps, mm (inf: not a candidate); arm : (P, m)
    arms, mm; torque : N mm; near : callable, (forces (..., P, m), mask (P, m) or None) ->
    secant compliance (..., P, m) of each contact's near field, whose displacement is force
    times it, of the masked contacts at least (the others are not read); the leading axes are
    forces at which it is asked at once.

    Returns
    -------
    F, beta, steps : forces (N), lags (rad) and the steps the slowest position took.

    Raises
    ------
    ContactError
        Naming the first position whose problem has a non-finite input, did not settle,
        cycled, or failed the check of its solution.
    """
    P, m = g.shape
    cand = np.isfinite(g)
    _finite_inputs(C, g, arm, cand)
    g0 = np.where(cand, g, 0.0)
    scale = abs(torque) / max(np.abs(arm[cand]).max(initial=0.0), 1e-9) + 1e-12  # N
    nominal = np.full((P, m), scale)  # where a contact's near field is taken before it carries
    # start: the candidates the lag closes before the first one alone would carry the torque
    # (rigid, they close at a lag of gap / arm; the first one's own compliance sets how far
    # past it the lag goes)
    sense = np.sign(torque) if torque else 1.0
    reach = np.where(cand & (sense * arm > 0), g0 / np.where(arm == 0, 1.0, sense * arm), np.inf)
    first = np.argmin(reach, axis=1)
    rows = np.arange(P)
    own = near(nominal, np.arange(m)[None, :] == first[:, None])[rows, first]
    alone = (C[rows, first, first] + own) * abs(torque) / arm[rows, first] ** 2
    active = reach <= reach[rows, first][:, None] + alone[:, None]
    F = np.zeros((P, m))
    done = np.zeros(P, bool)
    eye = np.eye(m, dtype=bool)
    gap_tol = tol * np.abs(g0).max(initial=1e-3) + 1e-12
    bits = 1 << np.arange(m, dtype=np.int64)
    left = np.full((MAX_STEPS, P), -1, np.int64)  # the active sets each position has left
    for step in range(1, MAX_STEPS + 1):
        # Newton on the near field: its displacement F chi(F) linearised about the forces
        at = np.where(F > 0, F, nominal)
        # at the forces and a step past them in one call (its cost is numpy's per call);
        # only the active contacts' enter K
        chi, past = near(np.stack([at, at * (1.0 + 1e-4)]), active)
        tangent = chi + (past - chi) * 1e4
        both = active[:, :, None] & active[:, None, :]
        K = np.zeros((P, m + 1, m + 1))
        K[:, :m, :m] = np.where(both, C + tangent[:, :, None] * eye, eye)
        K[:, :m, m] = np.where(active, -arm, 0.0)
        K[:, m, :m] = np.where(active, arm, 0.0)
        rhs = np.where(active, -g0 - F * (chi - tangent), 0.0)
        rhs = np.concatenate([rhs, np.full((P, 1), float(torque))], 1)
        x = np.linalg.solve(K, rhs[..., None])[..., 0]
        Fn, beta = np.where(active, x[:, :m], 0.0), x[:, m]
        # the gaps of the contacts out of the set, where Fn = 0 and so is their near field's
        # displacement (the others' are closed by the solve)
        r = g0 + np.einsum("pij,pj->pi", C, Fn) - arm * beta[:, None]
        leave = active & (Fn < -tol * scale)
        enter = cand & ~active & (r < -gap_tol)
        leaving = leave.any(1)
        change = ~done & (leaving | enter.any(1))
        if change.any():
            # the sets the changing rows leave (a row that does not settle is asked afterwards
            # whether it came back to one: the active-set method cycling)
            left[step - 1] = np.where(change, (active * bits).sum(axis=1), -1)
            out = np.flatnonzero(change & leaving)
            active[out, np.argmin(np.where(leave, Fn, np.inf), axis=1)[out]] = False
            join = np.flatnonzero(change & ~leaving)
            active[join, np.argmin(np.where(enter, r, np.inf), axis=1)[join]] = True
        moved = np.abs(Fn - F).max(axis=1) > tol * scale
        F = np.where(change[:, None], F, np.maximum(Fn, 0.0))
        done = ~change & ~moved  # a NaN compares false and looks settled: ``check`` finds it
        if done.all():
            check(C, g0, cand, arm, torque, near, nominal, F, beta)
            return F, beta, step
    bad = int(np.flatnonzero(~done)[0])
    sets = left[:, bad][left[:, bad] >= 0]
    why = ("its active set returned to one it had left (the active-set method cycles)"
           if np.unique(sets).size < sets.size
           else f"its contact problem did not settle in {MAX_STEPS} steps")
    raise ContactError(bad, why)


def _finite_inputs(C, g, arm, cand):
    """Refuse a position whose candidates' compliance or arms are not finite numbers (a NaN
    would make every comparison false, and the position settle at once)."""
    both = cand[:, :, None] & cand[:, None, :]
    ok = (np.where(both, np.isfinite(C), True).all(axis=(1, 2))
          & np.where(cand, np.isfinite(arm), True).all(axis=1) & ~np.isnan(g).any(axis=1))
    if not ok.all():
        raise ContactError(int(np.flatnonzero(~ok)[0]), "the compliance, a gap or an arm of "
                           "its contacts is not a finite number")


def check(C, g0, cand, arm, torque, near, nominal, F, beta):
    """The solution's check: finite, F >= 0, every gap open or closed (r >= 0 to a tolerance
    of ``GAP_CHECK`` of the largest deflection), every loaded contact closed (r = 0 to it) and
    a . F = T to 1e-9 of T; raises ``ContactError`` at the first position that fails."""
    if not (np.isfinite(F).all() and np.isfinite(beta).all()):
        bad = int(np.flatnonzero(~(np.isfinite(F).all(1) & np.isfinite(beta)))[0])
        raise ContactError(bad, "a force or the lag is not a finite number")
    deflection = np.einsum("pij,pj->pi", C, F) + near(np.where(F > 0, F, nominal), F > 0) * F
    r = g0 + deflection - arm * beta[:, None]
    tol = GAP_CHECK * np.abs(deflection).max(axis=1) + 1e-12
    tests = (("a contact force is negative", (F < 0).any(1)),
             ("a gap is closed past its contact", (cand & (r < -tol[:, None])).any(1)),
             ("a loaded contact is open", ((F > 0) & (np.abs(r) > tol[:, None])).any(1)),
             ("its forces do not carry the torque",
              np.abs((arm * F).sum(1) - torque) > 1e-9 * abs(torque) + 1e-12))
    for what, bad in tests:
        if bad.any():
            raise ContactError(int(np.flatnonzero(bad)[0]), f"its solution fails the check: "
                               f"{what}")
