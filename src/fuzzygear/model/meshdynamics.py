"""Dynamics of a gear pair on a tabulated mesh law F(c, delta) (issue 32): the reduced model
along the line of action in place of MUBOCO-PR's pseudo-rigid teeth (mm, N, s, rad; mass t).

With the driver turning at the constant speed om (prescribed, as MUBOCO-PR's dynamics has it)
and the constant load torque T on the driven gear, the mesh deflection delta (the transmission
error along the line of action, positive on the drive flank) obeys

    m_e delta'' + c_m delta' + F(c(t), delta) = F_load,   c(t) = c0 + om t / pitch,

with F_load = T / rb2, F the tabulated mesh force (0 across the backlash: the contact's loss;
negative on the back flanks), m_e = J2 / rb2^2 the driven gear's inertia reduced to its base
circle, and c_m the mesh damping (Kahraman & Singh, J. Sound Vib. 142 (1990) 49-75; Kahraman
& Blankenship, J. Appl. Mech. 64 (1997) 217-226: their relative coordinate, whose reduced mass
with a free driver, 1 / (rb1^2 / J1 + rb2^2 / J2), ``reduced_mass`` gives too). c_m follows a
damping ratio of critical on the mean local mesh stiffness at the static state,
c_m = 2 zeta sqrt(k_mean m_e).

The law is periodic in c, so the mesh-cycle map needs no relabelling: one cycle of the
trapezoidal rule (``_law_kernel.law_cycle``) with its exact monodromy. ``LawCycleMap`` is a
``periodic.CycleMap`` on that map, its state [delta / rb2, delta' / rb2] (the driven gear's lag
behind its rigid motion, rad and rad/s: the scales of ``periodic`` and ``continuation`` hold),
so their shooting, Floquet multipliers and continuation through the folds run on it as they
are. This module knows nothing of cases: it takes the law as arrays (``MeshTable``).
"""

from dataclasses import dataclass

import numpy as np

from .periodic import NEWTON_TOL, STEP_ITER, STEPS, CycleMap


@dataclass(frozen=True)
class MeshTable:
    """A tabulated mesh law as the kernel reads it (mm, N), flank 0 the coast's, 1 the drive's.

    Attributes
    ----------
    X : ndarray (2, P, K)
        Each position's knots' deflections, mm, ascending (the flank's onset first on the
        drive flank, last on the coast flank).
    Y : ndarray (2, K)
        The knots' forces, N, ascending (0 at the onset).
    D : ndarray (2, P, K)
        The law's slope dF/ddelta at the knots, N/mm.
    kink : ndarray (2, P, K - 1) of bool
        Intervals drawn as their two end tangents (a pair comes in between their ends).
    onset : ndarray (P, 2)
        Deflection where each flank's contact begins (coast, drive), mm.
    has : ndarray (2,) of bool
        Whether the table has the flank (a flank it has not gives NaN: the step fails).
    grid : ndarray (P,)
        The positions' cycle ratios, ascending in [0, 1) (default j / P).
    base : int
        The table's equally spaced positions, j / base, all among ``grid`` (the others are
        where the contacts change): what the mean stiffness averages (default P).
    """

    X: np.ndarray
    Y: np.ndarray
    D: np.ndarray
    kink: np.ndarray
    onset: np.ndarray
    has: np.ndarray
    grid: np.ndarray = None
    base: int = 0

    def __post_init__(self):
        p = self.X.shape[1]
        if self.grid is None:
            object.__setattr__(self, "grid", np.arange(p) / p)
        if not self.base:
            object.__setattr__(self, "base", p)

    @classmethod
    def from_flanks(cls, coast, drive, onset, grid=None, base=0):
        """From each flank's (X (P, K) mm, Y (K,) N, D (P, K) N/mm, kink (P, K - 1)) or None,
        and the onsets (P, 2) mm: the flank with fewer knots padded on its straight end (knots
        on the end tangent, as the law goes on past its last load), so that both have K."""
        p = onset.shape[0]
        flanks = [f if f is not None else (np.zeros((p, 2)), np.array([-1.0, 0.0])
                                           if s == 0 else np.array([0.0, 1.0]),
                                           np.ones((p, 2)), np.zeros((p, 1), bool))
                  for s, f in enumerate((coast, drive))]
        k = max(f[1].size for f in flanks)
        flanks = [_pad(*f, k, at_start=s == 0) for s, f in enumerate(flanks)]
        stack = [np.ascontiguousarray(np.stack([f[i] for f in flanks])) for i in range(4)]
        has = np.array([coast is not None, drive is not None])
        return cls(stack[0].astype(float), stack[1].astype(float), stack[2].astype(float),
                   stack[3].astype(np.bool_), np.ascontiguousarray(onset, float), has,
                   None if grid is None else np.ascontiguousarray(grid, float), int(base))

    @property
    def positions(self) -> int:
        return self.X.shape[1]

    def force(self, c, delta):
        """(F N, dF/ddelta N/mm) at cycle ratio ``c`` and deflection ``delta`` (mm), scalars."""
        from ._law_kernel import law_force

        return law_force(float(c), float(delta), self.X, self.Y, self.D, self.kink, self.onset,
                         self.has, self.grid)

    def static_deflection(self, c, load):
        """The deflection (mm) at which the law carries ``load`` (N, not 0) at ``c``."""
        from scipy.optimize import brentq

        from ._law_kernel import cell

        s = 1 if load > 0 else 0
        i0, i1, w = cell(float(c), self.grid)
        near = float((1 - w) * self.onset[i0, s] + w * self.onset[i1, s])
        step = (1.0 if s else -1.0) * float(np.ptp(self.X[s]) + 1e-3)
        far = near + step
        for _ in range(60):  # the straight extension past the table: widen until it holds
            if (self.force(c, far)[0] - load) * (1.0 if s else -1.0) > 0:
                break
            far += step
            step *= 2.0
        return brentq(lambda d: self.force(c, d)[0] - load, min(near, far), max(near, far),
                      xtol=1e-15, rtol=1e-14)

    def mean_stiffness(self, load):
        """The mean over the table's equally spaced positions of the local stiffness
        dF/ddelta (N/mm) at the static state carrying ``load`` (N)."""
        c = np.arange(self.base) / self.base
        return float(np.mean([self.force(x, self.static_deflection(x, load))[1] for x in c]))


