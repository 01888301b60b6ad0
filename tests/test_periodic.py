"""Periodic steady states of the dynamics (``model.periodic``, ``model.continuation``): against
scipy's Radau integrating on from them, the monodromy against the map's own differences, the
steps' convergence, the three states of the reference pair's jump with their stability, the
fold between a run-up's jump, and the command's sweep.csv."""

import csv
from dataclasses import replace

import numpy as np
import pytest

from fuzzygear.case import build_model, dynamic_settings
from fuzzygear.model.continuation import integrated_pass, periodic_sweep
from fuzzygear.model.dynamics import _hub_angles, integrate
from fuzzygear.model.periodic import CycleMap

from .test_cli import run


@pytest.fixture(scope="module")
def ref(paper_case):
    return build_model(paper_case), dynamic_settings(paper_case)


@pytest.fixture(scope="module")
def jump(ref):
    """The reference pair's states at 340, 350 and 360 rad/s (the band where two coexist)."""
    model, s = ref
    return periodic_sweep(model, [340.0, 350.0, 360.0], s)


def _radau(model, s, cm, y0, speed, cycles, rtol=1e-8):
    """The TE (um) of each of ``cycles`` mesh cycles integrated by Radau from ``y0``, the
    state relabelled from one cycle to the next as the map does."""
    p = model.mesh_pair
    s = replace(s, speed=speed, initial_speed=speed, speed_ramp=(0.0, 0.0),
                torque_ramp=(0.0, 0.0), method="Radau", rtol=rtol)
    period = 2 * np.pi / p.pinion.teeth / speed
    t = np.arange(cm.steps) / cm.steps * period
    out, y = [], np.asarray(y0, float)
    for _ in range(cycles):
        sol, sys_, drv, _ = integrate(model, s, period, p.pinion_angle_at_start, y,
                                      c_range=(0.0, 1.0))
        out.append((p.pinion.base_radius * drv.theta(t)
                    + p.gear.base_radius * _hub_angles(sys_, sol.sol(t))) * 1e3)
        y = cm.relabel(sol.y[:, -1])
    return np.array(out)


@pytest.mark.parametrize("which", [0, 2])
def test_each_stable_state_is_the_steady_state_of_radau(ref, jump, which):
    """The lower and the upper state at 350 rad/s, integrated on by Radau at 1e-8 for five
    mesh cycles, repeat themselves to 0.1 % of their DTE (Radau's own orbit lies 0.06 %
    from the trapezoidal steps', to which it relaxes) with the shooting's DTE within 0.2 %."""
    model, s = ref
    i = np.flatnonzero(jump.speeds == 350.0)[which]
    st = jump.states[i]
    assert st.stable and jump.branch[i] == which
    te = _radau(model, s, CycleMap(model, s), st.y0, 350.0, 5)
    assert np.max(np.abs(te[-1] - te[0])) < 1e-3 * st.dte_pp
    assert np.ptp(te[-1]) == pytest.approx(st.dte_pp, rel=2e-3)
    rms = np.sqrt(np.mean((te[-1] - te[-1].mean()) ** 2))
    assert rms == pytest.approx(st.dte_rms, rel=2e-3)


def test_three_states_coexist_in_the_band_the_middle_one_unstable(jump):
    """At 350 rad/s the reference pair has three period-1 states: the run-up's (2.8 um),
    an unstable one (a Floquet multiplier outside the unit circle) and the run-down's
    (9.2 um); at every speed of the band the stable ones' multipliers lie inside it."""
    at = jump.speeds == 350.0
    assert at.sum() == 3
    pp, stable, mu = jump.dte_pp[at], jump.stable[at], jump.max_multiplier[at]
    assert list(stable) == [True, False, True]
    assert pp[0] < pp[1] < pp[2] and 2.5 < pp[0] < 3.2 and 8.5 < pp[2] < 10.0
    assert mu[1] > 1.0 and np.all(jump.max_multiplier[jump.stable] < 1.0)


