"""Numba kernel of the quasi-static MUBOCO-PR solver (see ``statics`` for the formulation).

Where the time goes, and why the kernel is shaped as it is (reference case, 12 slots of the
general detection's window, 14 unknowns, about 3 Newton iterations a position):

* each Newton iteration evaluated every slot of the window twice (the Jacobian at the iterate
  and the line search's trial residual), though at most three pairs are near contact: the
  iterations now evaluate only the slots that touched or nearly touched at the previous
  position, and every slot is checked once at the converged state (a slot found touching there
  joins the set and the position is solved again, so the result is the full window's);
* the line search's trial point was assembled again with its Jacobian at the next iteration:
  it is now assembled once, with the Jacobian;
* a slot's joint directions were recomputed with eight trigonometric calls per evaluation:
  the driver's teeth's directions are fixed during a position, the driven teeth's follow from
  one rotation by theta2;
* three small arrays were allocated per slot evaluation and five per assembly; the solve of
  the dense 14 x 14 system went through LAPACK's wrapper: only the unknowns of the slots in
  play are solved for (the others sit at their free angle, which is their exact solution);
* (perf, on a study's batch) numba's reference counting of the array arguments, at every call
  of a function of the kernel, took 16 % of its time, pow with the linear laws' exponent 1
  (computed whichever way the test for it went) 7 %, and the line search factored the
  Newton step's matrix a second time: ``_curve`` and its functions run without reference
  counting (they allocate nothing), the linear laws skip pow, and one LU factorisation
  serves the step and its line search, which made a curve 1.2-1.3x faster with every output the
  same bit for bit.
"""

import math

from numba import njit

from ._deviation import plus_material
from .contact import (
    JA1,
    JA2,
    NONE,
    RB2,
    mirror_back,
    plus_contact_cs,
    slot_angles,
    slot_unknowns,
)
from .layout import KCON, KPHI, M1, NKPHI, ON, PHI0, T0


@njit(cache=True, _nrt=False)
def _factor(A, W, piv, m):
    """LU factors of A's leading m x m block into W by Gaussian elimination with partial
    pivoting, the row exchanges into ``piv``. Returns False if A is singular.

    Factored once, A serves the Newton step and every trial of its line search (``_substitute``:
    the same operations, in the same order, on each right-hand side as elimination alongside)."""
    for i in range(m):
        for j in range(m):
            W[i, j] = A[i, j]
    for k in range(m):
        p = k
        big = abs(W[k, k])
        for i in range(k + 1, m):
            if abs(W[i, k]) > big:
                big, p = abs(W[i, k]), i
        if big == 0.0:
            return False
        piv[k] = p
        if p != k:
            for j in range(m):
                W[k, j], W[p, j] = W[p, j], W[k, j]
        for i in range(k + 1, m):
            f = W[i, k] / W[k, k]
            W[i, k] = f  # the multiplier, below the diagonal (later exchanges carry it along)
            if f != 0.0:
                for j in range(k + 1, m):
                    W[i, j] -= f * W[k, j]
    return True


@njit(cache=True, _nrt=False)
def _substitute(W, piv, b, out, m):
    """out = A^-1 b from ``_factor``'s W and piv."""
    for i in range(m):
        out[i] = b[i]
    for k in range(m):
        p = piv[k]
        if p != k:
            out[k], out[p] = out[p], out[k]
    for k in range(m):
        for i in range(k + 1, m):
            f = W[i, k]
            if f != 0.0:
                out[i] -= f * out[k]
    for k in range(m - 1, -1, -1):
        t = out[k]
        for j in range(k + 1, m):
            t -= W[k, j] * out[j]
        out[k] = t / W[k, k]


# rows of the per-position table ``pos``: driver teeth's centre-line angles and joint directions
# (by tooth), the driven teeth's centre-line angles at theta2 = 0 and joint directions (by slot)
G1, U1C, U1S, G2R, U2C, U2S = range(6)


@njit(cache=True, _nrt=False)
def _driven_joints(geo, kmin, nk, pos):
    for s in range(2 * nk):
        g = slot_angles(geo, s, 0.0, kmin)[1]
        pos[G2R, s], pos[U2C, s], pos[U2S, s] = g, math.cos(g + geo[JA2]), math.sin(g + geo[JA2])


