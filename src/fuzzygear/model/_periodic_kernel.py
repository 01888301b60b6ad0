"""Numba kernel of one mesh cycle of the dynamic MUBOCO-PR model at constant speed, with the
derivative of its end state with respect to its start (the monodromy), for ``periodic``.

The equations are ``dynamics``'s, M q'' = Q(q, q', t), with the driver (or, with body
compliance, its hub) turning at the constant speed om from th1_0 and the resisting torque on
the driven gear (its hub) constant. They are integrated by the trapezoidal rule (Newmark's
average acceleration, gamma = 1/2, beta = 1/4: implicit, A-stable, second order, no numerical
damping of the mesh modes) on a fixed step, each step's implicit equations solved by Newton's
method on the step's velocities with the kernel's stiffness and damping matrices:

    (M + h/2 C1 + h^2/4 K1) dv = -(M (v1 - v0) - h/2 (Q0 + Q1)),   q1 = q0 + h/2 (v0 + v1).

Differentiating the step gives the monodromy's recursion (dq, dv: columns of the state's
derivative with respect to the cycle's start state):

    (M + h/2 C1 + h^2/4 K1) dv1 = M dv0 - h/2 (K0 dq0 + C0 dv0) - h/2 K1 (dq0 + h/2 dv0),
    dq1 = dq0 + h/2 (dv0 + dv1).
"""

import numpy as np
from numba import njit

from ._dynamic_kernel import forces


@njit(cache=True)
def accelerations(q, v, t, om, th1_0, geo, law, kmin, nk, mods, body, torque, want, Q, K, C,
                  F, kinds, dl):
    """Q (and K = -dQ/dq, C = -dQ/dv if ``want``) at time t, load torque included;
    ``body`` = (k driver, k driven, c driver, c driven) of the body springs and their
    structural damping (N mm/rad, N mm s/rad), all 0 for rigid bodies (then the driver is
    prescribed itself). Returns the total contact force, N."""
    n = q.shape[0]
    th1h = th1_0 + om * t
    if body[0] > 0.0:
        i1, ih = n - 2, n - 1
        forces(q, v, q[i1], v[i1], geo, law, kmin, nk, want, Q, K, C, F, kinds, dl, mods, i1)
        k1, k2, c1, c2 = body[0], body[1], body[2], body[3]
        Q[i1] += k1 * (th1h - q[i1]) + c1 * (om - v[i1])
        Q[0] -= k2 * (q[0] - q[ih]) + c2 * (v[0] - v[ih])
        Q[ih] += k2 * (q[0] - q[ih]) + c2 * (v[0] - v[ih]) + torque
        if want:
            K[i1, i1] += k1
            K[0, 0] += k2
            K[ih, ih] += k2
            K[0, ih] -= k2
            K[ih, 0] -= k2
            C[i1, i1] += c1
            C[0, 0] += c2
            C[ih, ih] += c2
            C[0, ih] -= c2
            C[ih, 0] -= c2
    else:
        forces(q, v, th1h, om, geo, law, kmin, nk, want, Q, K, C, F, kinds, dl, mods, -1)
        Q[0] += torque
    total = 0.0
    for s in range(F.shape[0]):
        total += F[s]
    return total


@njit(cache=True)
def _lu(A, piv):
    """LU factorisation of A in place, partial pivoting (``piv`` the row order)."""
    n = A.shape[0]
    for i in range(n):
        piv[i] = i
    for k in range(n):
        p = k
        big = abs(A[k, k])
        for i in range(k + 1, n):
            if abs(A[i, k]) > big:
                big, p = abs(A[i, k]), i
        if p != k:
            for j in range(n):
                A[k, j], A[p, j] = A[p, j], A[k, j]
            piv[k], piv[p] = piv[p], piv[k]
        d = A[k, k]
        for i in range(k + 1, n):
            f = A[i, k] / d
            A[i, k] = f
            for j in range(k + 1, n):
                A[i, j] -= f * A[k, j]


@njit(cache=True)
def _lu_solve(LU, piv, B, X):
    """X = A^-1 B for the columns of B (n, m), A's factors from ``_lu``."""
    n, m = B.shape
    for c in range(m):
        for i in range(n):
            s = B[piv[i], c]
            for j in range(i):
                s -= LU[i, j] * X[j, c]
            X[i, c] = s
        for i in range(n - 1, -1, -1):
            s = X[i, c]
            for j in range(i + 1, n):
                s -= LU[i, j] * X[j, c]
            X[i, c] = s / LU[i, i]


