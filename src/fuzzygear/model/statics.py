"""Quasi-static transmission error of MUBOCO-PR over one mesh cycle (mm, N, rad; STE in um).

Formulation
-----------
The driver's angle theta1 is prescribed. Unknowns: the driven gear's angle theta2 and the rotation
phi of every tooth near the mesh about its joint. Equilibrium is the stationarity of the total
potential

    Pi = sum_c V_c(delta_c) + sum_teeth V_s(phi) - T theta2,

with V_c' = k_con delta^m1 (contact, paper Eq 3) and V_s' = k_phi (phi - phi0)^n_kphi - T0
(torsion spring, Eq 2); damping vanishes in statics. It is solved by Newton's method with the
exact Hessian of Pi (exact penetration gradients and curvatures from ``contact``) and a
backtracking line search, by continuation from the previous mesh position.

Transmission error (paper Eq 1): ``TE = theta1 rb1 + theta2 rb2``, angles counter-clockwise from
the position where rigid drive flanks touch, so TE = 0 for rigid teeth and TE > 0 when the
driven gear lags under load. With body compliance (``model.body``) the angles are the hubs':
the rims are where the teeth are, and each body's twist between hub and rim (its torque over
its torsional stiffness, exact in statics) is added; the cycle ratio is the driver rim's.

Mesh cycle ratio c in [0, 1): c = 0 when a tooth pair's drive flanks reach the theoretical start
of contact (the driven gear's tip on the line of action); one cycle is one base pitch.
"""

from dataclasses import dataclass

import numpy as np

from ..errors import ConvergenceError, InputError
from .aot import kernel
from .flank_vector import flank_vector, max_plus_material
from .layout import FLANK, KCON, M1, NINFO, TIP1, TIP2
from .system import MubocoPR, geometry_vector, law_vector

KIND_NAMES = {0: "none", FLANK: "flank", TIP1: "driver tip", TIP2: "driven tip"}


@dataclass(frozen=True)
class SteResult:
    """Quasi-static transmission error over one mesh cycle.

    Attributes
    ----------
    cycle_ratio : ndarray (N,)
        Mesh cycle ratio of each position.
    te : ndarray (N,)
        Transmission error, mm.
    theta1, theta2 : ndarray (N,)
        Driver and driven angles, rad.
    teeth : ndarray (P,)
        Tooth-pair offsets k: pair k is the driver's tooth that reaches the start of contact at
        c = -k (0: the pair entering during this cycle, 1: the one ahead of it, -1: the next).
    force, back_force : ndarray (N, P)
        Normal contact force of each pair on the drive and back flanks, N.
    kind : ndarray (N, P)
        Drive-flank contact kind: 1 flank, 2 driver's tip corner, 3 driven tip corner, 0 none.
    """

    cycle_ratio: np.ndarray
    te: np.ndarray
    theta1: np.ndarray
    theta2: np.ndarray
    teeth: np.ndarray
    force: np.ndarray
    back_force: np.ndarray
    kind: np.ndarray
    penetration: np.ndarray
    iterations: np.ndarray
    torque: float
    state: np.ndarray | None = None  # converged [theta2, phi of the window's teeth] per position
    mesh_cycle: np.ndarray | None = None  # the mesh cycle n of each position (c in [n, n + 1))
    teeth_per_gear: tuple = (0, 0)  # (driver, driven) tooth counts

    def tooth_numbers(self):
        """(driver, driven) tooth numbers (N, P) of each pair's drive-flank contact: pair k at
        mesh cycle n is the driver's tooth (n - k) mod z1 on the driven tooth (n - k) mod z2.
        Teeth are numbered in the order they mesh: tooth n of each gear reaches the start of
        contact, on the other's tooth n, at c = n."""
        n = (np.zeros(self.cycle_ratio.size, int) if self.mesh_cycle is None
             else self.mesh_cycle)[:, None]
        k = self.teeth[None, :]
        z1, z2 = self.teeth_per_gear
        return (n - k) % z1, (n - k) % z2

    @property
    def ste_um(self) -> np.ndarray:
        """Static transmission error, micrometres."""
        return self.te * 1e3

    @property
    def pairs_in_contact(self) -> np.ndarray:
        """Number of tooth pairs carrying load at each position."""
        return (self.force > 0).sum(axis=1) + (self.back_force > 0).sum(axis=1)

    @property
    def load_sharing(self) -> np.ndarray:
        """Share of the total normal force carried by each pair, (N, P)."""
        total = self.force.sum(axis=1, keepdims=True)
        return np.divide(self.force, total, out=np.zeros_like(self.force), where=total > 0)

    def summary(self) -> dict:
        """Mean, peak-to-peak, minimum and maximum STE, micrometres."""
        s = self.ste_um
        return {"mean": float(s.mean()), "peak_to_peak": float(np.ptp(s)),
                "min": float(s.min()), "max": float(s.max())}


