"""Flank modifications and deviations: kinematic TE of rigid teeth against geometry's closed
forms, tip relief against the loaded STE, the static and dynamic solvers agreeing, bad keys."""

import numpy as np
import pytest

from fuzzygear.case import CaseConfig, build_model, validate
from fuzzygear.errors import InputError
from fuzzygear.geometry.flank import active_rolls, relief
from fuzzygear.model import static_ste

ALPHA = np.radians(20.0)


def case_with(paper_case, rigid=False, **geometry):
    """The paper case with geometry keys set (``pinion__x`` for geometry.pinion.x)."""
    d = paper_case.model_dump()
    if rigid:  # teeth a hundred times stiffer than the paper's, a light load: 2e-4 um deflection
        d["model"]["tooth"]["k_phi"] = d["model"]["contact"]["k_con"] = 1e9
        d["load"]["torque"] = 1e3
    for key, v in geometry.items():
        side, _, leaf = key.rpartition("__")
        (d["geometry"][side] if side else d["geometry"])[leaf] = v
    return validate(CaseConfig, d)


def test_zero_modifications_are_the_exact_involutes(paper_case):
    zero = build_model(case_with(paper_case, tip_relief=0.0, pinion__runout=0.0))
    assert zero.flanks is None
    a = static_ste(build_model(paper_case)).ste_um
    assert np.array_equal(static_ste(zero).ste_um, a)
    # three mesh cycles of perfect teeth repeat the one
    three = static_ste(build_model(paper_case), cycles=3).ste_um.reshape(3, -1)
    assert np.abs(three - a).max() < 1e-9


def test_pitch_deviation_shifts_the_kinematic_te_during_that_tooth_s_mesh(paper_case):
    # tooth 0 of the pinion stands proud by f (f_pt,0 = f, f_pt,1 = -f): along the line of
    # action that is f cos(alpha); rigid teeth, so the proud tooth carries the load alone for
    # its whole mesh (cycle ratios 0 to eps_alpha) and the TE drops by that much
    f = 0.004
    pitch = [f, -f] + [0.0] * 48
    case = case_with(paper_case, rigid=True, pinion__pitch_deviations=pitch)
    res = static_ste(build_model(case), 32, cycles=3)
    c, te = res.cycle_ratio, res.ste_um
    pair = build_model(case).pair
    during = (c > 0.2) & (c < pair.contact_ratio - 0.2)
    after = c > pair.contact_ratio + 0.3
    drop = te[after].mean() - te[during].mean()
    assert drop == pytest.approx(1e3 * f * np.cos(ALPHA), rel=2e-3)
    assert np.ptp(te[during]) < 1e-3 * drop and np.ptp(te[after]) < 1e-3 * drop
    # the tooth numbers in contact say which tooth that is
    driver, _ = res.tooth_numbers()
    loaded = [set(driver[i][res.force[i] > 0]) for i in np.flatnonzero(during)]
    assert all(s == {0} for s in loaded)


def test_runout_gives_a_once_per_revolution_te_of_the_eccentricity(paper_case):
    # the gear's geometric centre off its axis by e at phase phi: the contact sees the centre's
    # displacement projected on the line of action, so TE = e cos(angle of the eccentricity
    # from the line of action's normal): amplitude e, once per gear revolution
    e, phi = 0.01, 0.3
    case = case_with(paper_case, rigid=True, gear__runout=e, gear__runout_phase=phi)
    model = build_model(case)
    res = static_ste(model, 8, cycles=50)
    p = model.pair
    th2 = res.theta2 - 2 * np.pi * res.mesh_cycle / p.gear.teeth  # the gear's own angle
    angle = th2 + np.pi + p.gear_phase + phi  # of the eccentricity, in the world frame
    los = np.pi / 2 - p.operating_pressure_angle  # the line of action's direction
    expected = 1e3 * e * np.cos(angle - los)
    te = res.ste_um - res.ste_um.mean()
    assert np.abs(te - expected).max() < 0.01 * 1e3 * e
    fit = np.linalg.lstsq(np.c_[np.cos(th2), np.sin(th2)], te, rcond=None)[0]
    assert np.hypot(*fit) == pytest.approx(1e3 * e, rel=2e-3)


