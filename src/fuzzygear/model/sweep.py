"""Dynamic transmission error against pinion speed (mm, N, s, rad; DTE in um).

Each speed starts from the quasi-static equilibrium at cycle ratio 0 moving at that constant
speed under the full load, runs ``settle`` mesh cycles and reads ``read`` more: the dynamic
transmission error (peak-to-peak and RMS of TE about its mean) and the dynamic mesh-force factor
(peak total normal force over the static W = T / rb2).

The linear estimate of the mesh resonance: with the driver's speed prescribed, the driven gear
(inertia I2, teeth included) rides on the mean mesh stiffness k_mesh = mean_c(W / STE(c)) along
the line of action, so ``omega_n = sqrt(k_mesh / m_eq)``, ``m_eq = I2 / rb2^2``; the response
peaks where the mesh frequency z1 omega meets it.
"""

from dataclasses import dataclass, replace

import numpy as np

from .dynamics import DynamicSettings, build_system, carry, integrate, simulate
from .statics import static_ste
from .system import MubocoPR


@dataclass(frozen=True)
class SweepResult:
    speeds: np.ndarray           # rad/s, pinion
    mesh_frequency: np.ndarray   # rad/s, z1 * speed
    dte_pp: np.ndarray           # um
    dte_rms: np.ndarray          # um
    force_factor: np.ndarray     # -
    static_ste_um: float         # mean static STE, um
    k_mesh: float                # N/mm
    m_eq: float                  # t
    n_steps: np.ndarray
    drift: np.ndarray | None = None  # see ``_one_speed``; NaN with one read cycle
    settled: np.ndarray | None = None  # mesh cycles each speed settled

    @property
    def natural_frequency(self) -> float:
        """sqrt(k_mesh / m_eq), rad/s."""
        return float(np.sqrt(self.k_mesh / self.m_eq))

    @property
    def peak_mesh_frequency(self) -> float:
        """Mesh frequency of the largest DTE, refined by a parabola through its neighbours."""
        i = int(np.argmax(self.dte_rms))
        f = self.mesh_frequency
        if 0 < i < f.size - 1:
            y = self.dte_rms[i - 1:i + 2]
            x = f[i - 1:i + 2]
            a, b, _ = np.polyfit(x, y, 2)
            if a < 0:
                return float(np.clip(-b / (2 * a), x[0], x[-1]))
        return float(f[i])

    def unsettled(self, tol=0.02):
        """Indices of the speeds whose drift exceeds ``tol`` (their transient had not died out
        when the reading began: a longer settling gives their steady state)."""
        if self.drift is None:
            return np.zeros(0, int)
        return np.flatnonzero(np.nan_to_num(self.drift) > tol)

    @property
    def peak_at_end(self) -> str | None:
        """"lowest" or "highest" when the largest DTE is at an end of the speeds (the peak may
        lie beyond the range), else None."""
        i = int(np.argmax(self.dte_rms))
        if self.speeds.size > 1 and i in (0, self.speeds.size - 1):
            return "lowest" if self.speeds[i] == self.speeds.min() else "highest"
        return None


def default_speeds(model: MubocoPR, settings: DynamicSettings | None = None, count=11,
                   span=(0.5, 1.5)):
    """Pinion speeds (rad/s) bracketing the linear mesh resonance: ``count`` speeds from
    ``span[0]`` to ``span[1]`` times omega_n / z1 (omega_n = sqrt(k_mesh / m_eq))."""
    k_mesh, m_eq, _ = mesh_properties(model, settings or DynamicSettings())
    resonance = np.sqrt(k_mesh / m_eq) / model.mesh_pair.pinion.teeth
    return np.linspace(span[0] * resonance, span[1] * resonance, count)


def mesh_properties(model: MubocoPR, settings: DynamicSettings, positions=64):
    """Mean mesh stiffness (N/mm), equivalent mass (t) and the static STE curve."""
    st = static_ste(model, positions)
    p = model.mesh_pair
    w = model.torque / p.gear.base_radius
    k_mesh = float(np.mean(w / st.te))
    sys_ = build_system(model, settings, 0.0, 0.0)
    return k_mesh, sys_.mass[0, 0] / p.gear.base_radius**2, st


TANGENT_STEP = 0.05  # of the load: the central difference of the tangent mesh stiffness