def contact_window(model: MubocoPR, margin: float = 0.5) -> np.ndarray:
    """General contact detection: the ranges of u = c + k (c the cycle ratio, k the driver's
    tooth offset from the tooth at the start of contact at c = 0) in which a tooth's drive flank
    ([u0, u1]) or back flank ([u2, u3]) can touch: the theoretical path of contact with
    ``margin`` base pitches on either side."""
    p = model.mesh_pair
    pb, eps = p.base_pitch, p.contact_ratio
    g1 = p.pinion
    mirror = 2.0 * g1.base_radius * (g1.half_base_angle + p.operating_pressure_angle)
    return np.array([
        -margin, eps + margin,
        (mirror - p.start_of_contact - p.end_of_contact) / pb - margin,
        (mirror - 2.0 * p.start_of_contact) / pb + margin,
    ])


def tooth_window(model: MubocoPR, c_min=0.0, c_max=1.0, margin: float = 0.5):
    """The driver's teeth k whose drive or back flank can touch for cycle ratios in
    [c_min, c_max] (see ``contact_window``)."""
    return _teeth(contact_window(model, margin), c_min, c_max)


def _teeth(win, c_min, c_max):
    return int(np.floor(min(win[0], win[2]) - c_max)), int(np.ceil(max(win[1], win[3]) - c_min))


def static_ste(model: MubocoPR, positions: int = 64, xtol: float = 1e-10,
               max_iter: int = 60, cycle=None, cycles: int = 1, progress=None) -> SteResult:
    """Solve the quasi-static equilibrium at ``positions`` equally spaced points of one mesh
    cycle (c = j / positions), or at the cycle ratios ``cycle`` in the order given, and return
    the transmission error. ``cycles`` > 1 repeats them over that many mesh cycles, each with
    its own teeth (their deviations differ), continuing from one cycle into the next; the
    cycle ratios then run from 0 to ``cycles``. ``progress(cycles done)``, if given, is called
    after each mesh cycle.

    Raises
    ------
    ConvergenceError
        Naming the first position whose Newton iteration did not converge.
    """
    cycle = _cycle_ratios(positions, cycle)
    sol = _solve_sets([model], cycle, xtol, max_iter, cycles, progress)
    te, th2, F, D, K, iters, X = (v[0] for v in sol.outputs)
    _check_converged(iters, sol.cycle, sol.theta1, max_iter)
    p = model.mesh_pair
    return SteResult(
        cycle_ratio=sol.cycle, te=te, theta1=sol.theta1, theta2=th2, teeth=sol.teeth,
        force=F[:, 0::2], back_force=F[:, 1::2], kind=K[:, 0::2].astype(int),
        penetration=D[:, 0::2], iterations=iters, torque=float(model.torque), state=X,
        mesh_cycle=sol.mesh_cycle, teeth_per_gear=(p.pinion.teeth, p.gear.teeth),
    )


