"""Periodic steady states against what the shooting does not compute itself (issue 31, part 4).

A backlash oscillator (Kahraman & Singh, J. Sound Vib. 142 (1990) 49-75; Natsiavas, J. Sound
Vib. 109 (1986)) built as a mesh law for ``LawCycleMap``: its two coexisting stable states are
where scipy's integration of the same equation, written here and not through the package's
kernel, goes from several starts; its unstable state is a saddle (scipy's flow agrees) that a
nudge leaves for one stable state or the other; its folds lie between a run-up's and a
run-down's jumps. A linear oscillator's sweep is one stable branch peaking at its closed form.
The reference pair's stable states integrated 50 more cycles stay themselves, by the map and
by scipy's Radau."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from fuzzygear.model.continuation import FOLD_TOL, integrated_pass, periodic_sweep
from fuzzygear.model.meshdynamics import LawCycleMap, MeshTable

# m delta'' + c delta' + F(c, delta) = W with F = k g(delta - e(c)): g the backlash's (x above
# 0, nothing for -b < x < 0, x + b below) and e(c) the static TE's excitation, here a triangle
# wave of amplitude a (the law's 4 positions a, 0, -a, 0 and linear between, as the kernel
# reads any law: few kinks for scipy's steps). mm, N, s, t.
K, M, W, ZETA, Z1, RB = 3e5, 2e-3, 1400.0, 0.05, 50, 70.0
WN = np.sqrt(K / M)  # rad/s: the linear resonance z1 om = WN, at om = 244.95 rad/s
C = 2 * ZETA * np.sqrt(K * M)  # N s/mm
A, B = 1.5e-3, 4e-3  # mm: the contact is lost near resonance, the back flank hit (W / K 4.7 um)
STEPS = 1024  # a cycle's trapezoidal steps: the map's orbits 2e-5 from the exact ones
RATIO = 0.88  # z1 om / WN of the states checked: inside the band where two stable ones coexist
CYCLES = 60  # mesh cycles scipy integrates: the stable states' multipliers 0.70 a cycle


def _table(a, b, positions):
    """The backlash law: the drive flank's contact at e(c) = a cos(2 pi c) at the positions
    (linear between), the coast flank's b below it, both of stiffness K."""
    e = a * np.cos(2 * np.pi * np.arange(positions) / positions)
    y = np.linspace(0.0, 5e3, 6)
    drive = (e[:, None] + y / K, y, np.full((positions, 6), K), np.zeros((positions, 5), bool))
    coast = (e[:, None] - b - y[::-1] / K, -y[::-1], drive[2], drive[3])
    return MeshTable.from_flanks(coast, drive, np.column_stack([e - b, e]))


def _rhs(om):
    """The oscillator's equations at pinion speed ``om``, written from its definition."""
    rate, knots = Z1 * om / (2 * np.pi), [A, 0.0, -A, 0.0]  # mesh cycles a second; e's knots

    def rhs(t, y):
        u = (t * rate % 1.0) * 4
        i = int(u)
        e = (1 - (u - i)) * knots[i % 4] + (u - i) * knots[(i + 1) % 4]
        x = y[0] - e
        f = K * x if x > 0 else (K * (x + B) if x < -B else 0.0)
        return [y[1], (W - f - C * y[1]) / M]

    return rhs, 1 / rate


def _scipy(y0, om, cycles, rtol=1e-10):
    """DOP853 from y0 (mm, mm/s) over ``cycles`` mesh cycles: the end state and delta (mm) over
    the last two cycles at the map's steps, (one before last, last), each STEPS + 1 points."""
    rhs, period = _rhs(om)
    t = (cycles - 2 + np.arange(2 * STEPS + 1) / STEPS) * period
    sol = solve_ivp(rhs, (0.0, cycles * period), np.asarray(y0, float), method="DOP853",
                    rtol=rtol, atol=[1e-12, 1e-12 * WN], t_eval=t)
    assert sol.success
    return sol.y[:, -1], sol.y[0, :STEPS + 1], sol.y[0, STEPS:]


