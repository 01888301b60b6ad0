"""Periodic steady states of the dynamic MUBOCO-PR model at constant speed, found directly by
shooting on the mesh-cycle map, with their Floquet stability (mm, N, s, rad; DTE in um).

At a constant pinion speed om and a constant load the equations of motion (``dynamics``) are
periodic in the mesh period T = 2 pi / (z1 om) up to a relabelling of the teeth: after one mesh
cycle the driver's tooth k - 1 is where tooth k was, the driven tooth j + 1 where j was, and
the bodies have turned by one pitch each. The mesh-cycle map P takes the state at the start of
a cycle, on the window of teeth that can touch during it, integrates one cycle
(``_periodic_kernel.cycle``) and relabels: the teeth that leave the window are dropped, the
one that enters starts at rest at its spring's free angle (as the sweep's window carry does).
A periodic steady state (period-1 orbit) is a fixed point x = P(x), found by Newton's method
with the map's exact derivative S Phi (Phi the monodromy of the discrete integration, S the
relabelling); the eigenvalues of S Phi at the fixed point are its Floquet multipliers, and the
state is stable when they all lie inside the unit circle. A speed where Newton finds no fixed
point, or only an unstable one where no other is found, has no stable period-1 state (a
period doubling, a quasi-periodic or chaotic motion): it is reported as such, never as a
response.

Reference: Nayfeh & Balachandran, Applied Nonlinear Dynamics (1995), ch. 7 (shooting, Floquet
theory); the trapezoidal rule (Newmark's average acceleration) is ``_periodic_kernel``'s.
"""

from dataclasses import dataclass, replace
from functools import cached_property

import numpy as np

from .aot import kernel  # noqa: F401 - the dynamic kernel's loading, shared
from .dynamics import DynamicSettings, build_system, unresolved
from .system import MubocoPR

STEPS = 256  # trapezoidal steps a mesh cycle: 0.06 % from 2048 on the reference pair
NEWTON_TOL = 1e-13  # rad: a step's Newton iteration ends when its angle update is below
STEP_ITER = 12  # Newton iterations a step, at most
ACCEPT = 1e-10  # rad: an angle update this small ends a step's Newton iteration once applied
SHOOT_TOL = 1e-9  # rad (and rad / T for speeds): the fixed point's residual (TE 1e-4 um)
SHOOT_ITER = 25
TAIL = 1e-6  # a residual below which Newton's next run is a plain check (``steady``)


@dataclass(frozen=True)
class SteadyState:
    """A periodic steady state at pinion speed ``speed`` (rad/s): ``y0`` the state at the start
    of the mesh cycle (on ``CycleMap``'s window), ``te`` (mm) and ``force`` (N, the total
    normal contact force) at the cycle's ``steps + 1`` equally spaced times, ``multipliers`` its
    Floquet multipliers, ``converged`` whether Newton met its tolerance, ``iterations``."""

    speed: float
    y0: np.ndarray
    te: np.ndarray
    force: np.ndarray
    multipliers: np.ndarray
    converged: bool
    iterations: int
    static_force: float
    jacobian: np.ndarray | None = None  # S Phi at y0: the map's derivative

    @property
    def stable(self) -> bool:
        return bool(self.converged and np.max(np.abs(self.multipliers)) < 1.0)

    @property
    def dte_pp(self) -> float:
        """Peak-to-peak of the TE over the cycle, um."""
        return float(np.ptp(self.te[:-1]) * 1e3)

    @property
    def dte_rms(self) -> float:
        """RMS of the TE about its mean over the cycle, um."""
        te = self.te[:-1] * 1e3
        return float(np.sqrt(np.mean((te - te.mean()) ** 2)))

    @property
    def force_factor(self) -> float:
        """Peak total normal contact force over the static W = T / rb2."""
        return float(np.max(self.force) / self.static_force)