def static_ste_batch(models, positions: int = 64, xtol: float = 1e-10, max_iter: int = 60,
                     cycles: int = 1) -> np.ndarray:
    """The STE (um) of each of ``models`` at the positions of ``static_ste``, one row a model:
    a study's batch entry point. The set-up of a solve (the window, the flanks, the workspace)
    is done once for the batch and each model is one kernel call into its rows of the outputs,
    so the Python around a run (about a quarter of a reference-case run here) is mostly paid
    once. Each model starts from its own first guess, not from its neighbour's solution: a row
    equals ``static_ste(model, ...).ste_um`` bit for bit, whatever batch it was solved in.

    The models may differ in their tooth and contact laws (the joint's placement included) and
    their torque; they must share the pair, its flanks, the bodies and the driver.

    Raises
    ------
    ConvergenceError
        Naming the first model and position whose Newton iteration did not converge.
    ValueError
        If the models do not share their pair, flanks, bodies and driver.
    """
    models = list(models)
    first = models[0]
    shared = (first.pair, first.flanks, first.body, first.driver)
    for m in models[1:]:
        if (m.pair, m.flanks, m.body, m.driver) != shared:
            raise ValueError("a batch's models must share the pair, its flanks, the bodies and "
                             "the driver")
    cycle = _cycle_ratios(positions, None)
    sol = _solve_sets(models, cycle, xtol, max_iter, cycles)
    for b, iters in enumerate(sol.outputs[5]):
        _check_converged(iters, sol.cycle, sol.theta1, max_iter, f"model {b} of the batch: ")
    return sol.outputs[0] * 1e3


@dataclass(frozen=True)
class _Solution:
    outputs: tuple  # te, theta2, F, delta, kinds, iterations, states: each (sets, N, ...)
    cycle: np.ndarray
    theta1: np.ndarray
    teeth: np.ndarray
    mesh_cycle: np.ndarray


def _cycle_ratios(positions, cycle):
    if cycle is None:
        if positions < 2:
            raise ValueError("positions must be >= 2")
        return np.arange(positions) / positions
    return np.asarray(cycle, float)


