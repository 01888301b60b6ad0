"""Numba kernel of the dynamic MUBOCO-PR model (see ``dynamics`` for the formulation)."""

import numpy as np
from numba import njit

from ._deviation import plus_material
from .contact import slot_contact
from .layout import CCON, CPHI, KCON, KPHI, M1, M2, M3, NCPHI, NINFO, NKPHI, NONE, ON, PHI0, T0


@njit(cache=True)
def _sp(x, n):
    return np.sign(x) * np.abs(x) ** n


@njit(cache=True)
def forces(q, v, th1, om1, geo, law, kmin, nk, want_jac, Q, K, C, F, kinds, dl, mods, i1=-1):
    """Generalised forces Q(q, v) (N mm) on q = [theta2, phi_pinion..., phi_gear..., (theta1)]
    and, if ``want_jac``, K = -dQ/dq and C = -dQ/dv (the damping's dependence on q is left out
    of K).

    ``i1 >= 0``: the driver's rim angle is the unknown q[i1] (body compliance; ``th1``, ``om1``
    are then q[i1], v[i1]) and receives the contacts' moments; its stiffness terms are
    Gauss-Newton (the contact curvature in theta1 is left out: Radau only needs an approximate
    Jacobian). Unknowns past the teeth carry no tooth spring. ``mods``: the flanks' deviations
    (``_deviation``), added to each penetration; the window's teeth are numbered from the
    dynamic run's start (its mesh cycle 0).

    Returns the potential energy of the springs and contacts (N mm).
    """
    n = q.shape[0]
    nsys = 2 * nk + 2
    na = 4 if i1 >= 0 else 3
    kphi, nkp, t0, phi0, kc, m1 = law[KPHI], law[NKPHI], law[T0], law[PHI0], law[KCON], law[M1]
    cphi, ncp, cc, m2, m3 = law[CPHI], law[NCPHI], law[CCON], law[M2], law[M3]
    for i in range(n):
        Q[i] = 0.0
        if want_jac:
            for j in range(n):
                K[i, j] = 0.0
                C[i, j] = 0.0
    grad = np.zeros(4)
    hess = np.zeros((3, 3))
    info = np.zeros(NINFO)
    idx = np.zeros(3, dtype=np.int64)
    ix = np.zeros(4, dtype=np.int64)
    ix[3] = max(i1, 0)
    energy = 0.0
    for s in range(2 * nk):
        delta = slot_contact(geo, s, q, th1, kmin, nk, grad, hess, info, idx)
        if mods[ON] != 0.0 and info[0] != NONE:
            delta += plus_material(mods, geo, s, kmin, 0, th1, q[0], info)
        kinds[s] = info[0] + (10 if s % 2 == 1 else 0)
        dl[s] = delta
        F[s] = 0.0
        if info[0] == NONE or delta <= 0.0:
            continue
        ddot = grad[3] * om1
        for a in range(3):
            ddot += grad[a] * v[idx[a]]
            ix[a] = idx[a]
        fk = kc * delta**m1
        fd = cc * _sp(ddot, m2) * delta**m3
        f = fk + fd
        if f <= 0.0:  # the damping term may not pull the teeth together
            continue
        F[s] = f
        energy += kc * delta ** (m1 + 1.0) / (m1 + 1.0)
        kf = kc * m1 * delta ** (m1 - 1.0) + (cc * _sp(ddot, m2) * m3 * delta ** (m3 - 1.0)
                                             if m3 != 0.0 else 0.0)
        cf = cc * m2 * max(abs(ddot), 1e-12) ** (m2 - 1.0) * delta**m3 if m2 != 1.0 else (
            cc * delta**m3)
        for a in range(na):
            Q[ix[a]] -= f * grad[a]
            if want_jac:
                for b in range(na):
                    h = f * hess[a, b] if a < 3 and b < 3 else 0.0
                    K[ix[a], ix[b]] += kf * grad[a] * grad[b] + h
                    C[ix[a], ix[b]] += cf * grad[a] * grad[b]
    for i in range(1, nsys):
        d = q[i] - phi0
        Q[i] += -kphi * _sp(d, nkp) - cphi * _sp(v[i], ncp) + t0
        energy += kphi * np.abs(d) ** (nkp + 1.0) / (nkp + 1.0) - t0 * d
        if want_jac:
            K[i, i] += kphi if nkp == 1.0 else kphi * nkp * max(abs(d), 1e-12) ** (nkp - 1.0)
            C[i, i] += cphi if ncp == 1.0 else cphi * ncp * max(abs(v[i]), 1e-12) ** (ncp - 1.0)
    return energy
