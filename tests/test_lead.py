"""Lead modifications and deviations, their ISO 1328-1 evaluation and tolerances, and the
misalignment's separation, against closed forms and numbers worked by hand."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fuzzygear.errors import InputError
from fuzzygear.geometry.lead import (
    LeadSpec,
    Misalignment,
    check_lead_depth,
    evaluation_range,
    helix_deviations,
)
from fuzzygear.geometry.tolerance import iso1328_helix_tolerances

B = 40.0
Z = np.linspace(-0.5 * B, 0.5 * B, 801)


@settings(max_examples=30, deadline=None)
@given(c=st.floats(1e-4, 0.05), z=st.floats(-0.5 * B, 0.5 * B))
def test_crowning_is_a_symmetric_parabola_deepest_at_the_face_ends(c, z):
    lead = LeadSpec(B, crowning=c).lead
    assert lead(z) == pytest.approx(lead(-z), rel=1e-14, abs=1e-18)
    assert lead(z) == pytest.approx(-c * (2 * z / B) ** 2, rel=1e-14, abs=1e-18)
    assert lead(0.5 * B) == pytest.approx(-c) and lead(-0.5 * B) == pytest.approx(-c)
    assert lead(0.25 * B) == pytest.approx(-0.25 * c)  # a quarter of the depth halfway out


@pytest.mark.parametrize("shape,halfway", [("linear", 0.5), ("parabolic", 0.25)])
def test_an_end_relief_reaches_its_depth_at_its_end_only(shape, halfway):
    ii = LeadSpec(B, end_relief_ii=0.01, end_relief_length_ii=8.0, end_relief_shape_ii=shape)
    assert ii.lead(0.5 * B) == pytest.approx(-0.01)
    assert ii.lead(0.5 * B - 4.0) == pytest.approx(-halfway * 0.01)
    assert np.all(ii.lead(Z[Z <= 0.5 * B - 8.0]) == 0.0)
    # the same relief at end I is its mirror image
    i = LeadSpec(B, end_relief_i=0.01, end_relief_length_i=8.0, end_relief_shape_i=shape)
    assert np.allclose(i.lead(Z), ii.lead(-Z), rtol=1e-14, atol=0)


def test_helix_slope_and_the_deviations_iso1328_evaluates():
    m = 3.0
    lo, hi = evaluation_range(B, m)
    assert (lo, hi) == (-0.5 * B + 2.0, 0.5 * B - 2.0)  # 5 % of 40 mm is less than m = 3
    assert evaluation_range(100.0, 3.0) == (-47.0, 47.0)  # one module is less than 5 mm
    slope = LeadSpec(B, slope_deviation=0.012)
    assert slope.lead(0.5 * B) == pytest.approx(0.006) and slope.lead(-0.5 * B) == -0.006
    dev = helix_deviations(Z, slope.lead(Z), B, m)
    # over L_beta = 36 mm the line rises 0.012 * 36 / 40; no form, total = slope
    assert dev["f_Hbeta"] == pytest.approx(0.012 * 36.0 / 40.0, rel=1e-12)
    assert dev["f_fbeta"] == pytest.approx(0.0, abs=1e-15)
    assert dev["F_beta"] == pytest.approx(dev["f_Hbeta"], rel=1e-12)
    # a crowning: no slope, form = total = C (L_beta / b)^2
    crown = LeadSpec(B, crowning=0.01)
    dev = helix_deviations(Z, crown.lead(Z), B, m)
    assert dev["f_Hbeta"] == pytest.approx(0.0, abs=1e-15)
    assert dev["F_beta"] == pytest.approx(0.01 * (36.0 / 40.0) ** 2, rel=1e-12)
    assert dev["f_fbeta"] == pytest.approx(dev["F_beta"], rel=1e-12)
    # a sinusoidal form deviation of amplitude A spans 2 A; its period puts a crest in the
    # middle of the face (b / 2 is 20.25 periods), so it is even and has no mean slope
    z = np.linspace(-0.5 * B, 0.5 * B, 40001)
    wave = LeadSpec(B, form_amplitude=0.002, form_period=20.0 / 20.25)
    dev = helix_deviations(z, wave.lead(z), B, m)
    assert dev["f_fbeta"] == pytest.approx(0.004, rel=1e-6)
    assert abs(dev["f_Hbeta"]) < 1e-15


def test_iso1328_helix_tolerances_against_the_formulas_worked_by_hand():
    # m 3, z 50, spur (d 150 mm), b 30 mm, class A6 (step sqrt 2):
    # f_HbetaT = (0.05 sqrt(150) + 0.35 sqrt(30) + 4) 1.41421 = 6.52940 x 1.41421 = 9.23397
    # f_fbetaT = (0.07 sqrt(150) + 0.45 sqrt(30) + 4) 1.41421 = 7.32207 x 1.41421 = 10.35498
    # F_betaT = sqrt(9.23397^2 + 10.35498^2) = 13.8741; rounded: 9.0 (to 0.5), 10.0, 14.0
    raw = iso1328_helix_tolerances(6, 3.0, 50, 30.0, rounded=False)
    for k, v in {"f_HbetaT": 9.23397, "f_fbetaT": 10.35498, "F_betaT": 13.8741}.items():
        assert raw[k] == pytest.approx(v, abs=2e-4), k
    assert iso1328_helix_tolerances(6, 3.0, 50, 30.0) == {"f_HbetaT": 9.0, "f_fbetaT": 10.0,
                                                          "F_betaT": 14.0}
    # m_n 2, z 30, beta 20 deg (d = 60 / cos 20 = 63.851 mm), b 20 mm, class A8 (2 sqrt 2):
    # f_HbetaT = (0.39953 + 1.56525 + 4) 2.82843 = 16.8710, f_fbetaT = 6.57181 x 2.82843 =
    # 18.5879, F_betaT = 25.1026; rounded 17.0, 19.0, 25.0
    beta = np.radians(20.0)
    raw = iso1328_helix_tolerances(8, 2.0, 30, 20.0, beta, rounded=False)
    for k, v in {"f_HbetaT": 16.8710, "f_fbetaT": 18.5879, "F_betaT": 25.1026}.items():
        assert raw[k] == pytest.approx(v, abs=2e-4), k
    assert iso1328_helix_tolerances(8, 2.0, 30, 20.0, beta) == {
        "f_HbetaT": 17.0, "f_fbetaT": 19.0, "F_betaT": 25.0}
    for bad in ((0, 3.0, 50, 30.0), (6, 3.0, 50, 3.0), (6, 3.0, 50, 1500.0)):
        with pytest.raises(InputError, match="A1 to A11|4 <= b <= 1200"):
            iso1328_helix_tolerances(*bad)


def test_a_lead_modification_deeper_than_the_tooth_is_refused(model_of):
    from fuzzygear.geometry.flank import active_rolls

    pair = model_of().pair
    s_active, _ = active_rolls(pair, "pinion")
    g = pair.pinion
    check_lead_depth(LeadSpec(g.face_width, crowning=0.02, name="geometry.pinion"), g,
                     s_active)
    with pytest.raises(InputError, match="deeper than the tooth") as err:
        check_lead_depth(LeadSpec(g.face_width, crowning=1.0, name="geometry.pinion"), g,
                         s_active)
    assert err.value.field == "geometry.pinion.crowning"
    # each within its bound, together too deep at face end II
    big = LeadSpec(g.face_width, end_relief_ii=0.45, end_relief_length_ii=5.0,
                   slope_modification=-0.8, name="geometry.pinion")
    with pytest.raises(InputError, match="together") as err:
        check_lead_depth(big, g, s_active)
    assert err.value.field == "geometry.pinion"


@pytest.mark.parametrize("kw,field,what", [
    ({"crowning": -0.01}, "crowning", ">= 0"),
    ({"end_relief_i": 0.01, "end_relief_length_i": 21.0}, "end_relief_length_i", "half"),
    ({"end_relief_ii": 0.01, "end_relief_length_ii": 0.0}, "end_relief_length_ii", "half"),
    ({"end_relief_shape_ii": "arc"}, "end_relief_shape_ii", "one of"),
    ({"form_amplitude": 0.001, "form_period": 0.0}, "form_period", "> 0"),
    ({"slope_deviation": np.nan}, "slope_deviation", "finite"),
])
def test_impossible_lead_modifications_are_refused_naming_the_field(kw, field, what):
    with pytest.raises(InputError, match=what) as err:
        LeadSpec(B, name="geometry.gear", **kw)
    assert err.value.field == f"geometry.gear.{field}"
    with pytest.raises(InputError) as err:
        LeadSpec(0.0)
    assert err.value.field == "geometry.gear.face_width"


def test_misalignment_separates_the_flanks_along_the_line_of_action(model_of):
    pair = model_of().pair
    aw, b = pair.operating_pressure_angle, pair.pinion.face_width
    mis = Misalignment(b, aw, f_ma=0.01)
    assert mis.separation(0.5 * b) == pytest.approx(0.005)
    assert mis.separation(-0.5 * b) == pytest.approx(-0.005) and mis.separation(0.0) == 0.0
    # the gear's axis tilted: project its offset at end II on the line of action T1 -> T2
    rb1, rb2, a = pair.pinion.base_radius, pair.gear.base_radius, pair.centre_distance
    t1 = rb1 * np.array([np.cos(-aw), np.sin(-aw)])
    t2 = np.array([a, 0.0]) + rb2 * np.array([np.cos(np.pi - aw), np.sin(np.pi - aw)])
    line = (t2 - t1) / np.linalg.norm(t2 - t1)
    for delta, beta in ((0.02, 0.0), (0.0, 0.02), (0.013, -0.007)):
        tilt = Misalignment(b, aw, f_sigma_beta=beta, f_sigma_delta=delta)
        assert tilt.in_plane_of_action == pytest.approx(np.dot([delta, beta], line), rel=1e-12)
    # the in-plane deviation counts tan(alpha_wt) times the one across the axes' plane
    ratio = Misalignment(b, aw, f_sigma_delta=0.01).in_plane_of_action / Misalignment(
        b, aw, f_sigma_beta=0.01).in_plane_of_action
    assert ratio == pytest.approx(np.tan(aw), rel=1e-13)
    with pytest.raises(InputError) as err:
        Misalignment(b, aw, f_ma=np.inf)
    assert err.value.field == "geometry.misalignment.f_ma"