class CycleMap:
    """The mesh-cycle map of ``model`` with ``settings`` (its density, inertias and damping;
    a model whose damping is asked as ratios is refused: ``damping.resolved`` first)."""

    def __init__(self, model: MubocoPR, settings: DynamicSettings | None = None,
                 steps: int = STEPS, body_damping=None):
        s = settings or DynamicSettings()
        unresolved(model)
        self.model, self.steps = model, int(steps)
        self.sys = build_system(model, s, 0.0, 1.0)
        if body_damping is None:  # (c driver, c driven), N mm s/rad: the model's own
            body_damping = self.sys.body_damping
        p = model.mesh_pair
        self.pitch = 2.0 * np.pi / p.pinion.teeth
        self.theta0 = p.pinion_angle_at_start
        self.rb = np.array([p.pinion.base_radius, p.gear.base_radius])
        self.z1 = p.pinion.teeth
        k = self.sys.body or (0.0, 0.0)
        self.body = np.array([k[0], k[1], *body_damping], float)
        self.n = self.sys.n
        self._relabel()

    def _relabel(self):
        """``src`` (2n,): the end state's index each start index takes (-1: the entering
        tooth, at ``fixed``), and the bodies' turn by one pitch in ``offset``."""
        n, nk, kmin = self.sys.n, self.sys.nk, self.sys.kmin
        kmax = kmin + nk - 1
        src = np.full(n, -1)
        src[0] = 0
        for k in range(kmin + 1, kmax + 1):  # the driver's tooth k - 1 plays k's part
            src[1 + k - kmin] = 1 + k - 1 - kmin
        for j in range(-kmax, 1 - kmin):  # the driven tooth j + 1 plays j's part
            src[1 + nk + j + kmax] = 1 + nk + j + 1 + kmax
        if self.sys.body:
            src[n - 2], src[n - 1] = n - 2, n - 1
        law = self.model.tooth
        free = law.phi0 + np.copysign((abs(law.T0) / law.k_phi) ** (1.0 / law.n_kphi), law.T0)
        fixed = np.where(src < 0, free, 0.0)
        self.src = np.r_[src, np.where(src < 0, -1, src + n)]
        self.fixed = np.r_[fixed, np.zeros(n)]
        p = self.model.mesh_pair
        self.offset = np.zeros(2 * n)
        self.offset[0] = 2.0 * np.pi / p.gear.teeth
        if self.sys.body:
            self.offset[n - 2] = -self.pitch
            self.offset[n - 1] = 2.0 * np.pi / p.gear.teeth
        self.S = np.zeros((2 * n, 2 * n))
        rows = np.flatnonzero(self.src >= 0)
        self.S[rows, self.src[rows]] = 1.0

    @cached_property
    def _mode(self):
        return mesh_mode(self, 1.0)

    @property
    def natural_frequency(self) -> float:
        """The mesh mode's natural frequency, rad/s (``mesh_mode``)."""
        return self._mode[0]

    @cached_property
    def highest_frequency(self) -> float:
        """The highest natural frequency of the model linearised about its static state, rad/s
        (undamped: sqrt of the largest eigenvalue of M^-1 K; the teeth's)."""
        M, K, _ = linearised(self, 1.0)
        lam = np.linalg.eigvals(np.linalg.solve(M, K)).real
        return float(np.sqrt(max(lam.max(), 0.0)))

    @property
    def damping_ratio(self) -> float:
        """The mesh mode's damping ratio of critical (``mesh_mode``)."""
        return self._mode[1]

    @property
    def static_force(self) -> float:
        """W = ``abs(T)`` / rb2, N: the force factor's reference."""
        return abs(self.model.torque) / self.rb[1]

    def relabel(self, y_end):
        out = np.where(self.src >= 0, y_end[np.maximum(self.src, 0)], self.fixed)
        return out + self.offset

    def run(self, y0, speed, monodromy=False):
        """(end state relabelled, te, force, Phi or None, failed step or 0) of one cycle."""
        from ._periodic_kernel import cycle

        s = self.sys
        n2 = 2 * self.n
        te, ft = np.zeros(self.steps + 1), np.zeros(self.steps + 1)
        Phi = np.zeros((n2, n2)) if monodromy else np.zeros((1, 1))
        y, failed = cycle(np.ascontiguousarray(y0, float), float(speed), self.theta0,
                          self.pitch / speed, self.steps, s.mass, s.geo, s.law, s.kmin, s.nk,
                          s.mods, self.body, float(self.model.torque), self.rb, monodromy, Phi,
                          te, ft, NEWTON_TOL, STEP_ITER, ACCEPT)
        return self.relabel(y), te, ft, (self.S @ Phi if monodromy else None), failed

    def static_start(self, speed):
        """The quasi-static state at cycle ratio 0 moving at ``speed``: a first guess."""
        from .statics import static_ste
        from .sweep import _initial_state

        st = static_ste(self.model, 8, cycle=[0.0])
        return _initial_state(st.state[0], int(st.teeth[0]), st.teeth.size, self.sys, 0,
                              float(speed), self.model.mesh_pair, float(st.te[0]))

    def settle(self, y0, speed, cycles):
        """The state after ``cycles`` mesh cycles from ``y0`` (time integration)."""
        y = y0
        for _ in range(cycles):
            y = self.run(y, speed)[0]
        return y

    def scale(self, speed):
        """Residual scales: rad for the angles, rad / T for the speeds."""
        n = self.n
        return np.r_[np.full(n, 1.0), np.full(n, speed / self.pitch)]

    def steady(self, speed, y0=None, max_iter=SHOOT_ITER, settle=0, y0_speed=None
               ) -> SteadyState:
        """The periodic steady state at ``speed`` by Newton's method on x = P(x), from ``y0``
        (default: the static state, settled ``settle`` cycles first); a ``y0`` of another
        speed ``y0_speed`` has its speeds scaled to this one (to first order every speed of
        the state is proportional to the driver's: a start off by 1 rad/s would kick the mesh
        as a shock does)."""
        x = self.static_start(speed) if y0 is None else np.asarray(y0, float).copy()
        if y0 is not None and y0_speed:
            x[self.n:] *= speed / y0_speed
        if settle:
            x = self.settle(x, speed, settle)
        scale = self.scale(speed)
        converged, it, worse, best, J, fresh = False, 0, 0, np.inf, None, True
        for it in range(1, max_iter + 1):  # noqa: B007 - counted after the loop
            y, te, ft, Jn, failed = self.run(x, speed, monodromy=fresh)
            J = Jn if fresh else J
            r = y - x
            if failed or not np.isfinite(r).all():
                break
            size = np.max(np.abs(r) / scale)
            if size < SHOOT_TOL:
                converged = True
                break
            # Newton converges fast near a fixed point or not at all: five steps that do not
            # halve the residual end it (its caller tries elsewhere)
            worse = worse + 1 if size > 0.5 * best else 0
            best = min(best, size)
            if worse >= 5:
                break
            try:
                x = x - np.linalg.solve(J - np.eye(J.shape[0]), r)
            except np.linalg.LinAlgError:  # a multiplier of 1: no isolated fixed point here
                break
            # Newton converges quadratically: from a residual this small the next iterate is
            # the fixed point to far below SHOOT_TOL, and its run only checks it (no
            # monodromy: the multipliers are this iterate's, within its distance of 1e-8)
            fresh = size > TAIL
        # a diverging iteration's last monodromy may hold infinities: no multipliers then
        ok = J is not None and np.isfinite(J).all()
        mult = np.linalg.eigvals(J) if ok else np.full(1, np.nan)
        return SteadyState(float(speed), x, te, ft, mult, converged and ok, it,
                           self.static_force, J)

    def slope(self, state: SteadyState):
        """dx/d(om) along the branch through ``state`` (its speeds' derivative included):
        -(S Phi - I)^-1 dP/d(om), dP/d(om) by a forward difference."""
        dw = 1e-6 * state.speed
        yw = self.run(state.y0, state.speed + dw)[0]
        J = state.jacobian
        return -np.linalg.solve(J - np.eye(J.shape[0]), (yw - state.y0) / dw)


