"""The mesh law of a pair: the force along the line of action as a function of the mesh position
and the mesh deflection, F(c, delta), from the loaded TE over a range of torques on both flanks
(issue 32). Units: mm, N inside; the tables in N and um.

The deflection delta is the transmission error along the line of action measured from where
the rigid drive flanks touch (the LTCA's TE, zero there; MUBOCO-PR's, zero there too: its TE
at zero torque is 0 within 1e-10 um, ``tests/test_meshlaw.py``). A positive torque T on the
driven gear is carried by the drive flanks at delta > 0; a reversed one by the back flanks
across the backlash, at delta < -j_bn (the normal backlash), whose elastic part is
delta + j_bn. Between the two flanks' contacts (-j_bn < delta < 0 for exact involutes)
F = 0: the teeth are apart. F = T / rb2, the force along the line of action equivalent to
the torque on the driven gear.

At each tabulated position c the points (delta, F) of a flank, with the contact's onset at
F = 0, are joined by a monotone cubic (Fritsch-Butland, scipy's ``PchipInterpolator``), whose
derivative is the local mesh stiffness dF/ddelta (N/um). Where the contacts differ between two
neighbouring loads (a pair comes in or loses contact: the stiffness jumps there) the cubic is
cut: each side's points have their own, and between the two loads the law is the tangents at
both ends, met where they cross (8 torques: 0.65 % of the STE off with one cubic across, 0.012
% so, on the small pair). Between positions the deflections and stiffnesses of each load are
interpolated linearly, periodic in c (a convex combination keeps each flank's law monotone).
Past the largest tabulated load the law goes on straight with its end stiffness.
"""

from dataclasses import dataclass, replace

import numpy as np

from ..errors import InputError
from .meshlaw_grid import tabulate

EDGE = 1e-9  # model._law_kernel.EDGE (not imported here: numba)
ONSET = 1e-3  # the contact's onset: the deflection at this fraction of a flank's smallest load