@njit(cache=True, _nrt=False)
def _driver_joints(geo, th1, kmin, nk, pos):
    for i in range(nk):
        g = slot_angles(geo, 2 * i, th1, kmin)[0]
        pos[G1, i], pos[U1C, i], pos[U1S, i] = g, math.cos(g + geo[JA1]), math.sin(g + geo[JA1])


@njit(cache=True, _nrt=False)
def _slot(geo, s, x, nk, pos, ct, st, grad, hess, info, idx, mods, kmin, ncyc, th1):
    """Penetration of slot s (see ``contact.slot_contact``) from the position's table ``pos``
    and theta2's cosine and sine, with the flanks' plus material (``mods``) at the contact
    (one function: a call per slot evaluation more cost a quarter of the kernel's time)."""
    i = s // 2
    slot_unknowns(s, nk, idx)
    phi1, phi2 = x[idx[0]], x[idx[1]]
    u2c = ct * pos[U2C, s] - st * pos[U2S, s]
    u2s = st * pos[U2C, s] + ct * pos[U2S, s]
    gp1, gp2 = pos[G1, i] + phi1, x[0] + pos[G2R, s] + phi2
    c1, s1, c2, s2 = math.cos(phi1), math.sin(phi1), math.cos(phi2), math.sin(phi2)
    if s % 2 == 0:
        delta = plus_contact_cs(geo, pos[U1C, i], pos[U1S, i], c1, s1, gp1, u2c, u2s, c2, s2,
                                gp2, grad, hess, info)
    else:
        # back flanks: the "+" flanks of the mirror image (every sine and angle negated)
        delta = plus_contact_cs(geo, pos[U1C, i], -pos[U1S, i], c1, -s1, -gp1, u2c, -u2s, c2,
                                -s2, -gp2, grad, hess, info)
        mirror_back(grad, info)
    if mods[ON] != 0.0 and info[0] != NONE:
        delta += plus_material(mods, geo, s, kmin, ncyc, th1, x[0], info)
    return delta


@njit(cache=True)
def solve_curve(theta1s, cycles, win, geo, law, torque, kmin, nk, te_guess, xtol, maxit,
                phi_init, mods, ncyc, curve, slots, iters, Xo, vecs, mats, ints, flags, sl, pts,
                pos, grad, hess, info, idx):
    """``_curve``, for callers from Python (and ``aot``'s export, compiled with numba's
    reference counting): ``_curve`` and every function it calls run without it, as they
    allocate nothing; the counting of its array arguments, at each call of those functions,
    was a sixth of the kernel's time."""
    _curve(theta1s, cycles, win, geo, law, torque, kmin, nk, te_guess, xtol, maxit, phi_init,
           mods, ncyc, curve, slots, iters, Xo, vecs, mats, ints, flags, sl, pts, pos, grad,
           hess, info, idx)