@njit(cache=True)
def cycle(y0, om, th1_0, period, steps, M, geo, law, kmin, nk, mods, body, torque, rb,
          monodromy, Phi, te, ftot, tol, max_iter, accept):
    """Integrate y = [q, v] from y0 over ``period`` (s) in ``steps`` steps; returns
    (y at the end, 0 or the first step whose Newton iteration did not converge + 1). ``te``
    (steps + 1) receives the transmission error rb[0] theta1 + rb[1] theta2 (theta2 the
    driven hub's: q[n-1] with body compliance, else q[0]), mm, and ``ftot`` the total
    contact force, N, at each step's end (and start); with ``monodromy``, ``Phi`` (2n, 2n)
    the derivative of the end state with respect to y0."""
    n = M.shape[0]
    h = period / steps
    q0, v0 = y0[:n].copy(), y0[n:].copy()
    Q0, K0, C0 = np.zeros(n), np.zeros((n, n)), np.zeros((n, n))
    Q1, K1, C1 = np.zeros(n), np.zeros((n, n)), np.zeros((n, n))
    F, kinds, dl = np.zeros(2 * nk), np.zeros(2 * nk), np.zeros(2 * nk)
    hub = n - 1 if body[0] > 0.0 else 0
    ftot[0] = accelerations(q0, v0, 0.0, om, th1_0, geo, law, kmin, nk, mods, body, torque,
                            True, Q0, K0, C0, F, kinds, dl)
    te[0] = rb[0] * th1_0 + rb[1] * q0[hub]
    if monodromy:
        for i in range(2 * n):
            for j in range(2 * n):
                Phi[i, j] = 1.0 if i == j else 0.0
    S, piv = np.empty((n, n)), np.zeros(n, np.int64)
    rhs, sol = np.empty((n, 1)), np.empty((n, 1))
    dv1, B = np.empty((n, 2 * n)), np.empty((n, 2 * n))
    A1, A2 = np.empty((n, n)), np.empty((n, n))
    Minv = np.linalg.inv(M)
    a0, a1 = Minv @ Q0, np.zeros(n)
    a0 = np.ascontiguousarray(a0)
    q1, v1 = np.empty(n), np.empty(n)
    failed = 0
    hh = 0.5 * h
    for k in range(steps):
        t1 = (k + 1) * h
        for i in range(n):  # predictor: the step's end speed from the last accelerations
            v1[i] = v0[i] + h * (1.5 * a0[i] - 0.5 * a1[i]) if k else v0[i] + h * a0[i]
        ok = False
        for _ in range(max_iter):
            for i in range(n):
                q1[i] = q0[i] + hh * (v0[i] + v1[i])
            ftot[k + 1] = accelerations(q1, v1, t1, om, th1_0, geo, law, kmin, nk, mods, body,
                                        torque, True, Q1, K1, C1, F, kinds, dl)
            for i in range(n):
                r = -hh * (Q0[i] + Q1[i])
                for j in range(n):
                    r += M[i, j] * (v1[j] - v0[j])
                    S[i, j] = M[i, j] + hh * C1[i, j] + hh * h * 0.5 * K1[i, j]
                rhs[i, 0] = -r
            _lu(S, piv)
            _lu_solve(S, piv, rhs, sol)
            big = 0.0
            for i in range(n):
                big = max(big, abs(hh * sol[i, 0]))
            if big <= tol:
                ok = True
                break
            for i in range(n):
                v1[i] += sol[i, 0]
            if big <= accept:
                # Newton converges quadratically: after an update this small the state is
                # converged far below ``tol``, and its forces follow to first order from the
                # tangent just built (K = -dQ/dq, C = -dQ/dv) at the cost of no evaluation
                for i in range(n):
                    d = 0.0
                    for j in range(n):
                        d += K1[i, j] * hh * sol[j, 0] + C1[i, j] * sol[j, 0]
                    Q1[i] -= d
                ok = True
                break
        if not ok and failed == 0:
            failed = k + 1
        for i in range(n):
            q1[i] = q0[i] + hh * (v0[i] + v1[i])
        if monodromy:
            # B = M dv0 - h/2 (K0 dq0 + C0 dv0) - h/2 K1 (dq0 + h/2 dv0)
            #   = (M - h/2 C0 - h^2/4 K1) dv0 - h/2 (K0 + K1) dq0, S's factors reused
            for i in range(n):
                for j in range(n):
                    A1[i, j] = M[i, j] - hh * C0[i, j] - hh * hh * K1[i, j]
                    A2[i, j] = hh * (K0[i, j] + K1[i, j])
            for i in range(n):
                for c in range(2 * n):
                    B[i, c] = 0.0
                for j in range(n):
                    a1j, a2j = A1[i, j], A2[i, j]
                    if a1j != 0.0 or a2j != 0.0:  # a tooth couples to few others
                        for c in range(2 * n):
                            B[i, c] += a1j * Phi[n + j, c] - a2j * Phi[j, c]
            _lu_solve(S, piv, B, dv1)
            for i in range(n):
                for c in range(2 * n):
                    Phi[i, c] += hh * (Phi[n + i, c] + dv1[i, c])
                    Phi[n + i, c] = dv1[i, c]
        te[k + 1] = rb[0] * (th1_0 + om * t1) + rb[1] * q1[hub]
        for i in range(n):
            a1[i] = a0[i]
        for i in range(n):
            d = 0.0
            for j in range(n):
                d += Minv[i, j] * Q1[j]
            a0[i] = d
        q0[:], v0[:] = q1, v1
        Q0[:], K0[:, :], C0[:, :] = Q1, K1, C1
    out = np.empty(2 * n)
    out[:n], out[n:] = q0, v0
    return out, failed