@dataclass(frozen=True)
class MeshLaw:
    """The tabulated mesh law and its interpolation.

    Attributes
    ----------
    cycle_ratio : ndarray (P,)
        Mesh cycle ratios of the table, ascending in [0, 1): the equally spaced j / positions
        and, between them, where the contacts change or the STE curves (``meshlaw_grid``).
    torque : ndarray (T,)
        Torques on the driven gear, N mm, ascending: the coast flank's (negative) first.
    deflection_um : ndarray (P, T)
        Mesh deflection delta along the line of action at each position and torque, um.
    force_N : ndarray (T,)
        Force along the line of action, T / rb2, N.
    stiffness : ndarray (P, T)
        Local mesh stiffness dF/ddelta at the table's points, N/um.
    te_um : ndarray (P, T)
        The solver's loaded transmission error, um.
    pairs : ndarray (P, T)
        Tooth pairs in contact.
    contact_change : ndarray (P, T) of bool
        Where the contacts (which pairs touch, and where: flank, tip corner, back flank)
        differ from those at the next lighter load of the flank (its onset for the lightest):
        a pair comes in or loses contact between them, a kink in the law there.
    onset_um : ndarray (P, 2)
        Deflection where the coast and the drive flank's contact begins (F = 0 between), um;
        the coast's is -j_bn where the table has no coast torques.
    onset_stiffness : ndarray (P, 2)
        The law's slope there, N/um.
    backlash_um : float
        Normal backlash j_bn, um.
    base_radius : float
        The driven gear's base radius rb2, mm.
    case_torque : float
        The case's load.torque, N mm.
    solver : str
        ``"ltca"`` or ``"static"``.
    """

    cycle_ratio: np.ndarray
    torque: np.ndarray
    deflection_um: np.ndarray
    force_N: np.ndarray
    stiffness: np.ndarray
    te_um: np.ndarray
    pairs: np.ndarray
    contact_change: np.ndarray
    onset_um: np.ndarray
    onset_stiffness: np.ndarray
    backlash_um: float
    base_radius: float
    case_torque: float
    solver: str
    positions: int = 0  # the equally spaced positions j / positions among cycle_ratio (0: P)

    def __post_init__(self):
        if not self.positions:
            object.__setattr__(self, "positions", int(self.cycle_ratio.size))

    @property
    def flank(self) -> np.ndarray:
        """``"drive"`` or ``"coast"`` for each torque (T,)."""
        return np.where(self.torque > 0, "drive", "coast")

    def force(self, c, delta_um):
        """The mesh force F (N) at cycle ratios ``c`` (periodic, any real) and deflections
        ``delta_um`` (um), broadcast together: 0 between the flanks' contacts, NaN on a flank
        the table does not have."""
        return self._evaluate(c, delta_um, derivative=False)

    def stiffness_at(self, c, delta_um):
        """The local mesh stiffness dF/ddelta (N/um) at ``c`` and ``delta_um`` (as ``force``):
        0 between the flanks' contacts."""
        return self._evaluate(c, delta_um, derivative=True)

    def deflection(self, c, force_N):
        """The deflection (um) at which the law carries ``force_N`` (N) at ``c``: the inverse
        of ``force`` on its flank (bisection to 1e-12 um); NaN on a flank the table has not."""
        c, f = np.broadcast_arrays(np.asarray(c, float), np.asarray(force_N, float))
        drive = f > 0
        lo = np.where(drive, self._onset(c)[1], self.deflection_um.min() - self.backlash_um)
        hi = np.where(drive, self.deflection_um.max() + self.backlash_um, self._onset(c)[0])
        # the straight extension past the table: widen the bracket until it holds the force
        for _ in range(60):
            short = drive & (self.force(c, hi) < f) | ~drive & (self.force(c, lo) > f)
            if not short.any():
                break
            span = hi - lo
            hi, lo = np.where(short & drive, hi + span, hi), np.where(short & ~drive, lo - span, lo)
        for _ in range(80):
            mid = 0.5 * (lo + hi)
            above = self.force(c, mid) > f
            lo, hi = np.where(above, lo, mid), np.where(above, mid, hi)
            if np.all(hi - lo < 1e-12):
                break
        return np.where(f == 0, np.nan, 0.5 * (lo + hi))

    def table(self):
        """The law as the dynamics read it (``model.meshdynamics.MeshTable``, mm and N): each
        flank's knots (its onset among them), their slopes and kinks, the onsets; the kernel
        evaluates it as ``force`` and ``stiffness_at`` do."""
        from ..model.meshdynamics import MeshTable

        def mm(knots):
            if knots is None:
                return None
            X, Y, D, kink = knots
            return 1e-3 * X, Y, 1e3 * D, kink

        return MeshTable.from_flanks(mm(self._knots(-1)), mm(self._knots(1)),
                                     1e-3 * self.onset_um, self.cycle_ratio, self.positions)

    def _onset(self, c):
        """The coast and drive onsets (um) at ``c``, interpolated like the table."""
        i0, i1, w = self._cell(c)
        o = self.onset_um
        return (1 - w) * o[i0, 0] + w * o[i1, 0], (1 - w) * o[i0, 1] + w * o[i1, 1]

    def _cell(self, c):
        """(i0, i1, w): the positions either side of each of ``c`` (periodic) and its
        fraction of the way from the first (``model._law_kernel.cell``'s, for arrays)."""
        g = self.cycle_ratio
        n = g.size
        u = np.mod(np.asarray(c, float), 1.0)
        i1 = np.searchsorted(g, u, side="right")
        i0 = i1 - 1
        c0 = np.where(i0 >= 0, g[i0 % n], g[-1] - 1.0)
        c1 = np.where(i1 < n, g[i1 % n], g[0] + 1.0)
        return i0 % n, i1 % n, (u - c0) / (c1 - c0)

    def _knots(self, sign):
        """(X (P, K) deflections ascending, Y (K,) forces ascending, D (P, K) their
        stiffnesses, the kinked intervals (P, K - 1)) of one flank, with its onset at F = 0;
        None where the table has none."""
        if not np.any(np.sign(self.torque) == sign):
            return None
        X, Y, kink, cols = _points(self, sign)
        k, k0 = self.stiffness[:, cols], self.onset_stiffness[:, [1 if sign > 0 else 0]]
        return X, Y, np.hstack([k0, k] if sign > 0 else [k, k0]), kink

    def _evaluate(self, c, delta, derivative):
        c, d = np.broadcast_arrays(np.asarray(c, float), np.asarray(delta, float))
        shape = c.shape
        c, d = c.ravel(), d.ravel()
        i0, i1, w = self._cell(c)
        coast0, drive0 = self._onset(c)
        out = np.zeros(c.size)
        for sign, side in ((1, d > drive0), (-1, d < coast0)):
            knots = self._knots(sign)
            if knots is None:
                out[side] = np.nan
                continue
            X, Y, D, kink = knots
            a, b, u = i0[side], i1[side], w[side, None]
            # a kink at either position bounding c: its tangents' form between them
            kinked = (u < 1) & kink[a] | (u > 0) & kink[b]
            out[side] = hermite((1 - u) * X[a] + u * X[b], Y, (1 - u) * D[a] + u * D[b],
                                d[side], derivative, kinked)
        return out.reshape(shape)