@njit(cache=True, _nrt=False)
def _curve(theta1s, cycles, win, geo, law, torque, kmin, nk, te_guess, xtol, maxit, phi_init,
           mods, ncyc, curve, slots, iters, Xo, vecs, mats, ints, flags, sl, pts, pos, grad,
           hess, info, idx):
    """Quasi-static equilibrium at each pinion angle in ``theta1s`` (cycle ratios ``cycles``),
    with continuation.

    x = [theta2, phi of pinion teeth kmin..kmax, phi of gear teeth -kmax..1-kmin]; slot 2i is
    the drive pair (k, -k), slot 2i + 1 the back pair (k, 1 - k), k = kmin + i. The general
    detection: a slot takes part at a position if c + k lies in [win[0], win[1]] (drive) or
    [win[2], win[3]] (back), c the cycle ratio.

    ``mods`` (``_deviation.flank_vector``) adds the flanks' modifications and deviations;
    ``ncyc`` is the mesh cycle the positions belong to (it numbers the teeth, see
    ``_deviation.plus_material``).

    The outputs go to te (mm) and theta2 (``curve``'s rows), F (N), delta (mm) and kinds per
    slot (``slots``' rows), the Newton iterations (negative where a position failed to
    converge) and the converged states x. The rest is workspace (``statics.workspace``
    allocates it all: allocating here compiled a specialisation of numpy's allocators for each
    shape and type, a quarter of the kernel's compile time, 19.0 s against 13.7-14.4 s here).
    """
    npos = theta1s.shape[0]
    nslot = 2 * nk
    n = 1 + nk + nk + 1
    rb1, rb2 = geo[0], geo[1]
    kphi, nkp, t0, phi0, kc, m1 = law[KPHI], law[NKPHI], law[T0], law[PHI0], law[KCON], law[M1]
    free = phi0 + math.copysign((abs(t0) / kphi) ** (1.0 / nkp), t0)
    te, th2 = curve[0], curve[1]
    Fo, Do, Ko = slots[0], slots[1], slots[2]
    x, xt, r, dx, db, dbar = vecs[0], vecs[1], vecs[2], vecs[3], vecs[4], vecs[5]
    J, W = mats[0], mats[1]
    # index in the reduced system (or -1), and back; the LU factors' row exchanges
    loc, glo, piv = ints[0], ints[1], ints[2]
    near, cand = flags[0], flags[1]
    dl, kinds = sl[0], sl[1]  # slot penetrations at the last solved state, and contact kinds
    for i in range(n):
        x[i] = phi_init[i - 1] if i > 0 else 0.0
    for s in range(nslot):
        dl[s] = 1.0  # all in play at first
    _driven_joints(geo, kmin, nk, pos)
    # residual tolerance: relative to the load, but no tighter than round-off allows
    ftol = max(1e-8 * max(abs(torque), 1e3), 1e-14 * (kc * rb2 * rb2 + kphi))
    current_te = te_guess
    for p in range(npos):
        th1 = theta1s[p]
        _driver_joints(geo, th1, kmin, nk, pos)
        if p >= 2 and iters[p - 1] > 0 and iters[p - 2] > 0 and theta1s[p - 1] != theta1s[p - 2]:
            # linear predictor from the two previous positions
            w = (th1 - theta1s[p - 1]) / (theta1s[p - 1] - theta1s[p - 2])
            for i in range(n):
                x[i] = Xo[p - 1, i] + w * (Xo[p - 1, i] - Xo[p - 2, i])
        else:
            x[0] = (current_te - rb1 * th1) / rb2
        guard = 0.5 * abs(current_te) + 1e-3
        for s in range(nslot):
            u = cycles[p] + kmin + s // 2
            near[s] = win[2] <= u <= win[3] if s % 2 == 1 else win[0] <= u <= win[1]
            cand[s] = near[s] and dl[s] > -guard
        ok = False
        it = 0
        while it < maxit:
            m = _reduce(cand, nk, loc, glo, idx)
            for i in range(1, n):
                if loc[i] < 0:
                    x[i] = free
            active = _assemble(x, geo, law, torque, nk, cand, loc, glo, m, free, pos, r, J,
                               dl, kinds, pts, grad, hess, info, idx, mods, kmin, ncyc, th1)
            if active == 0 and torque != 0.0:
                _sweep(x, geo, nk, pos, near, cand, dl, kinds, pts, grad, hess, info, idx, mods,
                       kmin, ncyc, th1)
                it += 1
                if not _close_gap(x, geo, torque, kc, nslot, dl, kinds, near, cand, guard):
                    break
                continue
            converged = active == 0  # no torque and nothing touching: the rigid position
            lost = False
            while it < maxit and not converged:
                it += 1
                for a in range(m):
                    db[a] = -r[a]
                if not _factor(J, W, piv, m):
                    # singular where the last step left no pair touching (a stiff contact's
                    # step can land on the separation itself): close the gap again
                    lost = active == 0 and torque != 0.0
                    break
                _substitute(W, piv, db, dx, m)
                step = 0.0
                r0 = 0.0
                nrm = 0.0
                for a in range(m):
                    step = max(step, abs(dx[a]) * rb2)
                    r0 += r[a] * r[a]
                    nrm += dx[a] * dx[a]
                if math.sqrt(r0) <= ftol and step <= xtol:
                    # the last correction is below the tolerance; applied, it leaves the state
                    # accurate to its square
                    for a in range(m):
                        x[glo[a]] += dx[a]
                    _assemble(x, geo, law, torque, nk, cand, loc, glo, m, free, pos, r, J, dl,
                              kinds, pts, grad, hess, info, idx, mods, kmin, ncyc, th1)
                    converged = True
                    break
                # damped Newton with Deuflhard's natural monotonicity test: the simplified
                # Newton correction J^-1 r(x + lam dx) must shrink. It is affine invariant, so
                # very stiff contact (a large residual after a good step) does not stall it.
                # The trial point is assembled with its Jacobian: accepted, it is the next
                # iterate's.
                nrm = math.sqrt(nrm)
                lam = 1.0
                for i in range(n):
                    xt[i] = x[i]
                for _ls in range(30):
                    for a in range(m):
                        xt[glo[a]] = x[glo[a]] + lam * dx[a]
                    active = _assemble(xt, geo, law, torque, nk, cand, loc, glo, m, free, pos,
                                       r, J, dl, kinds, pts, grad, hess, info, idx, mods, kmin,
                                       ncyc, th1)
                    for a in range(m):
                        db[a] = -r[a]
                    _substitute(W, piv, db, dbar, m)  # with J at x, not at the trial point
                    nbar = 0.0
                    for a in range(m):
                        nbar += dbar[a] * dbar[a]
                    if math.sqrt(nbar) <= (1.0 - 0.25 * lam) * nrm or lam < 1e-4:
                        break
                    lam *= 0.5
                for a in range(m):
                    x[glo[a]] = xt[glo[a]]
            if lost:
                continue
            if not converged:
                break
            # the rest of the general detection's slots at the converged state: one that
            # touches joins the set, and the position is solved again
            _sweep(x, geo, nk, pos, near, cand, dl, kinds, pts, grad, hess, info, idx, mods, kmin,
                   ncyc, th1)
            ok = True
            for s in range(nslot):
                if not cand[s] and kinds[s] != NONE and dl[s] >= 0.0:
                    cand[s] = True
                    ok = False
            if ok:
                break
        if not ok:  # the outputs at the state reached, for the message
            for s in range(nslot):
                cand[s] = False
            _sweep(x, geo, nk, pos, near, cand, dl, kinds, pts, grad, hess, info, idx, mods, kmin,
                   ncyc, th1)
        for s in range(nslot):
            Do[p, s] = dl[s]
            Ko[p, s] = kinds[s] + (10 if s % 2 == 1 else 0)
            Fo[p, s] = 0.0
            if kinds[s] != NONE and dl[s] >= 0.0:
                Fo[p, s] = kc * dl[s] if m1 == 1.0 else kc * dl[s] ** m1
        te[p] = rb1 * th1 + rb2 * x[0]
        th2[p] = x[0]
        for i in range(n):
            Xo[p, i] = x[i]
        current_te = te[p]
        iters[p] = it if ok else -max(it, 1)


