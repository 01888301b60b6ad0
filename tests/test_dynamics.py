"""Dynamic MUBOCO-PR: the quasi-static limit, energy conservation, rigid limit, resonance."""

from dataclasses import replace

import numpy as np
import pytest

from fuzzygear.case import build_model, dynamic_settings
from fuzzygear.model import static_ste
from fuzzygear.model.dynamics import (
    DynamicSettings,
    energy,
    integrate,
    simulate,
    step,
    step_integral,
    step_rate,
)
from fuzzygear.model.sweep import speed_sweep


def test_step_function_and_its_integral():
    x = np.linspace(-0.5, 2.5, 3001)
    y = step(x, 0.2, 1.0, 1.7, 4.0)
    assert y[0] == 1.0 and y[-1] == 4.0 and np.all(np.diff(y) >= 0)
    assert step(0.95, 0.2, 1.0, 1.7, 4.0) == pytest.approx(2.5)  # midpoint
    xs = np.linspace(0, 2.5, 20001)
    num = np.concatenate([[0], np.cumsum(0.5 * (step(xs[1:], 0.2, 1, 1.7, 4)
                                                + step(xs[:-1], 0.2, 1, 1.7, 4)) * np.diff(xs))])
    assert np.allclose(step_integral(xs, 0.2, 1, 1.7, 4), num, atol=1e-7)
    assert np.allclose(step_rate(xs[1:-1], 0.2, 1, 1.7, 4),
                       np.gradient(step(xs, 0.2, 1, 1.7, 4), xs)[1:-1], atol=1e-3)


def test_reference_procedure_matches_quasi_static(paper_case):
    """0.1 rad/s on the paper's ramps: the dynamic STE is the static one (< 2 % RMS)."""
    model = build_model(paper_case)
    dyn = simulate(model, dynamic_settings(paper_case), 64, samples=50).ste
    st = static_ste(model, 64)
    rms = np.sqrt(np.mean((dyn.ste_um - st.ste_um) ** 2))
    assert rms < 0.02 * st.ste_um.mean()
    assert rms < 1e-3 * st.ste_um.mean()  # it is far better than the requirement
    assert np.array_equal(dyn.pairs_in_contact, st.pairs_in_contact)


def held_pinion_run(model, t_end, damped=False, extra_teeth=0, kick=0.05):
    """Driver held, constant load, started from static equilibrium with a speed kick."""
    s = DynamicSettings(speed=0.0, speed_ramp=(0.0, 0.0), torque_ramp=(0.0, 0.0),
                        rtol=1e-8, atol=1e-13)
    st = static_ste(model, cycle=[0.4])
    p = model.mesh_pair
    sol0, sys0, _, _ = integrate(model, s, 1e-9, st.theta1[0], c_range=(0.4, 0.4),
                                 extra_teeth=extra_teeth)
    y0 = np.zeros(2 * sys0.n)
    shift = extra_teeth
    y0[0] = st.state[0][0]
    nk_s = st.teeth.size
    for i in range(nk_s):  # pinion teeth, then gear teeth, in the static window
        y0[1 + shift + i] = st.state[0][1 + i]
        y0[1 + sys0.nk + shift + i] = st.state[0][1 + nk_s + i]
    y0[1 + sys0.nk + shift + nk_s] = st.state[0][1 + 2 * nk_s]
    y0[sys0.n] = kick  # rad/s on the gear
    sol, sys_, drv, _ = integrate(model, s, t_end, st.theta1[0], y0, c_range=(0.4, 0.4),
                                  extra_teeth=extra_teeth)
    del p
    return sol, sys_, drv


def test_energy_is_conserved_without_damping(model_of):
    m = model_of({"model.tooth.c_phi": 0.0, "model.contact.c_con": 0.0})
    sol, sys_, drv = held_pinion_run(m, 1e-3)
    t = np.linspace(0, 1e-3, 400)
    e = energy(sol, sys_, drv, m, t)
    kinetic = 0.5 * sys_.mass[0, 0] * 0.05**2
    assert np.ptp(e) < 1e-5 * kinetic
    # and the gear really oscillates: the energy moves between kinetic and potential
    te = m.mesh_pair.gear.base_radius * sol.sol(t)[0]
    assert np.ptp(te) > 1e-4
    # with damping it decays
    md = model_of()
    sol, sys_, drv = held_pinion_run(md, 1e-3)
    ed = energy(sol, sys_, drv, md, t)
    assert ed[-1] < ed[0] - 0.1 * kinetic  # mesh damping ratio about 0.4 %