def hermite(x, y, k, q, derivative=False, kink=None):
    """The cubic Hermite interpolant through each row of (x (N, K) ascending, y (K,)) with
    slopes k (N, K), at q (N,), or its derivative; each interval's end slopes held in
    [0, 3 times its secant] (Fritsch and Carlson's bound: the cubic stays monotone), straight
    past the ends with the end slopes. An interval marked in ``kink`` (N, K - 1) is the two
    tangents at its ends, met where they cross (a pair that comes in between them stiffens the
    mesh there at once: a cubic across it erred by 1.6 %), where they cross inside it."""
    y = np.broadcast_to(y, x.shape)
    i = np.clip((q[:, None] >= x).sum(axis=1) - 1, 0, x.shape[1] - 2)
    r = np.arange(x.shape[0])
    x0, x1, y0, y1 = x[r, i], x[r, i + 1], y[r, i], y[r, i + 1]
    h = x1 - x0
    m = (y1 - y0) / h
    d0, d1 = np.clip(k[r, i], 0, 3 * m), np.clip(k[r, i + 1], 0, 3 * m)
    t = (q - x0) / h
    if derivative:
        val = (6 * t**2 - 6 * t) * (y0 - y1) / h + (3 * t**2 - 4 * t + 1) * d0 + (
            3 * t**2 - 2 * t) * d1
    else:
        val = ((2 * t**3 - 3 * t**2 + 1) * y0 + (t**3 - 2 * t**2 + t) * h * d0
               + (-2 * t**3 + 3 * t**2) * y1 + (t**3 - t**2) * h * d1)
    if kink is not None:
        with np.errstate(divide="ignore", invalid="ignore"):
            cross = (y1 - y0 + d0 * x0 - d1 * x1) / (d0 - d1)
        # tangents crossing at an end (a slope that is the secant): the cubic, in the kernel too
        two = kink[r, i] & (cross > x0 + EDGE * h) & (cross < x1 - EDGE * h)
        left = q < cross
        if derivative:
            line = np.where(left, d0, d1)
        else:
            line = np.where(left, y0 + d0 * (q - x0), y1 + d1 * (q - x1))
        val = np.where(two, line, val)
    lo, hi = q < x[:, 0], q > x[:, -1]
    line = (lambda j: k[:, j]) if derivative else (lambda j: y[:, j] + k[:, j] * (q - x[:, j]))
    return np.where(lo, line(0), np.where(hi, line(-1), val))


def piecewise_slopes(x, y, change):
    """The slopes at the knots (x, y) (K,) of one position's flank: scipy's
    ``PchipInterpolator`` on each run of knots between the intervals ``change`` (K - 1,) where
    the contacts differ at the two ends (a pair comes in or leaves between them: a kink the
    cubic would otherwise smear over its neighbours), so that each knot's slope is that of
    its own contacts; a knot alone between two such intervals takes the cubic's through it and
    its neighbours."""
    from scipy.interpolate import PchipInterpolator

    k = np.empty(x.size)
    cuts = np.flatnonzero(change) + 1
    for run in np.split(np.arange(x.size), cuts):
        if run.size >= 3:
            k[run] = PchipInterpolator(x[run], y[run]).derivative()(x[run])
        elif run.size == 2:
            k[run] = (y[run[1]] - y[run[0]]) / (x[run[1]] - x[run[0]])
        else:
            j = np.arange(max(run[0] - 1, 0), min(run[0] + 2, x.size))
            k[run] = PchipInterpolator(x[j], y[j]).derivative()(x[run])
    return k


