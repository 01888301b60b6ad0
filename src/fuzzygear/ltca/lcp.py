"""The loaded contact problem of many positions at once: contact forces and the driven gear's
lag that carry the torque (mm, N, rad).

At each position, with the candidates' rigid gaps g (mm), their arms a (mm: the gap's decrease
per radian of the driven gear's lag beta) and their compliance C (mm/N), the forces F solve the
complementarity problem

    r = g + C F - a beta >= 0,   F >= 0,   F . r = 0,   a . F = T,

the stationarity conditions of min 1/2 F'CF + g'F subject to a'F = T and F >= 0, whose multiplier
of the torque balance is beta. The near field of each contact (``compliance.near_field``) adds
a secant compliance that depends on its force, updated between solves until the forces settle.

An active-set method on all positions together (the problems are a few candidates each, and
one batched linear solve a step serves them all): the candidates in contact solve the linear
system with the torque balance; a negative force leaves the set, the most overlapping gap joins
it, until neither happens. The result is checked against the conditions above.
"""

import numpy as np

MAX_STEPS = 60  # active-set changes and near-field updates together, at most


def solve(C, g, arm, torque, near, tol=1e-9):
    """Forces (P, m) and lags (P,) of the positions' problems.

    Parameters
    ----------
    C : (P, m, m) compliance, mm/N; g : (P, m) gaps, mm (inf: not a candidate); arm : (P, m)
    arms, mm; torque : N mm; near : callable, forces (P, m) -> secant compliance (P, m) added
    to C's diagonal.

    Returns
    -------
    F, beta, steps : forces (N), lags (rad) and the steps the slowest position took.

    Raises
    ------
    RuntimeError
        Naming the first position whose problem did not settle.
    """
    P, m = g.shape
    cand = np.isfinite(g)
    g0 = np.where(cand, g, 0.0)
    F = np.zeros((P, m))
    # start: the candidate that closes first under the torque's sense
    sense = np.sign(torque) if torque else 1.0
    reach = np.where(cand & (sense * arm > 0), g0 / np.where(arm == 0, 1.0, sense * arm), np.inf)
    active = np.zeros((P, m), bool)
    active[np.arange(P), np.argmin(reach, axis=1)] = True
    extra = near(np.full((P, m), abs(torque) / max(np.abs(arm[cand]).max(), 1e-9)))
    done = np.zeros(P, bool)
    eye = np.eye(m, dtype=bool)
    beta = np.zeros(P)
    for step in range(1, MAX_STEPS + 1):
        Ce = C + extra[:, :, None] * eye
        both = active[:, :, None] & active[:, None, :]
        K = np.zeros((P, m + 1, m + 1))
        K[:, :m, :m] = np.where(both, Ce, eye)
        K[:, :m, m] = np.where(active, -arm, 0.0)
        K[:, m, :m] = np.where(active, arm, 0.0)
        rhs = np.concatenate([np.where(active, -g0, 0.0), np.full((P, 1), float(torque))], 1)
        x = np.linalg.solve(K, rhs[..., None])[..., 0]
        Fn, beta = np.where(active, x[:, :m], 0.0), x[:, m]
        r = g0 + np.einsum("pij,pj->pi", Ce, Fn) - arm * beta[:, None]
        scale = np.abs(torque) / max(np.abs(arm).max(), 1e-9) + 1e-12
        leave = active & (Fn < -tol * scale)
        enter = cand & ~active & (r < -tol * np.abs(g0).max(initial=1e-3) - 1e-12)
        change = ~done & (leave.any(1) | enter.any(1))
        worst_leave = np.argmin(np.where(leave, Fn, np.inf), axis=1)
        worst_enter = np.argmin(np.where(enter, r, np.inf), axis=1)
        rows = np.flatnonzero(change & leave.any(1))
        active[rows, worst_leave[rows]] = False
        rows = np.flatnonzero(change & ~leave.any(1))
        active[rows, worst_enter[rows]] = True
        settled_set = ~change
        extra_new = near(np.where(active, Fn, F))
        moved = np.abs(Fn - F).max(axis=1) > tol * scale
        F = np.where(settled_set[:, None], Fn, F)
        extra = np.where(settled_set[:, None], extra_new, extra)
        done = settled_set & ~moved
        if done.all():
            return F, beta, step
    bad = int(np.flatnonzero(~done)[0])
    raise RuntimeError(f"the contact problem of position {bad} did not settle in {MAX_STEPS} "
                       "steps")