def _pad(X, Y, D, kink, k, at_start):
    """A flank's knots extended to ``k`` on its straight end (the coast's lowest force, the
    drive's highest), each new knot on the end tangent one force step further."""
    extra = k - Y.size
    if extra <= 0:
        return X, Y, D, kink
    j = 0 if at_start else -1
    step = abs(Y[j] - Y[j + 1 if at_start else -2]) or 1.0
    sign = -1.0 if at_start else 1.0
    y = Y[j] + sign * step * np.arange(1, extra + 1)
    x = X[:, [j]] + (y[None, :] - Y[j]) / D[:, [j]]
    d = np.repeat(D[:, [j]], extra, axis=1)
    no = np.zeros((X.shape[0], extra), bool)
    if at_start:
        return (np.hstack([x[:, ::-1], X]), np.r_[y[::-1], Y], np.hstack([d, D]),
                np.hstack([no, kink]))
    return np.hstack([X, x]), np.r_[Y, y], np.hstack([D, d]), np.hstack([kink, no])


def reduced_mass(j_driven, rb_driven, j_driver=None, rb_driver=None) -> float:
    """m_e (t) of the relative coordinate along the line of action: J2 / rb2^2 with the
    driver's speed prescribed (``j_driver`` None, MUBOCO-PR's boundary condition), else
    1 / (rb1^2 / J1 + rb2^2 / J2). Inertias t mm^2, radii mm."""
    inv = rb_driven**2 / j_driven
    if j_driver is not None:
        inv += rb_driver**2 / j_driver
    return 1.0 / inv


def mesh_damping(table: MeshTable, mass, load, ratio) -> float:
    """c_m = 2 ratio sqrt(k_mean m_e), N s/mm: ``ratio`` of critical on the mean local mesh
    stiffness at the static state (``MeshTable.mean_stiffness``)."""
    return 2.0 * ratio * np.sqrt(table.mean_stiffness(load) * mass)


class LawCycleMap(CycleMap):
    """The mesh-cycle map of the mesh-law model (module docstring): ``table`` the law, ``mass``
    m_e (t), ``damping`` c_m (N s/mm), ``load`` F_load (N), ``rb`` the driven gear's base radius
    (mm, the state's unit), ``z1`` the driver's teeth (one mesh cycle a pitch 2 pi / z1)."""

    def __init__(self, table: MeshTable, mass, damping, load, rb, z1, steps=STEPS):
        if not mass > 0 or not damping >= 0 or not load != 0:
            raise ValueError("mass > 0, damping >= 0 and a load != 0 are needed")
        self.table, self.mass, self.damping, self.load = table, float(mass), float(damping), \
            float(load)
        self.r, self.z1, self.steps, self.n = float(rb), int(z1), int(steps), 1
        self.pitch = 2.0 * np.pi / self.z1
        self.rb = np.array([np.nan, self.r])

    @property
    def static_force(self) -> float:
        return abs(self.load)

    @property
    def natural_frequency(self) -> float:
        """sqrt(k_mean / m_e), rad/s: the linear mesh resonance."""
        return float(np.sqrt(self.table.mean_stiffness(self.load) / self.mass))

    @property
    def highest_frequency(self) -> float:
        """The one mode's: ``natural_frequency``, rad/s."""
        return self.natural_frequency

    @property
    def damping_ratio(self) -> float:
        """c_m / (2 sqrt(k_mean m_e)): the mesh mode's ratio of critical."""
        return self.damping / (2.0 * np.sqrt(self.table.mean_stiffness(self.load) * self.mass))

    def run(self, y0, speed, monodromy=False):
        """(end state, te mm, force N, the monodromy or None, failed step or 0) of one cycle."""
        from ._law_kernel import law_cycle

        t = self.table
        te, ft = np.zeros(self.steps + 1), np.zeros(self.steps + 1)
        Phi = np.zeros((2, 2))
        y = np.asarray(y0, float) * self.r
        end, failed = law_cycle(y, self.pitch / speed, self.steps, self.mass, self.damping,
                                self.load, t.X, t.Y, t.D, t.kink, t.onset, t.has, t.grid,
                                monodromy,
                                Phi, te, ft, NEWTON_TOL * self.r, STEP_ITER)
        return end / self.r, te, ft, (Phi if monodromy else None), failed

    def static_start(self, speed):
        """The quasi-static state at c = 0 moving at ``speed``: delta carrying the load, and its
        rate om / pitch ddelta/dc (by a central difference)."""
        t, dc = self.table, 1e-4
        d0 = t.static_deflection(0.0, self.load)
        rate = (t.static_deflection(dc, self.load) - t.static_deflection(-dc, self.load)) / (2 * dc)
        return np.array([d0, rate * speed / self.pitch]) / self.r


__all__ = ["LawCycleMap", "MeshTable", "mesh_damping", "reduced_mass"]