def test_runout_under_a_reversed_torque_acts_along_the_back_line_of_action(paper_case):
    """Coast side: a reversed torque loads the back flanks, whose line of action is the drive
    one mirrored about the line of centres (direction pi/2 + alpha instead of pi/2 - alpha),
    so the same eccentricity gives TE = e cos(angle - (pi/2 + alpha)). Before, a reversed
    torque with any pitch deviation or runout never converged: the first guess put the drive
    flanks in contact, and a stiff contact's Newton step could land on the separation."""
    e, phi = 0.01, 0.3
    case = case_with(paper_case, rigid=True, gear__runout=e, gear__runout_phase=phi)
    model = build_model(case.with_values({"load.torque": -1e3}))
    res = static_ste(model, 8, cycles=50)
    assert np.all(res.force == 0) and np.all(res.back_force.sum(axis=1) > 0)
    p = model.pair
    th2 = res.theta2 - 2 * np.pi * res.mesh_cycle / p.gear.teeth
    angle = th2 + np.pi + p.gear_phase + phi
    expected = 1e3 * e * np.cos(angle - (np.pi / 2 + p.operating_pressure_angle))
    assert np.abs(res.ste_um - res.ste_um.mean() - expected).max() < 0.01 * 1e3 * e


def test_zero_torque_with_proud_flanks_is_refused_naming_the_torque(paper_case):
    """At no load a flank standing proud leaves the gear free anywhere in the backlash (no
    unique equilibrium): refused in one line, where exact or relieved flanks rest where the
    drive flanks touch, TE = 0."""
    for proud in ({"gear__runout": 0.01}, {"pitch_deviation_random": 0.005, "pitch_seed": 1}):
        model = build_model(case_with(paper_case, **proud).with_values({"load.torque": 0.0}))
        with pytest.raises(InputError, match="load.torque: 0 with flanks that stand proud"):
            static_ste(model, 8)
    relieved = case_with(paper_case, tip_relief=0.01).with_values({"load.torque": 0.0})
    assert np.all(static_ste(build_model(relieved), 8).ste_um == 0.0)


def test_profile_slope_deviation_gives_the_kinematic_sawtooth(paper_case):
    # a pinion slope deviation f_Halpha: plus material f (s - s_mid) / L_alpha along the roll
    # length s; with rigid teeth the pair standing proudest carries, so TE = -max over the
    # pairs on the path of that plus material, at s = s_start + (c + k) p_b
    f = 0.005
    case = case_with(paper_case, rigid=True, pinion__profile_slope_deviation=f)
    model = build_model(case)
    res = static_ste(model, 64)
    pair = model.pair
    (sa, se), _ = active_rolls(pair, "pinion")
    rigid = static_ste(build_model(case_with(paper_case, rigid=True)), 64).ste_um
    plus = []
    for c in res.cycle_ratio:
        s = pair.start_of_contact + (c + np.arange(-1, 3)) * pair.base_pitch
        on = (s >= sa) & (s <= se)
        plus.append((f * ((s[on] - sa) / (se - sa) - 0.5)).max())
    expected = rigid - 1e3 * np.array(plus)
    # where flanks carry, the closed form holds; the proud tip of the pair leaving keeps
    # touching past the end of the path on its corner for a while (extended contact, which the
    # closed form leaves out)
    flank = np.all((res.kind == 1) | (res.force == 0), axis=1)
    assert flank.sum() > 0.8 * flank.size
    assert np.abs(res.ste_um - expected)[flank].max() < 1e-3 * 1e3 * f
    assert np.all(res.ste_um[~flank] < expected[~flank])


