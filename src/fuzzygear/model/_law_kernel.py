"""Numba kernel of the mesh-law dynamics (``meshdynamics``): the tabulated mesh force F(c, delta)
and its stiffness at one point, and one mesh cycle of the reduced equation

    m_e delta'' + c_m delta' + F(c(t), delta) = F_load,   c(t) = t / T,

integrated by the trapezoidal rule on a fixed step (Newmark's average acceleration, as
``_periodic_kernel``'s: implicit, A-stable, no numerical damping), with the derivative of the
end state with respect to the start (the monodromy). Units: mm, N, s, t.

The law's evaluation is ``analysis.meshlaw.MeshLaw.force``'s for one point: at cycle ratio c
the knots of the two neighbouring positions are mixed linearly (periodic in c), the flank's
cubic Hermite through them (end slopes held in [0, 3 secants]; an interval marked as a kink is
the two end tangents, met where they cross), straight past its ends, 0 between the two
flanks' onsets.
"""

import numpy as np
from numba import njit

EDGE = 1e-9  # of an interval: tangents crossing closer to its end than this are the cubic's


@njit(cache=True)
def _hermite(x, y, k, kink, q):
    """(F, dF/dq) of the monotone cubic Hermite through (x, y) with slopes k at q; ``kink``
    (K - 1): the intervals drawn as their two end tangents."""
    n = x.shape[0]
    if q < x[0]:
        return y[0] + k[0] * (q - x[0]), k[0]
    if q > x[n - 1]:
        return y[n - 1] + k[n - 1] * (q - x[n - 1]), k[n - 1]
    i = 0
    while i < n - 2 and q >= x[i + 1]:
        i += 1
    x0, x1, y0, y1 = x[i], x[i + 1], y[i], y[i + 1]
    h = x1 - x0
    m = (y1 - y0) / h
    d0, d1 = min(max(k[i], 0.0), 3.0 * m), min(max(k[i + 1], 0.0), 3.0 * m)
    if kink[i] and d0 != d1:
        cross = (y1 - y0 + d0 * x0 - d1 * x1) / (d0 - d1)
        if x0 + EDGE * h < cross < x1 - EDGE * h:  # not at an end, where rounding decides
            if q < cross:
                return y0 + d0 * (q - x0), d0
            return y1 + d1 * (q - x1), d1
    t = (q - x0) / h
    f = ((2 * t**3 - 3 * t**2 + 1) * y0 + (t**3 - 2 * t**2 + t) * h * d0
         + (-2 * t**3 + 3 * t**2) * y1 + (t**3 - t**2) * h * d1)
    df = (6 * t**2 - 6 * t) * (y0 - y1) / h + (3 * t**2 - 4 * t + 1) * d0 + (3 * t**2 - 2 * t) * d1
    return f, df


@njit(cache=True)
def cell(c, grid):
    """(i0, i1, w) of cycle ratio ``c`` (periodic) on ``grid`` (P,), ascending in [0, 1):
    the positions either side of it and its fraction of the way from the first."""
    P = grid.shape[0]
    u = c - np.floor(c)
    lo, hi = 0, P  # the first index whose ratio exceeds u, by bisection
    while lo < hi:
        mid = (lo + hi) // 2
        if grid[mid] <= u:
            lo = mid + 1
        else:
            hi = mid
    i1, i0 = lo, lo - 1
    c0 = grid[i0] if i0 >= 0 else grid[P - 1] - 1.0
    c1 = grid[i1] if i1 < P else grid[0] + 1.0
    return i0 % P, i1 % P, (u - c0) / (c1 - c0)