@pytest.fixture(scope="module")
def backlash():
    """The oscillator's map and its periodic sweep at 0.84, 0.88 and 0.92 WN / z1."""
    cm = LawCycleMap(_table(A, B, 4), M, C, W, RB, Z1, steps=STEPS)
    # at STEPS the states, compared with scipy's at the same times (not re-solved finer where
    # the impacts' peak force, sampled at the steps, still changes)
    return cm, periodic_sweep(None, WN / Z1 * np.array([0.84, RATIO, 0.92]), cycle_map=cm,
                              resolve=False)


def _states(res):
    om = RATIO * WN / Z1
    return [res.states[i] for i in np.flatnonzero(np.isclose(res.speeds, om, rtol=1e-12))], om


def _landed(y_end, prev, last, stable):
    """The index of the stable state scipy's motion ended on, after checking that its last
    cycle repeats the one before (period-1), that its DTE is that state's within 0.5 % and its
    state at the cycle's start and its TE over the cycle that state's within 0.1 %."""
    assert np.max(np.abs(last - prev)) < 1e-6 * np.ptp(last)
    dte = 1e3 * np.ptp(last[:-1])
    j = int(np.argmin([abs(dte - s.dte_pp) for s in stable]))
    st = stable[j]
    pp = np.ptp(st.te)
    assert dte == pytest.approx(st.dte_pp, rel=5e-3)
    assert np.all(np.abs(y_end - st.y0 * RB) < 1e-3 * np.array([pp, pp * WN]))
    assert np.max(np.abs(last - st.te)) < 1e-3 * pp
    return j


def test_scipy_s_motion_from_several_starts_ends_on_a_stable_state_the_shooting_found(
        backlash):
    """At 0.88 WN / z1 the shooting finds three states: the contact kept (10.03 um), a saddle
    and double-sided impacts (21.52 um). Integrated by DOP853 at 1e-10 for 60 cycles from the
    static state, from rest unloaded, from 30 um compressed and from the static state moving at
    300 mm/s, each motion settles on one of the two stable ones (DTE within 0.5 %, state and
    phase within 0.1 %; 2e-5 measured), each of them reached: no other attractor."""
    _, res = backlash
    states, om = _states(res)
    assert [s.stable for s in states] == [True, False, True]
    stable = [states[0], states[2]]
    assert stable[0].dte_pp < 0.6 * stable[1].dte_pp  # the two are told apart
    assert np.min(stable[0].force) > 0 and np.min(stable[1].force) < 0  # contact, back flank
    landed = [_landed(*_scipy(y0, om, CYCLES), stable)
              for y0 in ([W / K, 0.0], [0.0, 0.0], [W / K + 0.03, 0.0], [W / K, 300.0])]
    assert set(landed) == {0, 1}


def test_the_unstable_state_is_a_saddle_that_a_nudge_leaves(backlash):
    """The middle state's multipliers are real, one outside the unit circle (1.524), as scipy's
    one-cycle flow differenced about it gives them (within 0.5 %; 0.06 % measured); every
    state's multipliers multiply to exp(-c T / m) (Liouville: the flow's divergence is -c / m,
    whatever the contact does); nudged by 1 % of its DTE along the unstable direction either
    way, scipy's motion leaves it for one stable state or for the other."""
    _, res = backlash
    states, om = _states(res)
    period = 2 * np.pi / (Z1 * om)
    for st in states:
        assert np.prod(st.multipliers).real == pytest.approx(np.exp(-C / M * period), rel=1e-3)
    saddle = states[1]
    mu = np.sort(saddle.multipliers.real)
    assert np.all(saddle.multipliers.imag == 0) and mu[1] > 1.0 > mu[0] > 0
    y, pp = saddle.y0 * RB, np.ptp(saddle.te)
    rhs, _ = _rhs(om)

    def flow(y0):
        return solve_ivp(rhs, (0.0, period), y0, method="DOP853", rtol=1e-12,
                         atol=[1e-14, 1e-14 * WN]).y[:, -1]

    D = np.zeros((2, 2))
    for j, h in enumerate((1e-5 * pp, 1e-5 * pp * WN)):
        e = np.eye(2)[j] * h
        D[:, j] = (flow(y + e) - flow(y - e)) / (2 * h)
    assert np.sort(np.linalg.eigvals(D).real) == pytest.approx(mu, rel=5e-3)
    lam, vec = np.linalg.eig(saddle.jacobian)
    v = np.real(vec[:, np.argmax(np.abs(lam))])
    nudge = 0.01 * pp * v / v[0]
    stable = [states[0], states[2]]
    ends = [_landed(*_scipy(y + s * nudge, om, CYCLES), stable) for s in (1.0, -1.0)]
    assert sorted(ends) == [0, 1]


