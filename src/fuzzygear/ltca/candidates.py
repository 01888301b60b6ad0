"""Where the teeth can touch at each mesh position, with the gears rigid (mm, rad).

For every tooth pair of the window (the driver's tooth k and the driven gear's tooth -k on their
drive flanks, or 1 - k on their back flanks) the candidate contact is, as in MUBOCO-PR's contact
detection with every tooth rigid (``model.contact``): the two involutes on their common normal
(the line of action) while both are on their flanks, else the tip corner of the one that has run
off its tip on the other's flank, at the distance from the involute along its normal. Closed
forms, vectorised over positions and pairs. The separation adds the flanks' modifications and
deviations as MUBOCO-PR does (``model._deviation``): both profiles at the contact's roll
lengths, the teeth's pitch positions (drive flank +, back flank -) and both centres'
eccentricities projected on the force direction. Back flanks are the drive flanks of the
mirror image (y -> -y, every angle negated).
"""

from dataclasses import dataclass

import numpy as np

FLANK, TIP1, TIP2 = 1, 2, 3  # flank on flank, the driver's tip corner, the driven one's


@dataclass(frozen=True)
class Candidates:
    """Arrays (positions, slots); slot 2i is pair kmin + i's drive flanks, 2i + 1 its back
    flanks. ``kind`` 0 where the flanks cannot touch. ``gap``: separation at the rigid position
    (mm, negative: overlap); ``arm``: its decrease per radian of the driven gear's lag (mm/rad);
    ``roll1``, ``roll2``: the contact's roll lengths on each flank (mm; a corner's is its tip's);
    ``force``: the force direction on the driven gear (positions, slots, 2), world; ``corner``:
    the force on the corner, in its own flank's tooth frame (positions, slots, 2); ``edge``:
    the involute arc length from the contact's point on each flank (at a corner, where the
    involute continued past its tip meets the common normal) to that flank's tip corner, mm,
    negative past it (positions, slots, 2); ``shift``: where along the flanks' common tangent
    their separation is least, mm from the line of action (``_slope_closure``)."""

    kind: np.ndarray
    gap: np.ndarray
    arm: np.ndarray
    roll1: np.ndarray
    roll2: np.ndarray
    force: np.ndarray
    corner: np.ndarray
    edge: np.ndarray
    shift: np.ndarray


def _wrap(x):
    return (x + np.pi) % (2.0 * np.pi) - np.pi


def _tangent(ex, ey, rb):
    """Tangent from E to the circle of radius rb at the origin on the side E = rb e(beta) + l
    e_perp(beta): (beta, l, cos beta, sin beta); l = 0 where E is inside."""
    e2 = ex * ex + ey * ey
    ell = np.sqrt(np.maximum(e2 - rb * rb, 0.0))
    cb, sb = (ex * rb + ey * ell) / e2, (ey * rb - ex * ell) / e2
    return np.arctan2(sb, cb), ell, cb, sb


def _corner(cx, cy, rb, b, ta):
    beta = b - ta
    return (cx + rb * (np.cos(beta) - ta * np.sin(beta)),
            cy + rb * (np.sin(beta) + ta * np.cos(beta)))


def _rotate(vx, vy, a):
    c, s = np.cos(a), np.sin(a)
    return np.stack([c * vx - s * vy, s * vx + c * vy], axis=-1)


