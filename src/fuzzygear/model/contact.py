"""Detailed contact detection between two pseudo-rigid teeth, in closed form (mm, rad).

A tooth turned rigidly about its joint J by phi keeps an exact involute flank: the involute of its
base circle carried by the same motion (centre C' = J + R(phi)(O - J), base angle + phi). Hence:

* flank on flank: the two carried base circles' internal common tangent is the common normal;
  the penetration is ``delta = L1 + L2 - Lt``, the unwound arc lengths of the two involutes to
  the tangent minus the tangent length;
* tip corner on flank: the tangent from the corner P to the mate's base circle is the mate
  involute's normal through P; ``delta = L - l``, the unwound arc length to that tangent minus
  the distance from the tangent point to P.

Both are of the form ``delta = sum(rb * b') + h(X)`` with X a 2-vector (centre-to-centre, or
corner-to-centre), ``grad h = -N`` (the contact normal) and ``hess h = -M M^T / Lambda``
(M the unit radius to the tangent point, Lambda the tangent length), which gives exact gradients
and Hessians with respect to (phi1, phi2, theta2) for a consistent Newton Jacobian.

The functions work in a frame where the flanks in question are the teeth's "+" flanks; back
("-") flanks are evaluated in the mirror image (y -> -y, all angles negated).
"""

import math

from numba import njit

from .layout import (  # noqa: F401  (NGEO, NINFO: for the callers of this module)
    EPS2,
    FLANK,
    JA1,
    JA2,
    NGEO,
    NINFO,
    NONE,
    PSI1,
    PSI2,
    RB1,
    RB2,
    RJ1,
    RJ2,
    TA1,
    TA2,
    TF1,
    TF2,
    TIP1,
    TIP2,
    Z1,
    Z2,
    A,
)


@njit(cache=True, inline="always", _nrt=False)
def _wrap(x):
    if -math.pi <= x < math.pi:  # the usual case, exact
        return x
    return (x + math.pi) % (2.0 * math.pi) - math.pi


@njit(cache=True, inline="always", _nrt=False)
def _zcross(vx, vy):
    """z x v."""
    return -vy, vx


@njit(cache=True, inline="always", _nrt=False)
def _corner(cx, cy, rb, b, ta):
    """Tip corner of the "+" flank of a tooth whose carried base circle is (cx, cy, rb)."""
    beta = b - ta
    return (
        cx + rb * (math.cos(beta) - ta * math.sin(beta)),
        cy + rb * (math.sin(beta) + ta * math.cos(beta)),
    )


@njit(cache=True, inline="always", _nrt=False)
def _tangent_from(ex, ey, rb):
    """Tangent from a point E (relative to a circle's centre) to the circle of radius rb, on the
    side for which E = rb e(beta) + l e_perp(beta), l > 0. Returns (beta, l, cos beta,
    sin beta), or l < 0 inside."""
    e2 = ex * ex + ey * ey
    if e2 <= rb * rb:
        return 0.0, -1.0, 1.0, 0.0
    ell = math.sqrt(e2 - rb * rb)
    # e(beta) is E / |E| turned back by the tangent's angle, whose cosine is rb / |E|
    cb, sb = (ex * rb + ey * ell) / e2, (ey * rb - ex * ell) / e2
    return math.atan2(sb, cb), ell, cb, sb


@njit(cache=True, _nrt=False)
def plus_contact(geo, g1, ja1, phi1, th2, g2r, ja2, phi2, grad, hess, info):
    """Penetration of a pinion tooth's "+" flank and a gear tooth's "+" flank.

    Parameters
    ----------
    geo : ndarray (NGEO,)
        Geometry vector (see module constants).
    g1 : float
        Pinion tooth centre-line angle (world, pinion body angle included), rad.
    ja1, ja2 : float
        Joint angular offsets from the centre line, rad.
    phi1, phi2 : float
        Tooth rotations about their joints, rad.
    th2 : float
        Gear body angle theta2, rad.
    g2r : float
        Gear tooth centre-line angle at theta2 = 0, rad.
    grad, hess : ndarray (4,), (3, 3)
        Output: derivatives of delta with respect to (phi1, phi2, theta2, theta1) and the
        second derivatives with respect to the first three (theta1 is prescribed).
    info : ndarray (NINFO,)
        Output: kind, contact point x, y, force direction on the gear x, y, and the contact's
        roll lengths on the pinion's and the gear's flank (mm; a tip corner's is its tip's).

    Returns
    -------
    float
        Penetration delta, mm (negative: gap); -1e30 if the flanks cannot touch.
    """
    a2 = th2 + g2r + ja2
    u1 = g1 + ja1
    return plus_contact_cs(
        geo, math.cos(u1), math.sin(u1), math.cos(phi1), math.sin(phi1), g1 + phi1,
        math.cos(a2), math.sin(a2), math.cos(phi2), math.sin(phi2), th2 + g2r + phi2, grad, hess,
        info,
    )