def test_the_folds_lie_between_the_run_up_s_and_the_run_down_s_jumps(backlash):
    """The continuation's two folds (the band 0.853 to 0.900 WN / z1, below the linear
    resonance: the mesh softens as the contact opens) against the experiment's procedure by
    time integration in 0.25 % steps from 0.82 to 0.93 WN / z1: the run-up jumps up once,
    across the upper fold, the run-down jumps down once, across the lower one (each fold
    between the last speed before its jump and the first after, less the bisection's
    FOLD_TOL on the side the bisection errs: within 1 % of each); outside the band the two
    passes are one motion, inside they differ."""
    cm, res = backlash
    assert res.folds.size == 2
    low, high = res.folds
    assert 0.8 * WN / Z1 < low < high < WN / Z1
    speeds = WN / Z1 * 0.82 * 1.0025 ** np.arange(53)
    up = integrated_pass(None, speeds, direction="up", cycle_map=cm)
    down = integrated_pass(None, speeds, direction="down", cycle_map=cm)
    assert up.converged.all() and down.converged.all()
    for p, sign in ((up, 1), (down, -1)):
        jumps = np.diff(p.dte_pp)  # in ascending speed both go up at their jump
        j = int(np.argmax(np.abs(jumps)))
        assert jumps[j] > 0.5 * p.dte_pp[j]
        assert np.all(np.abs(np.delete(jumps, j)) < 0.2 * np.abs(jumps[j]))  # the only one
        a, b = p.speeds[j], p.speeds[j + 1]
        # the fold bisected is the extreme speed a corrected point reached: never beyond
        # the true fold, at most FOLD_TOL short of it
        if sign > 0:
            assert a * (1 - FOLD_TOL) <= high <= b
        else:
            assert a <= low <= b * (1 + FOLD_TOL)
        fold = high if sign > 0 else low
        assert abs(fold / a - 1) < 0.01 and abs(fold / b - 1) < 0.01
    inside = (speeds > low * (1 + FOLD_TOL)) & (speeds < high * (1 - FOLD_TOL))
    outside = (speeds < low * (1 - FOLD_TOL)) | (speeds > high * (1 + FOLD_TOL))
    assert up.dte_pp[outside] == pytest.approx(down.dte_pp[outside], rel=2e-3)
    assert np.all(down.dte_pp[inside] > 1.3 * up.dte_pp[inside])