def plus_contacts(pair, g1, g2):
    """Rigid contact of the driver's "+" flank (tooth centre line at ``g1``) and the driven
    gear's (``g2``): (kind, penetration (mm), arm d penetration / d theta2 (mm), roll1, roll2,
    force on the driven gear (fx, fy), force on the corner in its tooth frame (2,), and each
    flank's arc length to its tip corner (2,), mm)."""
    p, q = pair.pinion, pair.gear
    rb1, rb2, a = p.base_radius, q.base_radius, pair.centre_distance
    b1, b2 = g1 + p.half_base_angle, g2 + q.half_base_angle
    beta1, lt, mx, my = _tangent(a, 0.0, rb1 + rb2)
    t1, t2 = _wrap(b1 - beta1), _wrap(b2 - beta1 - np.pi)
    shape = np.broadcast(g1, g2).shape
    kind, delta, arm = np.zeros(shape, int), np.full(shape, np.nan), np.full(shape, np.nan)
    s1, s2 = np.full(shape, np.nan), np.full(shape, np.nan)
    fx, fy = np.full(shape, -my), np.full(shape, mx)
    corner = np.zeros((*shape, 2))
    flank = (t1 <= p.tip_roll) & (t2 <= q.tip_roll) & (t1 >= p.form_roll) & (t2 >= q.form_roll)
    kind[flank], delta[flank] = FLANK, (rb1 * t1 + rb2 * t2 - lt)[flank]
    arm[flank], s1[flank], s2[flank] = rb2, (rb1 * t1)[flank], (rb2 * t2)[flank]
    # the driver's tip corner on the driven flank
    px, py = _corner(0.0, 0.0, rb1, b1, p.tip_roll)
    beta2, ell, cx, cy = _tangent(px - a, py, rb2)
    t2c = _wrap(b2 - beta2)
    tip1 = (t1 > p.tip_roll) & (t2c >= q.form_roll) & (t2c <= q.tip_roll) & (ell > 0)
    kind[tip1], delta[tip1] = TIP1, (rb2 * t2c - ell)[tip1]
    arm[tip1], s1[tip1], s2[tip1] = rb2, rb1 * p.tip_roll, (rb2 * t2c)[tip1]
    fx[tip1], fy[tip1] = cy[tip1], -cx[tip1]  # along the driven involute's normal
    corner[tip1] = _rotate(-fx, -fy, -g1)[tip1]
    # the driven tip corner on the driver's flank
    qx, qy = _corner(a, 0.0, rb2, b2, q.tip_roll)
    beta1c, ell, cx, cy = _tangent(qx, qy, rb1)
    t1c = _wrap(b1 - beta1c)
    tip2 = ((t2 > q.tip_roll) & (t1 <= p.tip_roll) & (t1c >= p.form_roll)
            & (t1c <= p.tip_roll) & (ell > 0))
    kind[tip2], delta[tip2] = TIP2, (rb1 * t1c - ell)[tip2]
    fx[tip2], fy[tip2] = -cy[tip2], cx[tip2]
    arm[tip2] = (fy * (a - qx) + fx * qy)[tip2]  # the force line's lever about the driven centre
    s1[tip2], s2[tip2] = (rb1 * t1c)[tip2], rb2 * q.tip_roll
    corner[tip2] = _rotate(fx, fy, -g2)[tip2]
    # involute arc rb t^2 / 2 from the common normal's roll t to the tip's
    edge = np.stack([0.5 * rb1 * (p.tip_roll**2 - t1**2), 0.5 * rb2 * (q.tip_roll**2 - t2**2)],
                    axis=-1)
    return kind, delta, arm, s1, s2, fx, fy, corner, edge


def candidates(pair, flanks, theta1, cycle_index, kmin, nk):
    """The ``Candidates`` of the window's ``nk`` pairs from ``kmin`` at the driver angles
    ``theta1`` (rad, one a position, within one mesh cycle) in the mesh cycles
    ``cycle_index`` (which number the teeth), with the flanks ``flanks`` (the driver's and the
    driven gear's ``FlankSpec``, or None)."""
    p, q = pair.pinion, pair.gear
    th1 = np.asarray(theta1, float)[:, None]
    th2 = -th1 * p.base_radius / q.base_radius  # rigid: TE = 0
    k = kmin + np.arange(nk)[None, :]
    g1 = th1 + 2.0 * np.pi * k / p.teeth
    parts = []
    for back in (False, True):
        jg = 1 - k if back else -k
        g2 = th2 + np.pi + pair.gear_phase + 2.0 * np.pi * jg / q.teeth
        s = -1.0 if back else 1.0
        kind, delta, arm, s1, s2, fx, fy, corner, edge = plus_contacts(pair, s * g1, s * g2)
        fy, arm = s * fy, s * arm  # back to the real image
        delta = delta + _plus_material(pair, flanks, s1, s2, fx, fy, th1, th2, cycle_index, k,
                                       jg, back)
        closure, shift = _slope_closure(pair, flanks, kind, s1, s2)
        delta = delta + closure
        parts.append((kind, -delta, arm, s1, s2, np.stack([fx, fy], axis=-1), corner, edge,
                      shift))
    # interleave drive and back: slot 2i, 2i + 1
    out = [np.stack(v, axis=2).reshape(th1.shape[0], 2 * nk, *v[0].shape[2:])
           for v in zip(*parts, strict=True)]
    return Candidates(*out)