@njit(cache=True, _nrt=False)
def plus_contact_cs(geo, u1c, u1s, cp1, sp1, gp1, u2c, u2s, cp2, sp2, gp2, grad, hess, info):
    """``plus_contact`` from the cosines and sines of its angles, so that a caller that knows
    them (the static kernel: the joints' directions are fixed during a position's iterations)
    does not recompute them.

    ``u1`` and ``u2`` are the joints' directions (angles g1 + ja1 and th2 + g2r + ja2), ``cp``,
    ``sp`` the teeth's rotations' cosines and sines, ``gp1 = g1 + phi1`` and
    ``gp2 = th2 + g2r + phi2`` (the flanks' base angles less the half base angles).
    """
    rb1, rb2, a = geo[RB1], geo[RB2], geo[A]
    info[0] = NONE
    grad[3] = 0.0
    for i in range(3):
        grad[i] = 0.0
        for j in range(3):
            hess[i, j] = 0.0
    # joint positions and carried base circles
    j1x, j1y = geo[RJ1] * u1c, geo[RJ1] * u1s
    c1x, c1y = j1x - cp1 * j1x + sp1 * j1y, j1y - sp1 * j1x - cp1 * j1y
    j2x, j2y = a + geo[RJ2] * u2c, geo[RJ2] * u2s
    dx, dy = a - j2x, -j2y
    c2x, c2y = j2x + cp2 * dx - sp2 * dy, j2y + sp2 * dx + cp2 * dy
    b1 = gp1 + geo[PSI1]
    b2 = gp2 + geo[PSI2]
    # flank on flank along the internal common tangent
    beta1, lt, mx, my = _tangent_from(c2x - c1x, c2y - c1y, rb1 + rb2)
    if lt <= 0.0:
        return -1e30
    t1 = _wrap(b1 - beta1)
    t2 = _wrap(b2 - beta1 - math.pi)
    if t1 < 0.0 or t2 < 0.0:
        return -1e30
    # dX/dq rows (q = phi1, phi2, theta2) as (d0, d1, d2) and the non-zero second derivatives
    # e00 = d2X/dphi1^2, e11 = d2X/dphi2^2 = e12 = d2X/dphi2 dtheta2, e22 = d2X/dtheta2^2
    if t1 <= geo[TA1] and t2 <= geo[TA2]:
        if t1 < geo[TF1] or t2 < geo[TF2]:
            return -1e30
        delta = rb1 * t1 + rb2 * t2 - lt
        nx, ny = -my, mx  # common normal u, pinion -> gear
        lam = lt
        rx, ry = c1x - j1x, c1y - j1y
        d0x, d0y = ry, -rx  # -(z x r)
        e00x, e00y = rx, ry
        rx, ry = c2x - j2x, c2y - j2y
        d1x, d1y = _zcross(rx, ry)
        e11x, e11y = -rx, -ry
        rx, ry = c2x - a, c2y
        d2x, d2y = _zcross(rx, ry)
        e22x, e22y = -rx, -ry
        db0, db1 = rb1, rb2
        # theta1 turns the pinion tooth about O1: dX/dtheta1 = -(z x C1')
        g1x, g1y = c1y, -c1x
        d1b = rb1
        l1 = rb1 * t1
        px = c1x + rb1 * mx + 0.5 * (l1 + lt - rb2 * t2) * nx
        py = c1y + rb1 * my + 0.5 * (l1 + lt - rb2 * t2) * ny
        fx, fy = nx, ny
        kind = FLANK
        s1, s2 = l1, rb2 * t2
    elif t1 > geo[TA1]:
        # the pinion's tip corner on the gear's flank
        px, py = _corner(c1x, c1y, rb1, b1, geo[TA1])
        beta2, ell, mx, my = _tangent_from(px - c2x, py - c2y, rb2)
        if ell <= 0.0:
            return -1e30
        t2c = _wrap(b2 - beta2)
        if t2c < geo[TF2] or t2c > geo[TA2]:
            return -1e30
        delta = rb2 * t2c - ell
        nx, ny = -my, mx
        lam = ell
        rx, ry = px - j1x, py - j1y
        d0x, d0y = _zcross(rx, ry)
        e00x, e00y = -rx, -ry
        rx, ry = c2x - j2x, c2y - j2y
        d1x, d1y = ry, -rx
        e11x, e11y = rx, ry
        rx, ry = c2x - a, c2y
        d2x, d2y = ry, -rx
        e22x, e22y = rx, ry
        db0, db1 = 0.0, rb2
        g1x, g1y = _zcross(px, py)  # dE/dtheta1 = z x P1
        d1b = 0.0
        fx, fy = -nx, -ny
        kind = TIP1
        s1, s2 = rb1 * geo[TA1], rb2 * t2c
    else:
        # the gear's tip corner on the pinion's flank
        px, py = _corner(c2x, c2y, rb2, b2, geo[TA2])
        beta1c, ell, mx, my = _tangent_from(px - c1x, py - c1y, rb1)
        if ell <= 0.0:
            return -1e30
        t1c = _wrap(b1 - beta1c)
        if t1c < geo[TF1] or t1c > geo[TA1]:
            return -1e30
        delta = rb1 * t1c - ell
        nx, ny = -my, mx
        lam = ell
        rx, ry = c1x - j1x, c1y - j1y
        d0x, d0y = ry, -rx
        e00x, e00y = rx, ry
        rx, ry = px - j2x, py - j2y
        d1x, d1y = _zcross(rx, ry)
        e11x, e11y = -rx, -ry
        rx, ry = px - a, py
        d2x, d2y = _zcross(rx, ry)
        e22x, e22y = -rx, -ry
        db0, db1 = rb1, 0.0
        g1x, g1y = c1y, -c1x  # dE/dtheta1 = -(z x C1')
        d1b = rb1
        fx, fy = nx, ny
        kind = TIP2
        s1, s2 = rb1 * t1c, rb2 * geo[TA2]
    grad[0] = db0 - (nx * d0x + ny * d0y)
    grad[1] = db1 - (nx * d1x + ny * d1y)
    grad[2] = db1 - (nx * d2x + ny * d2y)
    grad[3] = d1b - (nx * g1x + ny * g1y)
    m0 = mx * d0x + my * d0y
    m1 = mx * d1x + my * d1y
    m2 = mx * d2x + my * d2y
    e11 = nx * e11x + ny * e11y
    hess[0, 0] = -m0 * m0 / lam - (nx * e00x + ny * e00y)
    hess[1, 1] = -m1 * m1 / lam - e11
    hess[2, 2] = -m2 * m2 / lam - (nx * e22x + ny * e22y)
    hess[0, 1] = hess[1, 0] = -m0 * m1 / lam
    hess[0, 2] = hess[2, 0] = -m0 * m2 / lam
    hess[1, 2] = hess[2, 1] = -m1 * m2 / lam - e11
    info[0], info[1], info[2], info[3], info[4] = kind, px, py, fx, fy
    info[5], info[6] = s1, s2
    return delta