def test_a_linear_oscillator_s_sweep_is_one_stable_branch_peaking_at_its_resonance():
    """With a = 0.1 um the contact is never lost (the backlash law is then k (delta - e)): the
    periodic sweep over 0.8 to 1.2 WN / z1 in 1 % steps has one state a speed, all stable, no
    fold, the same run-up and run-down, the DTE 2 a / sqrt((1 - r^2)^2 + (2 zeta r)^2) within
    0.1 % at every speed (e a cosine on 256 positions) and its peak at the grid's speed
    nearest r = sqrt(1 - 2 zeta^2)."""
    a = 1e-4
    cm = LawCycleMap(_table(a, B, 256), M, C, W, RB, Z1, steps=STEPS)
    r = np.linspace(0.8, 1.2, 41)
    res = periodic_sweep(None, WN / Z1 * r, cycle_map=cm)
    assert res.speeds == pytest.approx(WN / Z1 * r, rel=1e-12)  # one state a speed
    assert res.converged.all() and res.stable.all() and np.all(res.branch == 0)
    assert res.folds.size == 0
    assert res.passes[:, 1] == pytest.approx(res.passes[:, 2], rel=1e-9)
    assert min(np.min(s.force) for s in res.states) > 0  # the contact kept throughout
    gain = 1 / np.sqrt((1 - r**2) ** 2 + (2 * ZETA * r) ** 2)
    assert res.dte_pp == pytest.approx(2e3 * a * gain, rel=1e-3)
    peak = r[np.argmax(res.dte_pp)]
    assert abs(peak - np.sqrt(1 - 2 * ZETA**2)) <= 0.5 * (r[1] - r[0])


@pytest.fixture(scope="module")
def reference(paper_case):
    """The reference pair's model, settings, map and its two stable states at 350 rad/s (the
    run-up's 2.82 um and the run-down's 9.17 um)."""
    from fuzzygear.case import build_model, dynamic_settings
    from fuzzygear.model.continuation import run_up_and_down
    from fuzzygear.model.periodic import CycleMap

    model, s = build_model(paper_case), dynamic_settings(paper_case)
    up, down = run_up_and_down(model, [340.0, 350.0], s)  # the sweep's passes, no trace
    states = [up[-1], down[-1]]
    assert all(st.stable for st in states) and states[1].dte_pp > 2 * states[0].dte_pp
    return model, s, CycleMap(model, s), states


@pytest.mark.parametrize("which", [0, 1])
def test_fifty_more_cycles_of_the_map_stay_at_its_fixed_point(reference, which):
    """The map run 50 times from each stable state: every cycle's start is the fixed point
    within SHOOT_TOL carried by the map linearised there, SHOOT_TOL ||sum_{k<n} J^k|| in the
    residual's scales (rad, rad / T; 2e-11 measured against 1e-9 to 6e-8), and every cycle's
    DTE is the state's within that bound's TE."""
    from fuzzygear.model.periodic import SHOOT_TOL

    model, _, cm, states = reference
    st = states[which]
    sc = cm.scale(st.speed)
    Js = st.jacobian * sc[None, :] / sc[:, None]
    power, total, y = np.eye(Js.shape[0]), np.zeros_like(Js), st.y0
    rb2 = model.mesh_pair.gear.base_radius
    for _ in range(50):
        total += power
        power = Js @ power
        bound = SHOOT_TOL * np.max(np.sum(np.abs(total), axis=1))
        y, te, _, _, failed = cm.run(y, st.speed)
        assert not failed
        assert np.max(np.abs(y - st.y0) / sc) <= bound
        assert abs(np.ptp(te[:-1]) * 1e3 - st.dte_pp) <= 2e3 * rb2 * bound


def test_fifty_more_cycles_of_radau_stay_at_the_steady_state(reference):
    """The upper state at 350 rad/s (contact lost each cycle) integrated on by scipy's Radau
    at 1e-8 (``dynamics.integrate``, relabelled each cycle as the map does) for 50 mesh
    cycles: no cycle's TE is more than 0.2 % of the DTE from the first's (0.05 % measured:
    Radau's own orbit, 0.02 % from the steps'), the last two repeat each other to 1e-4 of it
    (it has settled there, not drifting through) and the last's DTE is the shooting's within
    0.2 %."""
    from .test_periodic import _radau

    model, s, cm, states = reference
    st = states[1]
    te = _radau(model, s, cm, st.y0, st.speed, 50)
    assert np.max(np.abs(te - te[0])) < 2e-3 * st.dte_pp
    assert np.max(np.abs(te[-1] - te[-2])) < 1e-4 * st.dte_pp
    assert np.ptp(te[-1]) == pytest.approx(st.dte_pp, rel=2e-3)