def _slope_closure(pair, flanks, kind, s1, s2, samples=81):
    """What the profiles' slopes close of a flank contact's gap, and where, mm: with the plus
    material p(x) of both flanks along their common tangent (x in mm of flank arc; the flanks'
    arcs run opposite ways along it), the flanks' separation x^2 / (2 R) - p(x) + p(0) (R
    their relative radius of curvature, s1 s2 / (s1 + s2)) is least off the line of action,
    where a smooth profile of slope p' puts it at x = p' R, p'^2 R / 2 below: a 6 um tip
    relief's slope moves the reference pair's contacts 25-30 um off the line (the FE's contact
    centroids) and closes 0.02-0.03 um. Found on a grid of ``samples`` points across 3 p' R
    either side, within 0.2 % of p'^2 R / 2 (a relief's start is a kink: there the flank that
    is not relieved keeps the contact on the line). Returns (closure, shift)."""
    closure, shift = np.zeros(s1.shape), np.zeros(s1.shape)
    on = kind == FLANK
    if flanks is None or all(f.perfect for f in flanks) or not on.any():
        return closure, shift
    a, b = s1[on], s2[on]
    radius = a * b / (a + b)
    h = 1e-4
    slope = np.abs(local_profile(pair, flanks, a, b, np.array([-h, h]))).max(axis=1) / h
    x = np.clip(3.0 * slope * radius, 1e-4, 2.0)[:, None] * np.linspace(-1.0, 1.0, samples)
    gap = x * x / (2.0 * radius[:, None]) - local_profile(pair, flanks, a, b, x)
    j = np.argmin(gap, axis=1)
    closure[on] = np.maximum(-gap[np.arange(j.size), j], 0.0)
    shift[on] = x[np.arange(j.size), j]
    return closure, shift


def local_profile(pair, flanks, s1, s2, x):
    """Both flanks' plus material at offsets ``x`` (..., k) along their common tangent from a
    flank contact at roll lengths ``s1``, ``s2`` (...), less its value there, mm."""
    out = 0.0
    for f, g, s, sense in ((flanks[0], pair.pinion, s1, 1.0), (flanks[1], pair.gear, s2, -1.0)):
        arc = 0.5 * s * s / g.base_radius
        roll = np.sqrt(2.0 * g.base_radius * np.maximum(arc[..., None] + sense * x, 0.0))
        out = out + f.profile(roll) - f.profile(s)[..., None]
    return out


def _plus_material(pair, flanks, s1, s2, fx, fy, th1, th2, ncyc, k, jg, back):
    """``model._deviation.plus_material``, vectorised: mm, where the flanks can touch."""
    if flanks is None or all(f.perfect for f in flanks):
        return 0.0
    f1, f2 = flanks
    z1, z2 = pair.pinion.teeth, pair.gear.teeth
    n = np.asarray(ncyc, int)[:, None]
    ok = np.isfinite(s1)
    out = np.zeros(s1.shape)
    out[ok] = f1.profile(s1[ok]) + f2.profile(s2[ok])
    pitch1 = np.asarray(f1.pitch) if len(f1.pitch) else np.zeros(z1)
    pitch2 = np.asarray(f2.pitch) if len(f2.pitch) else np.zeros(z2)
    pitch = pitch1[(n - k) % z1] + pitch2[(jg + n) % z2]
    out += -pitch if back else pitch
    if f1.runout or f2.runout:
        a1 = th1 + 2.0 * np.pi * n / z1 - f1.runout_phase
        a2 = th2 - 2.0 * np.pi * n / z2 + np.pi + pair.gear_phase + f2.runout_phase
        out += f1.runout * (np.cos(a1) * fx + np.sin(a1) * fy)
        out -= f2.runout * (np.cos(a2) * fx + np.sin(a2) * fy)
    return out