@njit(cache=True, _nrt=False)
def _reduce(cand, nk, loc, glo, idx):
    """Unknowns of the reduced system: theta2 and the teeth of the slots in ``cand``; ``loc``
    maps x's indices to the reduced ones (-1: not in it), ``glo`` back. Returns their number."""
    n = loc.shape[0]
    for i in range(n):
        loc[i] = -1
    loc[0] = 0
    for s in range(cand.shape[0]):
        if cand[s]:
            slot_unknowns(s, nk, idx)
            loc[idx[0]] = 0
            loc[idx[1]] = 0
    m = 0
    for i in range(n):
        if loc[i] >= 0:
            loc[i] = m
            glo[m] = i
            m += 1
    return m


@njit(cache=True, _nrt=False)
def _assemble(x, geo, law, torque, nk, cand, loc, glo, m, free, pos, r, J, dl, kinds, pts, grad,
              hess, info, idx, mods, kmin, ncyc, th1):
    """Residual r = dPi/dx (N mm) and Jacobian over the reduced unknowns (``loc``, ``glo``) and
    the slots in ``cand``, whose penetrations, kinds and contact points go to ``dl``, ``kinds``,
    ``pts``. Returns the number of those slots in contact."""
    kphi, nkp, t0, phi0, kc, m1 = law[KPHI], law[NKPHI], law[T0], law[PHI0], law[KCON], law[M1]
    for a in range(m):
        r[a] = 0.0
        for b in range(m):
            J[a, b] = 0.0
    r[0] = -torque
    ct, st = math.cos(x[0]), math.sin(x[0])
    active = 0
    loaded = 0  # bit mask over the reduced unknowns
    for s in range(cand.shape[0]):
        if not cand[s]:
            continue
        delta = _slot(geo, s, x, nk, pos, ct, st, grad, hess, info, idx, mods, kmin, ncyc, th1)
        dl[s], kinds[s], pts[s, 0], pts[s, 1] = delta, info[0], info[1], info[2]
        if info[0] == NONE or delta < 0.0:
            continue
        active += 1
        # the linear laws' forces without pow (delta ** 1.0 is delta): written as one branch
        # for the two, LLVM no longer computes the pow whichever way the test goes
        if m1 == 1.0:
            f, kf = kc * delta, kc
        else:
            f, kf = kc * delta**m1, kc * m1 * delta ** (m1 - 1.0)
        l0, l1, l2 = loc[idx[0]], loc[idx[1]], loc[idx[2]]
        loaded |= (1 << l0) | (1 << l1)
        for a in range(3):
            la = l0 if a == 0 else (l1 if a == 1 else l2)
            r[la] += f * grad[a]
            for b in range(3):
                lb = l0 if b == 0 else (l1 if b == 1 else l2)
                J[la, lb] += kf * grad[a] * grad[b] + f * hess[a, b]
    # torsion springs; unloaded teeth sit at their free angle
    for a in range(1, m):
        xa = x[glo[a]]
        if loaded & (1 << a):
            dphi = xa - phi0
            if nkp == 1.0:  # copysign(|dphi|, dphi) is dphi
                r[a] += kphi * dphi - t0
                J[a, a] += kphi
            else:
                r[a] += kphi * math.copysign(abs(dphi) ** nkp, dphi) - t0
                J[a, a] += kphi * nkp * max(abs(dphi), 1e-12) ** (nkp - 1.0)
        else:
            r[a] = (xa - free) * kphi
            J[a, a] = kphi
    return active