def _solve_sets(models, cycle, xtol, max_iter, cycles, progress=None) -> _Solution:
    """The kernel's outputs for every model (sharing the pair, flanks and driver) at the cycle
    ratios ``cycle`` over ``cycles`` mesh cycles, the body's twist added to the TE;
    ``progress(n)`` after the n-th cycle."""
    model = models[0]
    p = model.mesh_pair
    win = contact_window(model)
    kmin, kmax = _teeth(win, cycle.min(), cycle.max())
    nk = kmax - kmin + 1
    theta1 = p.pinion_angle_at_start + cycle * 2.0 * np.pi / p.pinion.teeth
    mods = flank_vector(model.mesh_flanks, (p.pinion, p.gear))
    proud = max_plus_material(mods)
    if proud > 0.0 and any(m.torque == 0.0 for m in models):
        raise InputError("load.torque", "0 with flanks that stand proud of the involute "
                         "(pitch deviations, runout, crowning, a form or slope deviation): "
                         "the unloaded gear may rest anywhere in the backlash; for the "
                         "unloaded TE give a light load, such as 1 % of the working torque")
    geos = np.array([geometry_vector(m) for m in models])
    laws = np.array([law_vector(m) for m in models])
    torques = np.array([float(m.torque) for m in models])
    # first guess: the contact compliance alone; over-estimating the penetration would start
    # Newton from huge forces whose geometric stiffness is far from the solution's
    k_con, m1 = laws[:, KCON], laws[:, M1]
    te0 = np.sign(torques) * (np.abs(torques) / p.gear.base_radius / k_con) ** (1.0 / m1)
    # start with the flanks apart rather than deep in each other (see te0): less the most plus
    # material any pair can have, under either torque: the drive flanks touch at TE = 0, so a
    # reversed torque's guess moved the other way put them in contact, and Newton, pushed off
    # them, lost every contact (a reversed torque with any deviation never converged); at no
    # torque the guess stays where the drive flanks touch, for the unloaded TE of the flanks
    te0 -= (torques != 0.0) * proud
    phi = np.zeros((len(models), 2 * nk + 1))
    solve_curve = kernel("solve_curve")[0]
    parts = []
    for n in range(cycles):
        work = workspace(cycle.size, nk, len(models))
        curve, slots, iters, X = work[:4]
        # one compiled call a set, into its rows of the outputs (C-contiguous, as the kernel
        # was compiled for): the rest of a call's set-up is done once for all
        for b in range(len(models)):
            solve_curve(theta1, cycle, win, geos[b], laws[b], torques[b], kmin, nk, te0[b], xtol,
                        max_iter, phi[b], mods, n, curve[b], slots[b], iters[b], X[b], *work[4:])
        parts.append((curve[:, 0], curve[:, 1], slots[:, 0], slots[:, 1], slots[:, 2], iters,
                      X))
        if n + 1 < cycles:
            te0, phi = curve[:, 0, -1].copy(), _next_cycle(X[:, -1, 1:], nk)
        if progress is not None:
            progress(n + 1)
    if cycles == 1:
        outputs = parts[0]
        ncyc = np.zeros(cycle.size, dtype=int)
    else:
        outputs = tuple(np.concatenate(v, axis=1) for v in zip(*parts, strict=True))
        ncyc = np.repeat(np.arange(cycles), cycle.size)
        cycle = np.tile(cycle, cycles) + ncyc
        theta1 = np.tile(theta1, cycles) + ncyc * 2.0 * np.pi / p.pinion.teeth
    if model.body is not None:
        twist = [m.body.twist_te(m.pair, m.torque, m.driver) for m in models]
        outputs = (outputs[0] + np.array(twist)[:, None], *outputs[1:])
    return _Solution(outputs, cycle, theta1, np.arange(kmin, kmax + 1), ncyc)


def _check_converged(iters, cycle, theta1, max_iter, which=""):
    bad = np.flatnonzero(iters < 0)
    if bad.size:
        j = int(bad[0])
        raise ConvergenceError(
            f"{which}quasi-static position {j} (cycle ratio {cycle[j]:.4f}, driver angle "
            f"{theta1[j]:.6f} rad) did not converge in {max_iter} Newton iterations"
        )


def workspace(npos, nk, sets=1):
    """The arrays ``_static_kernel.solve_curve`` fills and works in, for ``npos`` positions and
    a window of ``nk`` driver teeth, in its argument order from ``curve``: its four outputs with
    a leading axis of ``sets`` parameter sets (row b is one call's), then the workspace, which
    calls can share."""
    n, nslot = 2 * nk + 2, 2 * nk
    return (np.zeros((sets, 2, npos)), np.zeros((sets, 3, npos, nslot)),
            np.zeros((sets, npos), dtype=np.int64), np.zeros((sets, npos, n)),
            np.zeros((6, n)), np.zeros((2, n, n)), np.zeros((3, n), dtype=np.int64),
            np.zeros((2, nslot), dtype=np.bool_), np.zeros((2, nslot)), np.zeros((nslot, 2)),
            np.zeros((6, nslot)), np.zeros(4), np.zeros((3, 3)), np.zeros(NINFO),
            np.zeros(3, dtype=np.int64))


def _next_cycle(phi, nk):
    """The teeth's rotations [driver kmin..kmax, driven -kmax..1-kmin] (one row a set) in the
    next mesh cycle's window: every tooth moves one place on (driver k -> k + 1, driven
    jg -> jg - 1); the ones entering start at 0 (the kernel puts them at their free angle)."""
    out = np.zeros_like(phi)
    out[:, 1:nk] = phi[:, :nk - 1]
    out[:, nk:-1] = phi[:, nk + 1:]
    return out