def test_far_teeth_as_unknowns_change_nothing(model_of):
    m = model_of()
    a = held_pinion_run(m, 5e-4)
    b = held_pinion_run(m, 5e-4, extra_teeth=3)
    t = np.linspace(0, 5e-4, 50)
    assert b[1].nk == a[1].nk + 6
    rb2 = m.mesh_pair.gear.base_radius
    motion = np.ptp(a[0].sol(t)[0]) * rb2
    # same transmission error to the integration tolerance (1e-4 um here, 0.1 % of the motion)
    assert np.max(np.abs(a[0].sol(t)[0] - b[0].sol(t)[0])) * rb2 < 1e-3 * motion


def test_rigid_limit_transmission_error_vanishes(paper_case):
    stiff = paper_case.with_values({"model.tooth.k_phi": 1.15e10, "model.contact.k_con": 3.48e9})
    s = replace(dynamic_settings(paper_case), speed_ramp=(0, 0.05), torque_ramp=(0, 0.05),
                settle=0.05, speed=1.0)
    ref = simulate(build_model(paper_case), s, 16, samples=20).ste.te
    rigid = simulate(build_model(stiff), s, 16, samples=20).ste.te
    assert np.max(np.abs(rigid)) < 2e-3 * np.max(np.abs(ref))