@njit(cache=True, _nrt=False)
def _sweep(x, geo, nk, pos, near, skip, dl, kinds, pts, grad, hess, info, idx, mods, kmin, ncyc,
           th1):
    """The slots of the window near the path of contact (``near``) and not in ``skip`` at
    state x: penetrations, kinds and contact points. The others cannot touch."""
    ct, st = math.cos(x[0]), math.sin(x[0])
    for s in range(2 * nk):
        if skip[s]:
            continue
        if not near[s]:
            dl[s], kinds[s], pts[s, 0], pts[s, 1] = -1e30, NONE, 0.0, 0.0
            continue
        dl[s] = _slot(geo, s, x, nk, pos, ct, st, grad, hess, info, idx, mods, kmin, ncyc, th1)
        kinds[s] = info[0]
        pts[s, 0], pts[s, 1] = info[1], info[2]


@njit(cache=True, _nrt=False)
def _close_gap(x, geo, torque, kc, nslot, dl, kinds, near, cand, guard):
    """No pair touches: turn the gear until the flanks on the loaded side touch (``dl`` and
    ``kinds`` from a sweep at x); those flanks join the slots in play."""
    best = -1e30
    for s in range(nslot):
        back = s % 2 == 1
        if (torque >= 0.0) == (not back) and kinds[s] != NONE and dl[s] > best:
            best = dl[s]
    if best <= -1e29:
        return False
    for s in range(nslot):
        back = s % 2 == 1
        if near[s] and (torque >= 0.0) == (not back) and kinds[s] != NONE and dl[s] > best - guard:
            cand[s] = True
    small = abs(torque) / (geo[RB2] * kc) + 1e-9
    step = (-best + small) / geo[RB2]
    x[0] += step if torque >= 0.0 else -step
    return True