@njit(cache=True, _nrt=False)
def mirror_back(grad, info):
    """Turn a "+"-flank result of the mirror image into the back flanks' own: the first
    derivatives and the y components of the contact point and force direction change sign."""
    for i in range(4):
        grad[i] = -grad[i]
    info[2] = -info[2]
    info[4] = -info[4]


@njit(cache=True, _nrt=False)
def flank_contact(geo, back, g1, phi1, th2, g2r, phi2, grad, hess, info):
    """``plus_contact`` for the drive ("+", back = False) or back ("-", back = True) flanks.

    Back flanks are the "+" flanks of the mirror image: every angle is negated, and so are the
    first derivatives; the second derivatives and the penetration are unchanged.
    """
    if not back:
        return plus_contact(
            geo, g1, geo[JA1], phi1, th2, g2r, geo[JA2], phi2, grad, hess, info
        )
    delta = plus_contact(
        geo, -g1, -geo[JA1], -phi1, -th2, -g2r, -geo[JA2], -phi2, grad, hess, info
    )
    mirror_back(grad, info)
    return delta


@njit(cache=True, _nrt=False)
def slot_unknowns(slot, nk, idx):
    """Indices in q of (phi1, phi2, theta2) for ``slot`` of a window of ``nk`` driver teeth
    (layout in ``slot_contact``)."""
    i = slot // 2
    idx[0] = 1 + i
    # driven tooth jg = -k (drive) or 1 - k (back), stored at 1 + nk + (jg + kmax)
    idx[1] = 1 + nk + (nk - i if slot % 2 == 1 else nk - 1 - i)
    idx[2] = 0


@njit(cache=True, _nrt=False)
def slot_angles(geo, slot, th1, kmin):
    """Centre-line angles of the slot's driver tooth (at driver angle th1) and driven tooth (at
    theta2 = 0), rad."""
    k = kmin + slot // 2
    jg = 1 - k if slot % 2 == 1 else -k
    return th1 + 2.0 * math.pi * k / geo[Z1], math.pi + geo[EPS2] + 2.0 * math.pi * jg / geo[Z2]


@njit(cache=True, _nrt=False)
def slot_contact(geo, slot, q, th1, kmin, nk, grad, hess, info, idx):
    """Contact of one slot of the general detection's window.

    The window holds the driver's teeth k = kmin..kmin+nk-1; slot 2i is tooth kmin+i's drive
    pair (with the driven tooth -k), slot 2i+1 its back pair (with 1-k). The unknowns are
    q = [theta2, phi of the driver's teeth..., phi of the driven teeth -kmax..1-kmin]; ``idx``
    receives the indices in q of (phi1, phi2, theta2). Returns the penetration.
    """
    slot_unknowns(slot, nk, idx)
    g1, g2r = slot_angles(geo, slot, th1, kmin)
    return flank_contact(geo, slot % 2 == 1, g1, q[idx[0]], q[0], g2r, q[idx[1]], grad, hess,
                         info)