def tangent_stiffness(model: MubocoPR, positions=64) -> float:
    """The mean tangent mesh stiffness, N/mm: dW/dTE at each position (W = T / rb2, the force
    along the line of action; a central difference of 5 % of the load) averaged over the
    cycle, what a small vibration about the loaded state feels: the linear mesh resonance's.
    ``mesh_properties``'s secant W / TE counts a flank modification's unloaded separation as
    deflection (on ``ref_relief4`` it puts that resonance at 262 rad/s, this at 302, where the
    sweep peaks at 325)."""
    w = model.torque / model.mesh_pair.gear.base_radius
    lo, hi = (static_ste(replace(model, torque=model.torque * (1 + f)), positions).te
              for f in (-TANGENT_STEP, TANGENT_STEP))
    return float(np.mean(2 * TANGENT_STEP * w / (hi - lo)))


# LSODA (with the kernel's Jacobian) at 1e-5 against Radau at 1e-3, the sweep's integrator
# before, whose steps were mostly scipy's Python around the model: 50:400:8 one speed after the
# other took 28.3 s against 56.5 s, every DTE, RMS and force factor within 0.023 % of Radau's,
# the same settling. At 250 rad/s it is 0.04 % off Radau at 1e-6; LSODA at 1e-4 (26.5 s) was
# 0.15 % off, at 1e-3 (22.5 s) 0.25 % at 50 rad/s.
SWEEP_METHOD = "LSODA"
SWEEP_RTOL = 1e-5


def speed_sweep(model: MubocoPR, speeds, settings: DynamicSettings | None = None,
                settle=30, read=4, positions=32, progress=None, executor=None,
                rtol=None, max_settle=None) -> SweepResult:
    """DTE and dynamic mesh-force factor at each pinion speed (rad/s).

    Each speed settles at least ``settle`` mesh cycles, and more, ``SEGMENT`` at a time, until
    the TE of a segment's last cycle repeats its first to ``STEADY`` of its peak-to-peak, up to
    ``max_settle`` cycles in all (default: 4 x ``settle``; equal to ``settle``: exactly that).

    ``executor`` (a ``concurrent.futures`` executor) runs the speeds at once; ``progress(done,
    total)`` is called as each speed finishes. The speeds are integrated with
    ``SWEEP_METHOD`` at ``rtol`` (default ``SWEEP_RTOL``) in place of the settings' method and
    relative tolerance (the absolute tolerances stay the settings').
    """
    rtol = SWEEP_RTOL if rtol is None else rtol
    settings = replace(settings or DynamicSettings(), rtol=rtol, method=SWEEP_METHOD)
    speeds = np.asarray(speeds, float)
    if np.any(speeds <= 0):
        raise ValueError("speeds must be positive")
    p = model.mesh_pair
    k_mesh, m_eq, st = mesh_properties(model, settings)
    start = (st.state[0], int(st.teeth[0]), st.teeth.size, float(st.te[0]))  # c = 0, static
    top = 4 * settle if max_settle is None else max(max_settle, settle)
    args = (model, settings, settle, read, positions, start, top)
    out = np.zeros((6, speeds.size))
    if executor is None:
        for i, om in enumerate(speeds):
            out[:, i] = _one_speed(float(om), *args)
            if progress:
                progress(i + 1, speeds.size)
    else:
        from concurrent.futures import as_completed

        futures = {executor.submit(_one_speed, float(om), *args): i
                   for i, om in enumerate(speeds)}
        for done, fut in enumerate(as_completed(futures), 1):
            out[:, futures[fut]] = fut.result()
            if progress:
                progress(done, speeds.size)
    return SweepResult(speeds, p.pinion.teeth * speeds, out[0], out[1], out[2],
                       float(st.ste_um.mean()), k_mesh, m_eq, out[3].astype(int), out[4],
                       out[5].astype(int))


SEGMENT = 4  # mesh cycles per settling segment
STEADY = 0.01  # a segment's drift (first against last cycle) that ends the settling