def linearised(cm: CycleMap, speed: float, y=None, law=None):
    """(M, K, C) of the model linearised about the state ``y`` (default: the quasi-static
    state at cycle ratio 0 moving at ``speed``, ``CycleMap.static_start``), its laws ``law``
    (default the model's ``law_vector``); the body springs' damping included."""
    from ._periodic_kernel import accelerations

    s = cm.sys
    n = cm.n
    y = cm.static_start(speed) if y is None else y
    law = s.law if law is None else law
    Q, K, C = np.zeros(n), np.zeros((n, n)), np.zeros((n, n))
    F, kinds, dl = np.zeros(2 * s.nk), np.zeros(2 * s.nk), np.zeros(2 * s.nk)
    accelerations(y[:n], y[n:], 0.0, float(speed), cm.theta0, s.geo, law, s.kmin, s.nk,
                  s.mods, cm.body, float(cm.model.torque), True, Q, K, C, F, kinds, dl)
    return s.mass, K, C


def slowest_mode(M, K, C):
    """(natural frequency rad/s, damping ratio) of the slowest oscillating mode of
    M q'' + C q' + K q = 0: the eigenvalue pair of [[0, I], [-M^-1 K, -M^-1 C]] of least
    modulus, zeta = -Re / ``abs(lambda)`` (NaN, NaN if no mode oscillates)."""
    n = M.shape[0]
    Minv = np.linalg.inv(M)
    J = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ K, -Minv @ C]])
    lam = np.linalg.eigvals(J)
    lam = lam[lam.imag > 0]
    if not lam.size:
        return np.nan, np.nan
    mode = lam[np.argmin(np.abs(lam))]
    return float(abs(mode)), float(-mode.real / abs(mode))


def mesh_mode(cm: CycleMap, speed: float):
    """(natural frequency rad/s, damping ratio) of the mesh mode, the slowest of the model
    linearised about the quasi-static state at cycle ratio 0 moving at ``speed``
    (``linearised``, ``slowest_mode``)."""
    return slowest_mode(*linearised(cm, speed))


def steady_state(model: MubocoPR, speed: float, settings: DynamicSettings | None = None,
                 steps: int = STEPS, settle: int = 0) -> SteadyState:
    """The periodic steady state of ``model`` at pinion speed ``speed`` (rad/s)."""
    if not speed > 0:
        raise ValueError("speed must be positive")
    return CycleMap(model, settings, steps).steady(speed, settle=settle)


__all__ = ["CycleMap", "SteadyState", "linearised", "mesh_mode", "slowest_mode", "steady_state",
           "replace"]