def pchip_slopes(x, y):
    """The slopes at the knots of scipy's ``PchipInterpolator`` through each row of
    (x (N, K) ascending, y (K,)), K >= 3, all rows at once (its ``_find_derivatives``:
    the weighted harmonic mean of the secants inside, its three-point formula at the
    ends)."""
    h = np.diff(x, axis=1)
    m = np.diff(y) / h
    w1, w2 = 2 * h[:, 1:] + h[:, :-1], h[:, 1:] + 2 * h[:, :-1]
    flat = (np.sign(m[:, 1:]) != np.sign(m[:, :-1])) | (m[:, 1:] == 0) | (m[:, :-1] == 0)
    inner = np.where(flat, 0.0, (w1 + w2) / (w1 / m[:, :-1] + w2 / m[:, 1:]))

    def edge(h0, h1, m0, m1):
        d = ((2 * h0 + h1) * m0 - h0 * m1) / (h0 + h1)
        d = np.where(np.sign(d) != np.sign(m0), 0.0, d)
        return np.where((np.sign(m0) != np.sign(m1)) & (np.abs(d) > 3 * np.abs(m0)), 3 * m0, d)

    return np.column_stack([edge(h[:, 0], h[:, 1], m[:, 0], m[:, 1]), inner,
                            edge(h[:, -1], h[:, -2], m[:, -1], m[:, -2])])


def mesh_law(case, torques, positions=64, solver="ltca", option="torques") -> MeshLaw:
    """The mesh law of ``case`` from its loaded TE at ``positions`` points of the mesh cycle at
    each of ``torques`` (N mm, on the driven gear; negative ones on the back flanks), by the
    loaded tooth contact analysis (``solver = "ltca"``) or MUBOCO-PR's quasi-static solver
    (``"static"``).

    Raises
    ------
    InputError
        Naming ``option``: a torque not finite, zero or given twice, fewer than 3 torques on a
        flank, torques that do not hold the case's load.torque between two of them, a
        deflection that does not grow with the load (a stiffness not positive) at a position.
    """
    t = _check_torques(np.asarray(torques, float), float(case.load.torque), option)
    at, model = _solver(case, solver, positions)
    pair = model.mesh_pair
    rb2, jbn = pair.gear.base_radius, 1e3 * pair.normal_backlash
    solves = [at(float(x)) for x in t]
    runs = tabulate(solves, [solve() for solve in solves], jbn)
    grid = runs[0].cycle_ratio
    onsets = {sign: at(sign * ONSET * _smallest(t, sign))(grid) for sign in (-1, 1)
              if np.any(np.sign(t) == sign)}
    c = runs[0].cycle_ratio
    te = np.column_stack([r.ste_um for r in runs])
    onset = np.column_stack([onsets[s].ste_um if s in onsets else np.full(c.size, -jbn)
                             for s in (-1, 1)])
    # each torque's contacts against those of the next lighter load on its flank
    change = np.zeros(te.shape, bool)
    for sign, lightest in onsets.items():
        cols = np.flatnonzero(np.sign(t) == sign)
        order = cols if sign > 0 else cols[::-1]
        before = _contacts(lightest)
        for j in order:
            now = _contacts(runs[j])
            change[:, j] = np.any(now != before, axis=1)
            before = now
    law = MeshLaw(cycle_ratio=c, torque=t, deflection_um=te.copy(), force_N=t / rb2,
                  stiffness=np.zeros_like(te), te_um=te,
                  pairs=np.column_stack([r.pairs_in_contact for r in runs]),
                  contact_change=change, onset_um=onset, onset_stiffness=np.zeros_like(onset),
                  backlash_um=jbn, base_radius=rb2, case_torque=float(case.load.torque),
                  solver=solver, positions=int(positions))
    k, k0 = _table_stiffness(law, option)
    return replace(law, stiffness=k, onset_stiffness=k0)


def _contacts(s):
    """Which pairs touch at each position, and how (flank, tip corner; back flank), (P, 2 nk)."""
    return np.hstack([np.where(s.force > 0, s.kind, 0), (s.back_force > 0).astype(int)])


def _smallest(t, sign):
    on = np.abs(t[np.sign(t) == sign])
    return on.min() if on.size else np.nan


def _solver(case, solver, positions):
    """(at(torque) -> solve(cycle=None) -> SteResult, the model) of ``solver``: ``at`` makes
    the torque's model once (a model's checks cost a solve's time), ``solve`` runs it at the
    cycle ratios ``cycle`` or the equally spaced ``positions``."""
    from ..case.build import build_model

    model = build_model(case)
    if solver == "ltca":
        from ..case.build import ltca_model
        from ..ltca import ltca_ste

        model = ltca_model(case, model)

        def at(x):
            m = replace(model, torque=x)
            return lambda c=None: ltca_ste(m, positions, cycle=c)

        return at, model
    if solver == "static":
        from ..model import static_ste

        xtol, most = case.solver.xtol, case.solver.max_iter

        def at(x):
            m = replace(model, torque=x)
            return lambda c=None: static_ste(m, positions, xtol, most, cycle=c)

        return at, model
    raise InputError("solver", f"must be ltca or static, got {solver!r}")