def test_the_unstable_state_leaves_under_integration(ref, jump):
    """The middle state, nudged by 1e-3 of its angles' own size, does not stay: after 60
    mesh cycles its DTE has moved to one of the stable ones."""
    model, s = ref
    i = np.flatnonzero(jump.speeds == 350.0)[1]
    cm = CycleMap(model, s)
    y = jump.states[i].y0.copy()
    y[1:cm.n] *= 1.001
    y = cm.settle(y, 350.0, 60)
    pp = np.ptp(cm.run(y, 350.0)[1][:-1]) * 1e3
    stable = jump.dte_pp[(jump.speeds == 350.0) & jump.stable]
    assert abs(pp - jump.dte_pp[i]) > 0.2 * jump.dte_pp[i]
    assert np.min(np.abs(stable - pp)) < 0.5


def test_the_monodromy_gives_the_map_s_multipliers(ref):
    """The Floquet multipliers of S Phi (the discrete integration's own derivative, with the
    kernel's Jacobian, which leaves out the contact damping's dependence on the angles)
    against those of the map's derivative by central differences: the largest two within
    1e-5."""
    model, s = ref
    cm = CycleMap(model, s)
    x = cm.steady(350.0).y0
    _, _, _, J, _ = cm.run(x, 350.0, monodromy=True)
    D = np.zeros_like(J)
    for j in range(x.size):
        e = np.zeros(x.size)
        e[j] = 1e-8 if j < cm.n else 1e-5
        D[:, j] = (cm.run(x + e, 350.0)[0] - cm.run(x - e, 350.0)[0]) / (2 * e[j])
    a, b = (np.sort(np.abs(np.linalg.eigvals(M)))[::-1][:2] for M in (J, D))
    assert 0.5 < a[0] < 1.0 and np.allclose(a, b, atol=1e-5)


def test_the_steps_converge(ref):
    """256 trapezoidal steps a mesh cycle against 1024: DTE, RMS and force factor within
    0.1 % on the lower state at 350 rad/s."""
    model, s = ref
    a, b = CycleMap(model, s, 256).steady(350.0), CycleMap(model, s, 1024).steady(350.0)
    for f in ("dte_pp", "dte_rms", "force_factor"):
        assert getattr(a, f) == pytest.approx(getattr(b, f), rel=1e-3)


def test_the_fold_lies_where_a_run_up_jumps(ref):
    """A run-up by time integration in 0.5 % steps from the lower state at 365 rad/s stays
    low up to the fold and jumps past it: the fold (continuation) lies between its last low
    speed and its first high one, within 1 % of each."""
    model, s = ref
    cm = CycleMap(model, s)
    start = cm.steady(365.0)
    speeds = 365.0 * 1.005 ** np.arange(0, 7)
    up = integrated_pass(model, speeds, s, start=start, settle=20)
    res = periodic_sweep(model, [355.0, 375.0], s)
    assert res.folds.size == 1
    high = up.dte_pp > 6.0
    assert up.converged.all() and high.any() and not high.all()
    last_low, first_high = up.speeds[~high].max(), up.speeds[high].min()
    assert last_low <= res.folds[0] <= first_high
    assert abs(res.folds[0] / last_low - 1) < 0.01 and abs(res.folds[0] / first_high - 1) < 0.01


def test_the_sweep_command_writes_each_state_with_its_branch(tmp_path):
    p = run("sweep", "examples/paper.toml", "--speeds", "340,350,360", "--out", tmp_path,
            "--quiet")
    assert p.returncode == 0, p.stderr
    rows = list(csv.DictReader((tmp_path / "sweep.csv").open()))
    at = [r for r in rows if float(r["speed_rad_s"]) == 350.0]
    assert [r["branch"] for r in at] == ["0", "1", "2"]
    assert [r["stable"] for r in at] == ["1", "0", "1"]
    assert all(r["converged"] == "1" for r in rows)
    assert "folds (a run-up or run-down jumps there): 369.68 rad/s\n" in p.stdout
    assert (tmp_path / "sweep.png").stat().st_size > 10000


def test_a_speed_must_be_positive(ref):
    from fuzzygear.model.periodic import steady_state

    with pytest.raises(ValueError, match="positive"):
        steady_state(ref[0], 0.0)


def test_a_diverging_newton_iteration_is_unconverged_not_a_crash(ref, monkeypatch):
    """A Newton iteration whose last cycle's monodromy overflowed (a start far from any
    periodic state) is a state not converged, without multipliers, never numpy's error."""
    model, s = ref
    cm = CycleMap(model, s)
    real = cm.run

    def overflowing(y0, speed, monodromy=False):
        y, te, ft, J, failed = real(y0, speed, monodromy)
        return (y + 1.0, te, ft, np.full_like(J, np.inf) if monodromy else J, failed)

    monkeypatch.setattr(cm, "run", overflowing)
    st = cm.steady(350.0, max_iter=2)
    assert not st.converged and not st.stable and np.isnan(st.multipliers).all()