def test_tip_relief_lowers_the_peak_to_peak_ste(paper_case):
    # relief on both gears of about half the single-pair deflection each (the loaded STE's
    # single-pair excess over the two-pair zone is 1.4 um): the load passes smoothly from
    # pair to pair
    base = static_ste(build_model(paper_case)).summary()["peak_to_peak"]
    relieved = static_ste(build_model(case_with(paper_case, tip_relief=0.002)))
    pp = relieved.summary()["peak_to_peak"]
    assert pp < base / 2
    # and too much relief makes it worse again (the Harris map's other side)
    over = static_ste(build_model(case_with(paper_case, tip_relief=0.008)))
    assert over.summary()["peak_to_peak"] > base


def test_relief_shapes_meet_their_ends():
    x = np.linspace(0.0, 2.0, 5)
    for shape in ("linear", "parabolic", "arc"):
        r = relief(x, 2.0, 0.01, shape)
        assert r[0] == 0.0 and r[-1] == pytest.approx(0.01) and np.all(np.diff(r) > 0)
    arc = relief(np.array([0.0, 1e-4]), 2.0, 0.01, "arc")
    assert arc[1] < 1e-8  # tangent to the involute where it starts


def test_dynamic_solver_sees_the_same_deviations(paper_case):
    from fuzzygear.case import dynamic_settings
    from fuzzygear.model.dynamics import simulate

    case = case_with(paper_case, tip_relief=0.003, pinion__pitch_deviations=[0.004, -0.004]
                     + [0.0] * 48)
    model = build_model(case)
    st = static_ste(model, 16)
    dy = simulate(model, dynamic_settings(case), 16).ste
    assert np.abs(st.ste_um - dy.ste_um).max() < 1e-3
    # the same teeth numbers for the same pairs (the dynamic window holds one tooth more)
    common = np.intersect1d(st.teeth, dy.teeth)
    a = st.tooth_numbers()[0][:, np.searchsorted(st.teeth, common)]
    b = dy.tooth_numbers()[0][:, np.searchsorted(dy.teeth, common)]
    assert np.array_equal(a, b)


BAD = {
    "negative relief": ({"tip_relief": -0.001}, "geometry.tip_relief"),
    "relief longer than the active profile": (
        {"pinion__tip_relief": 0.002, "pinion__tip_relief_start": 140.0},
        "geometry.pinion.tip_relief_start: must lie on the active profile"),
    "pitch list of the wrong length": ({"gear__pitch_deviations": [0.0] * 49},
                                       "geometry.gear.pitch_deviations: needs one value"),
    "pitch list that does not close": ({"gear__pitch_deviations": [0.001] + [0.0] * 49},
                                       "must sum to zero"),
    "unknown relief shape": ({"tip_relief": 0.002, "tip_relief_shape": "cubic"},
                             "geometry.tip_relief_shape"),
}


@pytest.mark.parametrize("name", BAD)
def test_bad_flank_values_are_refused_naming_the_key(paper_case, name):
    keys, message = BAD[name]
    with pytest.raises(InputError) as err:
        build_model(case_with(paper_case, **keys))
    assert message in str(err.value) and "\n" not in str(err.value)


def test_revolution_spectrum_puts_each_gear_s_runout_at_its_order():
    # z 20/40: the hunting period is lcm = 40 mesh cycles, two pinion revolutions; the gear's
    # runout turns once per gear revolution (order z1/z2 = 0.5 of the pinion), the pinion's
    # once per pinion revolution (order 1); rigid teeth, so each line is its eccentricity
    from fuzzygear.case import load_case, solver_cycles
    from fuzzygear.model.spectrum import ste_spectrum

    from .conftest import ROOT

    base = load_case(ROOT / "validation" / "cases" / "m2_z20_40.toml")
    d = base.model_dump()
    d["model"]["tooth"]["k_phi"] = d["model"]["contact"]["k_con"] = 1e9
    d["model"]["body"]["compliance"] = False
    d["load"]["torque"] = 1e3
    d["solver"]["cycles"] = "revolution"
    d["geometry"]["pinion"]["runout"], d["geometry"]["gear"]["runout"] = 0.002, 0.005
    case = validate(CaseConfig, d)
    assert solver_cycles(case) == 40
    res = static_ste(build_model(case), 16, cycles=solver_cycles(case))
    sp = ste_spectrum(res)
    assert sp.at(0.5) == pytest.approx(5.0, rel=5e-3)
    assert sp.at(1.0) == pytest.approx(2.0, rel=5e-3)
    # the mesh harmonics are those of one cycle of perfect teeth
    d["geometry"]["pinion"]["runout"] = d["geometry"]["gear"]["runout"] = 0.0
    one = static_ste(build_model(validate(CaseConfig, d)), 16).ste_um
    first = 2 * np.abs(np.fft.rfft(one - one.mean())[1]) / one.size
    assert sp.at(20.0) == pytest.approx(first, rel=0.02)