def _one_speed(om, model, settings, settle, read, positions, start, max_settle=None):
    """(DTE peak-to-peak um, DTE RMS um, force factor, integrator steps, drift, cycles
    settled) at speed ``om``. The drift is the largest change of the TE between the first and
    the last cycle read, as a fraction of its peak-to-peak: in the steady state it is 0; a
    transient that has not died out shows in it (NaN when one cycle is read).

    The settling runs in segments of ``SEGMENT`` mesh cycles, each on the tooth window of its
    own cycles, the state carried tooth by tooth from one to the next (a tooth entering starts
    at rest at its free angle). One window over all of the run's cycles made every step work on
    every tooth that meshes in any of them (80 unknowns for 30 settling and 4 read cycles on
    the reference case, against 20 a segment), and the cost of a step grows with their cube
    (the integrator's LU factorisations). After ``settle`` cycles it goes on until a segment
    drifts by less than ``STEADY``, up to ``max_settle`` cycles."""
    x0, kmin_s, nk_s, te0 = start
    p = model.mesh_pair
    pitch = 2 * np.pi / p.pinion.teeth
    s = replace(settings, speed=om, initial_speed=om, speed_ramp=(0.0, 0.0),
                torque_ramp=(0.0, 0.0), cycles=read)
    last = float((settle if max_settle is None else max_settle) - settle)  # the last end
    c0 = -float(settle)
    seg = build_system(model, s, c0, _segment_end(c0, last))
    y = _initial_state(x0, kmin_s, nk_s, seg, settle, om, p, te0)
    steps, first = 0, None
    while True:
        c1 = _segment_end(c0, last)
        th0 = p.pinion_angle_at_start + c0 * pitch
        sol, seg, _, _ = integrate(model, s, (c1 - c0) * pitch / om, th0, y, (c0, c1),
                                   first_step=first)
        steps += sol.t.size - 1
        first = sol.t[-1] - sol.t[-2]
        done = c1 >= 0.0 and (c1 >= last or _drift(sol, seg, model, om, th0, c1 - c0,
                                                   positions) < STEADY)
        nxt = build_system(model, s, c1, c1 + read if done else _segment_end(c1, last))
        y = carry(sol.y[:, -1], seg, nxt)
        c0 = c1
        if done:
            break
    r = simulate(model, s, positions, t_read=0.0, y0=y, samples=10, c_range=(c0, c0 + read),
                 first_cycle=int(round(c0)))
    te = r.ste.te * 1e3
    w = model.torque / p.gear.base_radius
    drift = _cycle_drift(te.reshape(read, positions))
    return (np.ptp(te), np.sqrt(np.mean((te - te.mean()) ** 2)),
            r.ste.force.sum(axis=1).max() / w, steps + r.n_steps, drift, int(c0) + settle)


def _segment_end(c0, last):
    """The end of the segment from cycle ratio c0: SEGMENT cycles on, but not past 0 (the end
    of the least settling) from below, nor past ``last`` (of the most)."""
    return min(c0 + SEGMENT, 0.0 if c0 < 0.0 else last)


def _drift(sol, sys_, model, om, th0, cycles, positions):
    """A segment's drift (``_cycle_drift`` of its first and last cycle; NaN for one cycle)."""
    if cycles < 2:
        return np.nan
    from .dynamics import _hub_angles

    p = model.mesh_pair
    t = np.r_[np.arange(positions), (cycles - 1) * positions + np.arange(positions)]
    t = t * (2 * np.pi / p.pinion.teeth) / positions / om
    te = p.pinion.base_radius * (th0 + om * t) + p.gear.base_radius * _hub_angles(
        sys_, sol.sol(t))
    return _cycle_drift(te.reshape(2, positions))


def _cycle_drift(te):
    """The last cycle's TE against the first (rows of ``te``), as a fraction of the
    peak-to-peak of all; NaN with one cycle."""
    if te.shape[0] < 2:
        return np.nan
    return float(np.max(np.abs(te[-1] - te[0])) / max(np.ptp(te), 1e-12))


def _initial_state(x0, kmin_s, nk_s, sys_, shift, om, p, te0):
    """Map the static state at c = 0 onto the dynamic window at c = -shift (integer shift:
    driver tooth k then plays the part of tooth k - shift)."""
    n, nk, kmin = sys_.n, sys_.nk, sys_.kmin
    kmax, kmax_s = kmin + nk - 1, kmin_s + nk_s - 1
    y0 = np.zeros(2 * n)
    th1_0 = p.pinion_angle_at_start - shift * 2 * np.pi / p.pinion.teeth
    rb1, rb2 = p.pinion.base_radius, p.gear.base_radius
    if sys_.body:  # the static state is the rims'; the hubs are off them by the body twist
        k1, k2 = sys_.body
        T = sys_.model.torque
        th1r = th1_0 - T * rb1 / rb2 / k1
        y0[0] = (te0 - sys_.model.body.twist_te(sys_.model.pair, T, sys_.model.driver)
                 - rb1 * th1r) / rb2
        y0[n - 2], y0[n - 1] = th1r, y0[0] + T / k2
        y0[2 * n - 2], y0[2 * n - 1] = om, -rb1 * om / rb2
    else:
        y0[0] = (te0 - rb1 * th1_0) / rb2
    for ks in range(kmin_s, kmax_s + 1):
        kd = ks + shift
        if kmin <= kd <= kmax:
            y0[1 + (kd - kmin)] = x0[1 + (ks - kmin_s)]
    for js in range(-kmax_s, 2 - kmin_s):
        jd = js - shift
        if -kmax <= jd <= 1 - kmin:
            y0[1 + nk + (jd + kmax)] = x0[1 + nk_s + (js + kmax_s)]
    y0[n] = -p.pinion.base_radius * om / p.gear.base_radius
    return y0