def test_passes_find_the_states_past_a_jump_and_the_run_down_its_start():
    """On the coarse 64 steps a cycle, a joint 4 % stiffer than the fuzzy sweep example's: the
    run-up's jump at 382.5 rad/s needs more than 30 cycles of settling, and the run-down's
    start from the static state at 410 rad/s converges nowhere. Every speed of both passes
    has its state (the run-down starting from the run-up's at the top, as the experiment
    does), each within 1 % of the same pass at 256 steps."""
    from fuzzygear.case import load_case
    from fuzzygear.model.continuation import run_up_and_down

    from .conftest import PAPER

    case = load_case(PAPER.parent / "fuzzy_sweep.toml").with_values(
        {"model.tooth.k_phi": 1.2e7, "model.tooth.c_phi": 20.0})
    model, s = build_model(case), dynamic_settings(case)
    speeds = np.linspace(355.0, 410.0, 5)
    coarse = run_up_and_down(model, speeds, s, 64)
    fine = run_up_and_down(model, speeds, s, 256)
    for a, b in zip(coarse, fine, strict=True):
        assert all(st.converged for st in (*a, *b))
        assert [st.dte_pp for st in a] == pytest.approx([st.dte_pp for st in b], rel=0.01)
    assert coarse[1][-1].dte_pp == pytest.approx(coarse[0][-1].dte_pp, rel=1e-6)


def test_a_fold_the_branch_runs_through_is_a_kink_not_a_fold(ref):
    """``continuation._through`` tells a fold from a kink of the curve (a contact that starts
    or ends grazing, where the map is not smooth and a trace's tangent can turn for a point):
    at the fold at 369.68 rad/s the run-up's branch cannot be followed past it by Newton's
    method from the trace's point before it; at 436.3 rad/s, where a trace once turned, it
    runs on (in 0.1 rad/s steps it passes 436 to 439 rad/s, its DTE falling)."""
    from fuzzygear.model.continuation import _through, run_up_and_down, trace
    from fuzzygear.model.damping import resolved

    model, s = ref
    cm = CycleMap(resolved(model, s), s)
    up, _ = run_up_and_down(model, [350.0, 360.0], s)
    path, folds = trace(cm, 360.0, 372.0, up[-1], reach=0.2, max_points=40)
    assert folds == pytest.approx([369.68], abs=0.01)
    i = next(k for k in range(1, len(path))
             if np.sign(path[k].tangent_speed) != np.sign(path[k - 1].tangent_speed))
    assert not _through(cm, path, i, folds[0])
    up, _ = run_up_and_down(model, [420.0, 430.0], s)
    path, folds = trace(cm, 430.0, 440.0, up[-1], reach=0.1, max_points=30)
    assert not folds
    i = next(k for k in range(1, len(path)) if path[k].state.speed > 436.3)
    assert _through(cm, path, i, 436.3)


def test_a_run_down_copies_the_run_up_only_where_it_would_solve_the_same_state(ref):
    """Where the run-down lands on the run-up's state and the run-up came to it from below
    along its branch, the run-down's state below is the run-up's, copied: the same, within
    Newton's tolerance, as the run-down solving it (here below and above the jump band)."""
    from fuzzygear.model.damping import resolved
    from fuzzygear.model.passes import beyond, run_pass

    model, s = ref
    cm = CycleMap(resolved(model, s), s)
    w = np.linspace(300.0, 400.0, 9)
    trail = []
    up = run_pass(cm, w, trail=trail)
    first = beyond(cm, up[-1], w[0], w[-1])
    copied = run_pass(cm, w[::-1], None, first, up[-1], mirror=(up, trail))[::-1]
    solved = run_pass(cm, w[::-1], None, first, up[-1])[::-1]
    same = [a is b for a, b in zip(copied, up, strict=True)]
    assert any(same) and not all(same)
    for a, b in zip(copied, solved, strict=True):
        assert a.converged and b.converged
        assert np.max(np.abs(a.y0 - b.y0)[:cm.n]) < 1e-8
        assert a.dte_pp == pytest.approx(b.dte_pp, rel=1e-6)