def test_iso1328_tolerances_against_the_formulas_worked_by_hand():
    from fuzzygear.geometry.tolerance import iso1328_tolerances

    # m 3, z 50 (d 150 mm), class A6: step sqrt(2); e.g. f_pT = (0.15 + 1.2 + 5) 1.41421
    raw = iso1328_tolerances(6, 3.0, 50, rounded=False)
    hand = {"f_pT": 8.98026, "F_pT": 29.8910, "f_HalphaT": 7.56604, "f_falphaT": 9.40452,
            "F_alphaT": 12.0702, "F_rT": 26.9019}
    for k, v in hand.items():
        assert raw[k] == pytest.approx(v, abs=2e-4), k
    assert iso1328_tolerances(6, 3.0, 50) == {"f_pT": 9.0, "F_pT": 30.0, "f_HalphaT": 7.5,
                                              "f_falphaT": 9.5, "F_alphaT": 12.0, "F_rT": 27.0}
    # m 2, z 20 (d 40 mm), class A8: step 2 sqrt(2); F_pT = (0.08 + 0.55 sqrt(40) + 1.4 + 12) x
    raw = iso1328_tolerances(8, 2.0, 20, rounded=False)
    hand = {"f_pT": 16.5180, "F_pT": 47.9660, "f_HalphaT": 13.6896, "f_falphaT": 17.2534,
            "F_alphaT": 22.0246, "F_rT": 43.1694}
    for k, v in hand.items():
        assert raw[k] == pytest.approx(v, abs=2e-4), k
    # one class is a factor sqrt(2)
    assert iso1328_tolerances(7, 2.0, 20, rounded=False)["f_pT"] * 2**0.5 == pytest.approx(
        raw["f_pT"])
    for bad in (0, 12):
        with pytest.raises(InputError, match="A1 to A11"):
            iso1328_tolerances(bad, 3.0, 50)


def test_harris_map_has_its_minimum_near_the_design_torque(paper_case):
    # a tip relief on both gears equal to the single-pair deflection at the design torque (the
    # largest STE of the unrelieved pair) smooths the mesh at about that torque
    from fuzzygear.analysis.harris import harris_map

    single = 1e-3 * static_ste(build_model(paper_case)).ste_um.max()
    design = paper_case.load.torque
    torques = design * np.linspace(0.5, 1.6, 23)
    hm = harris_map(paper_case, torques, [0.0, single])
    assert 0.8 * design <= hm.best_torque(1) <= 1.3 * design
    at = np.argmin(np.abs(torques - design))
    factor = hm.peak_to_peak_um[0, at] / hm.peak_to_peak_um[1, at]
    assert factor > 3  # 3.9 on the reference case
    assert np.all(np.diff(hm.peak_to_peak_um[0]) > 0)  # unrelieved: grows with the load


def _study_file(tmp_path, parameters):
    from .conftest import PAPER

    text = PAPER.read_text()
    head, rest = text.split("[fuzzy]", 1)
    study = rest[rest.index("[study]"):]
    path = tmp_path / "tol.toml"
    path.write_text(head + '[fuzzy]\nlevels = 2\npoints = 3\n' + parameters + "\n" + study)
    return path