def test_sweep_peaks_at_the_mesh_natural_frequency(paper_case):
    """Enough joint damping (it carries the mesh mode's) for a clean, settled resonance."""
    case = paper_case.with_values({"model.tooth.c_phi": 500.0})
    s = replace(dynamic_settings(case), extra_inertia=(0.0, 100.0), rtol=1e-4, atol=1e-9)
    model = build_model(case)
    from fuzzygear.model.sweep import mesh_properties

    k, meq, _ = mesh_properties(model, s)
    w_speed = np.sqrt(k / meq) / model.pair.pinion.teeth
    from concurrent.futures import ThreadPoolExecutor

    speeds = w_speed * np.linspace(0.7, 1.3, 7)
    with ThreadPoolExecutor(2) as ex:
        res = speed_sweep(model, speeds, s, settle=10, read=2, positions=16, executor=ex,
                          rtol=1e-4, max_settle=10)
    assert res.peak_mesh_frequency == pytest.approx(res.natural_frequency, rel=0.1)
    assert res.dte_rms.max() > 1.5 * res.dte_rms[[0, -1]].max()
    assert res.peak_at_end is None
    # the default speeds bracket the same linear resonance, an odd count with one on it
    from fuzzygear.model.sweep import default_speeds

    d = default_speeds(model, s)
    assert d[0] < w_speed < d[-1] and d.size % 2 == 1
    assert d[d.size // 2] == pytest.approx(w_speed)
    # the speeds come back in their own places, whatever order they finish in
    one = speed_sweep(model, speeds[[4, 0]], s, settle=10, read=2, positions=16, rtol=1e-4,
                      max_settle=10)
    assert np.array_equal(one.dte_rms, res.dte_rms[[4, 0]])


def test_the_sweeps_integrator_agrees_with_radau_at_a_tight_tolerance(paper_case):
    """The sweep integrates with LSODA at 1e-5 (``sweep.SWEEP_METHOD``, twice as fast as Radau
    at the 1e-3 it used before): its DTE, RMS and force factor are Radau's at 1e-6 to 0.1 %."""
    from fuzzygear.model import sweep as sw

    model = build_model(paper_case)
    st = static_ste(model, 64)
    start = (st.state[0], int(st.teeth[0]), st.teeth.size, float(st.te[0]))
    om, settle, read = 250.0, 8, 1
    lsoda = speed_sweep(model, [om], DynamicSettings(), settle, read, 16, max_settle=settle)
    tight = replace(DynamicSettings(), rtol=1e-6, method="Radau")
    radau = sw._one_speed(om, model, tight, settle, read, 16, start, settle)
    for got, want in zip((lsoda.dte_pp, lsoda.dte_rms, lsoda.force_factor), radau[:3],
                         strict=True):
        assert got[0] == pytest.approx(want, rel=1e-3)
    assert lsoda.dte_pp[0] > 0.5  # a real dynamic response, not a static one


def test_segmented_settling_matches_one_window(paper_case):
    """The sweep settles on a sliding tooth window; the same run on one window over all its
    cycles (every tooth an unknown throughout) gives the same DTE and force factor."""
    from fuzzygear.model import sweep as sw
    from fuzzygear.model.dynamics import build_system

    model = build_model(paper_case)
    s0 = replace(DynamicSettings(), rtol=sw.SWEEP_RTOL)
    st = static_ste(model, 64)
    start = (st.state[0], int(st.teeth[0]), st.teeth.size, float(st.te[0]))
    om, settle, read = 400.0, 9, 1
    seg = sw._one_speed(om, model, s0, settle, read, 32, start)
    # the full window, as the sweep ran before it was segmented
    p = model.mesh_pair
    s = replace(s0, speed=om, initial_speed=om, speed_ramp=(0.0, 0.0), torque_ramp=(0.0, 0.0),
                cycles=read)
    full = build_system(model, s, -settle, read)
    assert full.n >= 1.5 * build_system(model, s, -settle, -settle + sw.SEGMENT).n
    y0 = sw._initial_state(*start[:3], full, settle, om, p, start[3])
    r = simulate(model, s, 32, t_read=settle * 2 * np.pi / p.pinion.teeth / om, y0=y0,
                 samples=10)
    te = r.ste.te * 1e3
    w = model.torque / p.gear.base_radius
    assert seg[0] == pytest.approx(np.ptp(te), rel=2e-3)
    assert seg[1] == pytest.approx(np.sqrt(np.mean((te - te.mean()) ** 2)), rel=2e-3)
    assert seg[2] == pytest.approx(r.ste.force.sum(axis=1).max() / w, rel=2e-3)


def test_carry_keeps_the_common_teeth(paper_case):
    from fuzzygear.model.dynamics import build_system, carry

    model = build_model(paper_case)
    s = DynamicSettings()
    a, b = build_system(model, s, -8.0, -4.0), build_system(model, s, -4.0, 0.0)
    rng = np.random.default_rng(1)
    y = rng.normal(size=2 * a.n)
    yb = carry(y, a, b)
    assert yb[0] == y[0] and yb[b.n] == y[a.n]  # theta2 and its speed
    # a driver tooth k in both windows keeps its angle and speed; the others of b start at
    # rest (later cycles mesh teeth of lower k)
    ka, kb = set(range(a.kmin, a.kmin + a.nk)), set(range(b.kmin, b.kmin + b.nk))
    assert ka & kb and kb - ka
    for k in ka & kb:
        i, j = 1 + k - a.kmin, 1 + k - b.kmin
        assert yb[j] == y[i] and yb[b.n + j] == y[a.n + i]
    for k in kb - ka:
        assert yb[1 + k - b.kmin] == 0.0 and yb[b.n + 1 + k - b.kmin] == 0.0
    # and back: what a and b share comes home unchanged
    back = carry(yb, b, a)
    for k in ka & kb:
        assert back[1 + k - a.kmin] == y[1 + k - a.kmin]


def test_settling_until_steady(paper_case):
    """Near its resonance the reference pair rings for tens of mesh cycles: after a fixed short
    settling the TE read still drifts from cycle to cycle; settling on until a segment repeats
    itself brings the drift under 2 % (and says how long it took). Read over one cycle the
    drift cannot be told (NaN)."""
    from fuzzygear.model import sweep as sw

    model = build_model(paper_case)
    s0 = replace(DynamicSettings(), rtol=sw.SWEEP_RTOL)
    st = static_ste(model, 64)
    start = (st.state[0], int(st.teeth[0]), st.teeth.size, float(st.te[0]))
    fixed = sw._one_speed(400.0, model, s0, 8, 2, 32, start)
    auto = sw._one_speed(400.0, model, s0, 8, 2, 32, start, 200)
    assert fixed[4] > 0.05 and fixed[5] == 8
    assert auto[4] < 0.02 and 8 < auto[5] < 200 and (auto[5] - 8) % sw.SEGMENT == 0
    assert np.isnan(sw._one_speed(400.0, model, s0, 1, 1, 32, start)[4])


def test_the_tangent_stiffness_is_the_mean_te_s_slope_with_a_relief():
    """``tangent_stiffness`` predicts the change of each position's TE over a load step four
    times its own difference's (within 2 %), on a pair whose 4 um tip relief makes the secant
    W / TE 25 % softer than the mesh's slope."""
    from fuzzygear.case import load_case
    from fuzzygear.model.sweep import tangent_stiffness

    from .conftest import PAPER

    model = build_model(load_case(PAPER.parent.parent / "validation/cases/ref_relief4.toml"))
    k = tangent_stiffness(model, 32)
    w = model.torque / model.mesh_pair.gear.base_radius
    lo, hi = (static_ste(replace(model, torque=model.torque * f), 32).te for f in (0.8, 1.2))
    assert np.mean(0.4 * w / (hi - lo)) == pytest.approx(k, rel=0.02)
    assert np.mean(w / static_ste(model, 32).te) < 0.8 * k