@njit(cache=True)
def law_force(c, q, X, Y, D, kink, onset, has, grid):
    """(F N, dF/ddelta N/mm) of the tabulated law at cycle ratio ``c`` and deflection ``q``
    (mm). X (2, P, K) the knots' deflections (mm, ascending; coast flank 0, drive 1), Y (2, K)
    their forces (N), D (2, P, K) their slopes (N/mm), kink (2, P, K - 1), onset (P, 2) the
    flanks' onsets (mm), ``has`` (2,) whether the table has the flank (NaN on one it has not),
    ``grid`` (P,) the positions' cycle ratios."""
    K = X.shape[2]
    i0, i1, w = cell(c, grid)
    coast0 = (1 - w) * onset[i0, 0] + w * onset[i1, 0]
    drive0 = (1 - w) * onset[i0, 1] + w * onset[i1, 1]
    if q > drive0:
        s = 1
    elif q < coast0:
        s = 0
    else:
        return 0.0, 0.0
    if not has[s]:
        return np.nan, np.nan
    x, k = np.empty(K), np.empty(K)
    kk = np.zeros(K - 1, np.bool_)
    for j in range(K):
        x[j] = (1 - w) * X[s, i0, j] + w * X[s, i1, j]
        k[j] = (1 - w) * D[s, i0, j] + w * D[s, i1, j]
    for j in range(K - 1):
        kk[j] = (w < 1 and kink[s, i0, j]) or (w > 0 and kink[s, i1, j])
    return _hermite(x, Y[s], k, kk, q)


@njit(cache=True)
def law_cycle(y0, period, steps, mass, damping, load, X, Y, D, kink, onset, has, grid,
              monodromy, Phi, te, ftot, tol, max_iter):
    """Integrate (delta, delta') from y0 (mm, mm/s) over one mesh cycle of ``period`` s in
    ``steps`` steps; returns (the end state, 0 or the first step whose Newton iteration did not
    converge + 1). ``te`` (steps + 1) receives delta (mm) and ``ftot`` the mesh force (N) at
    each step's start and end; with ``monodromy`` ``Phi`` (2, 2) the end state's derivative
    with respect to y0. ``mass`` m_e (t), ``damping`` c_m (N s/mm), ``load`` F_load (N)."""
    h = period / steps
    hh = 0.5 * h
    q0, v0 = y0[0], y0[1]
    f0, k0 = law_force(0.0, q0, X, Y, D, kink, onset, has, grid)
    Q0 = load - f0 - damping * v0
    te[0], ftot[0] = q0, f0
    p00, p01, p10, p11 = 1.0, 0.0, 0.0, 1.0  # rows dq, dv; columns d/dq0, d/dv0
    a0, a1 = Q0 / mass, 0.0
    failed = 0
    for n in range(steps):
        c1 = (n + 1) / steps
        v1 = v0 + h * (1.5 * a0 - 0.5 * a1) if n else v0 + h * a0
        ok = False
        q1, f1, k1, S = q0, f0, k0, mass
        for _ in range(max_iter):
            q1 = q0 + hh * (v0 + v1)
            f1, k1 = law_force(c1, q1, X, Y, D, kink, onset, has, grid)
            Q1 = load - f1 - damping * v1
            S = mass + hh * damping + hh * hh * k1
            dv = -(mass * (v1 - v0) - hh * (Q0 + Q1)) / S
            v1 += dv
            if abs(hh * dv) <= tol or not np.isfinite(dv):
                ok = np.isfinite(dv)
                break
        q1 = q0 + hh * (v0 + v1)
        f1, k1 = law_force(c1, q1, X, Y, D, kink, onset, has, grid)
        Q1 = load - f1 - damping * v1
        if not ok and failed == 0:
            failed = n + 1
        if monodromy:
            S = mass + hh * damping + hh * hh * k1
            # S dv1 = m dv0 - h/2 (k0 dq0 + c dv0) - h/2 k1 (dq0 + h/2 dv0), per column
            b0 = mass * p10 - hh * (k0 * p00 + damping * p10 + k1 * (p00 + hh * p10))
            b1 = mass * p11 - hh * (k0 * p01 + damping * p11 + k1 * (p01 + hh * p11))
            n10, n11 = b0 / S, b1 / S
            p00, p01 = p00 + hh * (p10 + n10), p01 + hh * (p11 + n11)
            p10, p11 = n10, n11
        te[n + 1], ftot[n + 1] = q1, f1
        a1, a0 = a0, Q1 / mass
        q0, v0, Q0, k0, f0 = q1, v1, Q1, k1, f1
    if monodromy:
        Phi[0, 0], Phi[0, 1], Phi[1, 0], Phi[1, 1] = p00, p01, p10, p11
    out = np.empty(2)
    out[0], out[1] = q0, v0
    return out, failed