def test_a_tolerance_class_bands_a_fuzzy_deviation(tmp_path):
    from fuzzygear.case.study import load_study
    from fuzzygear.geometry.tolerance import iso1328_tolerances

    cfg = load_study(_study_file(tmp_path, '[fuzzy.parameters."geometry.gear.runout"]\n'
                                 'tolerance_class = 6\n'
                                 '[fuzzy.parameters."geometry.pinion.profile_slope_deviation"]\n'
                                 'tolerance_class = 7\n'))
    nums = cfg.fuzzy_numbers()
    fr = iso1328_tolerances(6, 3.0, 50)["F_rT"]
    fh = iso1328_tolerances(7, 3.0, 50)["f_HalphaT"]
    # runout: the eccentricity of a radial runout F_r is F_r / 2; slope: +-f_HalphaT
    assert nums["geometry.gear.runout"].support == pytest.approx((0.0, 0.5e-3 * fr))
    assert nums["geometry.pinion.profile_slope_deviation"].support == pytest.approx(
        (-1e-3 * fh, 1e-3 * fh))
    assert nums["geometry.gear.runout"].modal == 0.0
    for text, message in (
            ('[fuzzy.parameters."geometry.gear.runout"]\ntolerance_class = 12\n', "A1 to A11"),
            ('[fuzzy.parameters."geometry.backlash"]\ntolerance_class = 6\n',
             "a tolerance class bounds")):
        with pytest.raises(InputError, match=message):
            load_study(_study_file(tmp_path, text))


def test_fe_outline_carries_the_same_plus_material(paper_case):
    # the FE builder's flanks are the involute moved along its normal by the plus material the
    # model uses: at the tip by -C_a (inward, towards the tooth's centre line), a proud tooth's
    # "+" flank out and its "-" flank in by its pitch position
    from fuzzygear.fem.mesh import modified_sides

    pitch = [0.004, -0.004] + [0.0] * 48
    model = build_model(case_with(paper_case, tip_relief=0.003, pinion__pitch_deviations=pitch))
    g, f = model.pair.pinion, model.flanks[0]
    assert modified_sides(g, None, lambda k: k) is None
    sides = modified_sides(g, f, lambda k: k, n_flank=40)
    nominal = g.flank_points(40)
    tip_plus, tip_minus = sides[5][0][-1], sides[5][1][-1]  # an undisplaced tooth's tips
    moved = tip_plus - nominal[-1]
    assert np.linalg.norm(moved) == pytest.approx(0.003 - f.pitch[5], rel=1e-6)
    polar = np.arctan2(*tip_plus[::-1]) - np.arctan2(*nominal[-1][::-1])
    assert polar < 0  # inward
    assert np.allclose(tip_minus, tip_plus, atol=2 * abs(f.pitch[5]))
    # tooth 0 stands proud: its "+" side moves out by its pitch position more than tooth 5's
    mid = 20
    d0 = np.linalg.norm(sides[0][0][20 + mid] - sides[5][0][20 + mid])
    assert d0 == pytest.approx(f.pitch[0] - f.pitch[5], rel=1e-6)


def test_pitch_deviations_within_a_class_meet_both_pitch_tolerances():
    from fuzzygear.geometry.tolerance import iso1328_tolerances, pitch_deviations_within

    for cls, m, z in ((6, 3.0, 50), (4, 2.0, 20), (9, 5.0, 31)):
        tol = iso1328_tolerances(cls, m, z)
        f = 1e3 * np.array(pitch_deviations_within(cls, m, z, seed=cls))
        assert f.size == z and abs(f.sum()) < 1e-9
        assert np.abs(f).max() <= tol["f_pT"] + 1e-9
        assert np.ptp(np.cumsum(f)) <= tol["F_pT"] + 1e-9


def test_solver_cycles_is_for_the_static_solver(paper_case):
    d = paper_case.model_dump()
    d["solver"]["cycles"], d["solver"]["kind"] = 3, "dynamic"
    with pytest.raises(InputError, match="solver.cycles: the dynamic solver"):
        validate(CaseConfig, d)
    d["solver"]["cycles"] = 0
    d["solver"]["kind"] = "static"
    with pytest.raises(InputError, match="solver.cycles"):
        validate(CaseConfig, d)
