"""Helical pairs against closed forms (ISO 21771, ISO 6336-1) and, at helix angle 0, against
the spur objects bit for bit; refusal of impossible helices."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fuzzygear.errors import InputError
from fuzzygear.geometry.helical import HelicalGear, HelicalPair

A20 = np.radians(20.0)


def helical(z, beta, hand, m=3.0, b=30.0, x=0.0, name="geometry.gear"):
    r = 0.5 * m * z / np.cos(beta)
    return HelicalGear(z, m, A20, r + m * (1.0 + x), r - m * (1.25 - x), b, beta, hand, x,
                       0.0, 0.38 * m, name)


def pair(beta, z1=21, z2=43, b=30.0, hand="right"):
    other = {"right": "left", "left": "right", None: None}[hand]
    p = helical(z1, beta, hand, b=b, name="geometry.pinion")
    g = helical(z2, beta, other, b=b)
    return HelicalPair(p, g, 0.5 * 3.0 * (z1 + z2) / np.cos(beta))


def test_the_spur_limit_is_the_spur_pair_bit_for_bit(model_of):
    spur = model_of().pair
    made = []
    for g in (spur.pinion, spur.gear):
        h = HelicalGear(g.teeth, g.module, g.pressure_angle, g.tip_radius, g.root_radius,
                        g.face_width, 0.0, None, g.profile_shift, g.thinning, g.fillet_radius,
                        g.name)
        assert h.transverse == g  # every field, exactly
        made.append(h)
    hp = HelicalPair(*made, spur.centre_distance)
    for name in ("rb_sum", "operating_pressure_angle", "base_pitch", "line_of_action_length",
                 "start_of_contact", "end_of_contact", "path_of_contact", "contact_ratio",
                 "backlash", "gear_phase", "pinion_angle_at_start"):
        assert getattr(hp.transverse, name) == getattr(spur, name), name
    assert hp.overlap_ratio == 0.0 and hp.base_helix_angle == 0.0
    assert hp.total_contact_ratio == spur.contact_ratio
    # the lines are the face width long, one per pair in contact (eps_alpha 1.755 here)
    c = np.array([0.1, 0.5, 0.7, 0.9])
    pairs = np.where(c < spur.contact_ratio - 1.0, 2, 1)
    assert np.array_equal(hp.contact_line_length(c), spur.pinion.face_width * pairs)
    r = hp.roll_lengths(c, 5.0)
    assert np.array_equal(r.pinion, spur.start_of_contact + c * spur.base_pitch)


def test_transverse_quantities_and_base_helix_angle_closed_forms():
    beta = np.radians(22.5)
    hp = pair(beta)
    g = hp.pinion
    an, at, bb = A20, g.transverse_pressure_angle, g.base_helix_angle
    assert g.transverse_module == pytest.approx(3.0 / np.cos(beta), rel=1e-15)
    assert np.tan(at) == pytest.approx(np.tan(an) / np.cos(beta), rel=1e-14)
    # three forms of beta_b (ISO 21771 eqs. (11)-(13))
    assert np.sin(bb) == pytest.approx(np.sin(beta) * np.cos(an), rel=1e-14)
    assert np.tan(bb) == pytest.approx(np.tan(beta) * np.cos(at), rel=1e-14)
    assert np.cos(bb) == pytest.approx(np.sin(an) / np.sin(at), rel=1e-14)
    assert hp.transverse_base_pitch * np.cos(bb) == pytest.approx(hp.normal_base_pitch,
                                                                   rel=1e-14)
    # the profile shift moves the rack by x_n m_n in both sections
    s = helical(30, beta, "left", x=0.4)
    assert s.transverse.profile_shift * s.transverse.module == pytest.approx(0.4 * 3.0)
    # the lead and the axial pitch: z axial pitches make one lead
    assert g.lead == pytest.approx(g.teeth * g.axial_pitch, rel=1e-14)
    assert np.tan(hp.operating_helix_angle) == pytest.approx(
        np.tan(beta) * hp.transverse.working_pitch_radii[0] / g.pitch_radius, rel=1e-13)


def test_overlap_ratio_and_the_mean_contact_line_length():
    beta = np.radians(15.0)
    hp = pair(beta, b=40.0)
    assert hp.overlap_ratio == pytest.approx(40.0 * np.sin(beta) / (np.pi * 3.0), rel=1e-15)
    # eps_beta is also the face's spread of a line along the path in base pitches
    spread = hp.face_width * np.tan(hp.base_helix_angle)
    assert hp.overlap_ratio == pytest.approx(spread / hp.transverse_base_pitch, rel=1e-13)
    # the mean by averaging the position function over a cycle (piecewise linear: the
    # midpoint rule on 40000 points is good to 1e-8 here)
    c = (np.arange(40000) + 0.5) / 40000
    mean = hp.contact_line_length(c).mean()
    iso = hp.face_width * hp.transverse_contact_ratio / np.cos(hp.base_helix_angle)
    assert hp.mean_contact_line_length == pytest.approx(iso, rel=1e-15)
    assert mean == pytest.approx(iso, rel=1e-8)
    # periodic in the cycle ratio, and the same for either hand
    assert np.allclose(hp.contact_line_length(c + 3.0), hp.contact_line_length(c), rtol=1e-12)
    left = pair(beta, b=40.0, hand="left")
    assert np.allclose(left.contact_line_length(c), hp.contact_line_length(c), rtol=1e-12)


@pytest.mark.parametrize("overlap", [1.0, 2.0])
def test_a_whole_overlap_ratio_keeps_the_contact_lines_constant(overlap):
    beta = np.radians(18.0)
    b = overlap * np.pi * 3.0 / np.sin(beta)
    hp = pair(beta, b=b)
    assert hp.overlap_ratio == pytest.approx(overlap, rel=1e-14)
    length = hp.contact_line_length(np.linspace(0.0, 1.0, 997))
    assert np.ptp(length) < 1e-11 * length.mean()
    assert length.mean() == pytest.approx(hp.mean_contact_line_length, rel=1e-12)
    # and a fractional one does not
    off = pair(beta, b=0.3 * b).contact_line_length(np.linspace(0.0, 1.0, 997))
    assert np.ptp(off) > 0.05 * off.mean()


@settings(max_examples=25, deadline=None)
@given(beta_deg=st.floats(1.0, 40.0), b=st.floats(5.0, 80.0))
def test_the_mean_contact_line_length_for_any_helix_and_face(beta_deg, b):
    hp = pair(np.radians(beta_deg), b=b)
    c = (np.arange(8000) + 0.5) / 8000
    assert hp.contact_line_length(c).mean() == pytest.approx(hp.mean_contact_line_length,
                                                             rel=1e-6)


def test_the_roll_length_across_the_face_follows_the_twist_of_the_tooth():
    from fuzzygear.fem.mesh3d import twist_rate

    beta = np.radians(20.0)
    hp = pair(beta)
    z = np.linspace(-15.0, 15.0, 7)
    shift = hp.roll_lengths(0.3, z).pinion - hp.roll_lengths(0.3, 0.0).pinion
    # the right-hand pinion's section at z is turned by z tan(beta) / r (fem.mesh3d's twist);
    # turned forward by d, its contact moves r_b d along its roll length
    rb = hp.pinion.base_radius
    assert np.allclose(shift, rb * twist_rate(hp.pinion.transverse, beta) * z, rtol=1e-13)
    left = pair(beta, hand="left")
    assert np.allclose(left.roll_lengths(0.3, z).pinion - left.roll_lengths(0.3, 0.0).pinion,
                       -shift, rtol=1e-12)
    # the gear's roll length is what the pinion's leaves of the line of action
    r = hp.roll_lengths(0.3, z, tooth=1)
    assert np.allclose(r.pinion + r.gear, hp.transverse.line_of_action_length, rtol=1e-15)
    # the points inside the zone sum to the contact line length (z sampled finely)
    zz = (np.arange(20000) + 0.5) / 20000 * hp.face_width - 0.5 * hp.face_width
    total = sum(hp.roll_lengths(0.3, zz, k).inside.mean() for k in range(-4, 5))
    assert total * hp.face_width / np.cos(hp.base_helix_angle) == pytest.approx(
        float(hp.contact_line_length(0.3)), rel=1e-3)


@pytest.mark.parametrize("change,field,what", [
    ({"beta": np.radians(45.0)}, "geometry.pinion.helix_angle", r"\[0, 45\)"),
    ({"beta": np.radians(-10.0)}, "geometry.pinion.helix_angle", r"\[0, 45\)"),
    ({"hand": None}, "geometry.pinion.hand", "needs a hand"),
    ({"hand": "sinister"}, "geometry.pinion.hand", "needs a hand"),
    ({"beta": 0.0}, "geometry.pinion.hand", "has no hand"),
    ({"b": 0.0}, "geometry.pinion.face_width", "positive"),
    ({"b": -3.0}, "geometry.pinion.face_width", "positive"),
])
def test_impossible_helices_are_refused_naming_the_field(change, field, what):
    kw = {"beta": np.radians(20.0), "hand": "right", "b": 30.0} | change
    with pytest.raises(InputError, match=what) as err:
        helical(21, kw["beta"], kw["hand"], b=kw["b"], name="geometry.pinion")
    assert err.value.field == field
    assert "\n" not in str(err.value)


def test_a_pair_of_one_hand_or_of_two_helix_angles_is_refused():
    beta = np.radians(20.0)
    p = helical(21, beta, "right", name="geometry.pinion")
    a = 0.5 * 3.0 * 64 / np.cos(beta)
    with pytest.raises(InputError, match="opposite") as err:
        HelicalPair(p, helical(43, beta, "right"), a)
    assert err.value.field == "geometry.gear.hand"
    with pytest.raises(InputError, match="one helix angle"):
        HelicalPair(p, helical(43, np.radians(21.0), "left"), a)
    # the transverse pair's own checks still hold (here: the centre distance)
    with pytest.raises(InputError) as err:
        HelicalPair(p, helical(43, beta, "left"), 0.5 * 3.0 * 64)
    assert err.value.field == "geometry.centre_distance"


def test_a_transverse_pressure_angle_of_45_degrees_is_refused():
    r = 0.5 * 3.0 * 30 / np.cos(np.radians(44.0))
    with pytest.raises(InputError, match="transverse pressure angle") as err:
        HelicalGear(30, 3.0, np.radians(40.0), r + 3, r - 3.75, 20.0, np.radians(44.0), "left")
    assert err.value.field == "geometry.gear.helix_angle"

