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
    arms, mm; torque : N mm; near : callable, forces (P, m) -> secant compliance (P, m) of each
    contact's near field, whose displacement is force times it.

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
    scale = abs(torque) / max(np.abs(arm[cand]).max(initial=0.0), 1e-9) + 1e-12  # N
    nominal = np.full((P, m), scale)  # where a contact's near field is taken before it carries
    # start: the candidates the lag closes before the first one alone would carry the torque
    # (rigid, they close at a lag of gap / arm; the first one's own compliance sets how far
    # past it the lag goes)
    sense = np.sign(torque) if torque else 1.0
    reach = np.where(cand & (sense * arm > 0), g0 / np.where(arm == 0, 1.0, sense * arm), np.inf)
    first = np.argmin(reach, axis=1)
    rows = np.arange(P)
    own = near(nominal)[rows, first]
    alone = (C[rows, first, first] + own) * abs(torque) / arm[rows, first] ** 2
    active = reach <= reach[rows, first][:, None] + alone[:, None]
    F = np.zeros((P, m))
    done = np.zeros(P, bool)
    eye = np.eye(m, dtype=bool)
    gap_tol = tol * np.abs(g0).max(initial=1e-3) + 1e-12
    for step in range(1, MAX_STEPS + 1):
        # Newton on the near field: its displacement F chi(F) linearised about the forces
        at = np.where(F > 0, F, nominal)
        chi = near(at)
        tangent = chi + (near(at * (1.0 + 1e-4)) - chi) * 1e4
        both = active[:, :, None] & active[:, None, :]
        K = np.zeros((P, m + 1, m + 1))
        K[:, :m, :m] = np.where(both, C + tangent[:, :, None] * eye, eye)
        K[:, :m, m] = np.where(active, -arm, 0.0)
        K[:, m, :m] = np.where(active, arm, 0.0)
        rhs = np.where(active, -g0 - F * (chi - tangent), 0.0)
        rhs = np.concatenate([rhs, np.full((P, 1), float(torque))], 1)
        x = np.linalg.solve(K, rhs[..., None])[..., 0]
        Fn, beta = np.where(active, x[:, :m], 0.0), x[:, m]
        r = (g0 + np.einsum("pij,pj->pi", C, Fn) + near(np.where(Fn > 0, Fn, nominal)) * Fn
             - arm * beta[:, None])
        leave = active & (Fn < -tol * scale)
        enter = cand & ~active & (r < -gap_tol)
        change = ~done & (leave.any(1) | enter.any(1))
        worst_leave = np.argmin(np.where(leave, Fn, np.inf), axis=1)
        worst_enter = np.argmin(np.where(enter, r, np.inf), axis=1)
        out = np.flatnonzero(change & leave.any(1))
        active[out, worst_leave[out]] = False
        join = np.flatnonzero(change & ~leave.any(1))
        active[join, worst_enter[join]] = True
        moved = np.abs(Fn - F).max(axis=1) > tol * scale
        F = np.where(change[:, None], F, np.maximum(Fn, 0.0))
        done = ~change & ~moved
        if done.all():
            return F, beta, step
    bad = int(np.flatnonzero(~done)[0])
    raise RuntimeError(f"the contact problem of position {bad} did not settle in {MAX_STEPS} "
                       "steps")