def _check_torques(t, load, option):
    """The torques sorted, or the refusal naming ``option``."""
    if t.ndim != 1 or not np.isfinite(t).all():
        raise InputError(option, "torques must be finite numbers (N mm)")
    if np.any(t == 0):
        raise InputError(option, "a torque of 0 is not allowed: the law takes each flank's "
                         "unloaded contact itself")
    t = np.sort(t)
    if np.any(np.diff(t) == 0):
        raise InputError(option, f"{t[np.flatnonzero(np.diff(t) == 0)[0]]:g} N mm is given "
                         "twice: the torques must differ")
    for sign, name in ((1, "drive"), (-1, "coast")):
        n = int(np.sum(np.sign(t) == sign))
        if 0 < n < 3 or (n == 0 and np.sign(load) == sign):
            raise InputError(option, f"{n} torques on the {name} flank: give at least 3 (the "
                             "monotone cubic through them needs them)")
    same = np.abs(t[np.sign(t) == np.sign(load)])
    if load == 0 or not same.min() <= abs(load) <= same.max():
        raise InputError(option, f"the table must contain the case's load ({load:g} N mm, "
                         f"load.torque) between two torques; its torques of that sense run "
                         f"from {np.sign(load) * same.min():g} to {np.sign(load) * same.max():g}"
                         " N mm")
    return t


def _points(law, sign):
    """(X (P, K) deflections, Y (K,) forces, both ascending, the kinks (P, K - 1): intervals
    whose ends' contacts differ, the table's columns) of one flank, its onset among them."""
    cols = np.flatnonzero(np.sign(law.torque) == sign)
    x, y, kink = law.deflection_um[:, cols], law.force_N[cols], law.contact_change[:, cols]
    onset = law.onset_um[:, [1 if sign > 0 else 0]]
    if sign > 0:
        return np.hstack([onset, x]), np.concatenate([[0.0], y]), kink, cols
    return np.hstack([x, onset]), np.concatenate([y, [0.0]]), kink, cols


def _table_stiffness(law, option):
    """dF/ddelta (N/um) at the table's points (P, T) and at the onsets (P, 2), by
    ``piecewise_slopes``; refused where a deflection does not grow with the load or a
    stiffness is not positive, naming the position."""
    k, k0 = np.zeros_like(law.deflection_um), np.zeros_like(law.onset_um)
    for sign in (-1, 1):
        if not np.any(np.sign(law.torque) == sign):
            continue
        X, Y, kinks, cols = _points(law, sign)
        with np.errstate(divide="ignore", invalid="ignore"):
            smooth = pchip_slopes(X, Y)  # the rows without a kink, at once
        for p, row in enumerate(X):
            bad = np.flatnonzero(np.diff(row) <= 0)
            if bad.size:
                _refuse(law, p, sign, option, f"its deflection does not grow with the load "
                        f"({row[bad[0]]:.6g} to {row[bad[0] + 1]:.6g} um)")
            slopes = piecewise_slopes(row, Y, kinks[p]) if kinks[p].any() else smooth[p]
            k[p, cols] = slopes[1:] if sign > 0 else slopes[:-1]
            k0[p, 1 if sign > 0 else 0] = slopes[0] if sign > 0 else slopes[-1]
            if not np.all(k[p, cols] > 0):
                j = cols[np.flatnonzero(k[p, cols] <= 0)[0]]
                _refuse(law, p, sign, option, f"its stiffness at {law.torque[j]:g} N mm is "
                        f"{k[p, j]:.6g} N/um, not positive")
    return k, k0


def _refuse(law, p, sign, option, what):
    flank = "drive" if sign > 0 else "coast"
    raise InputError(option, f"the {flank} flank's law at cycle ratio {law.cycle_ratio[p]:.6g} "
                     f"is not monotone: {what}")


def case_stiffness(law: MeshLaw):
    """The local stiffness (N/um) over the cycle at the case's torque, at the table's equally
    spaced positions j / positions, (positions,)."""
    f = law.case_torque / law.base_radius
    c = np.arange(law.positions) / law.positions
    return law.stiffness_at(c, law.deflection(c, f))
