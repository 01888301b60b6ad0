"""fuzzygear's mesh law in the rotordynamics tools (``fuzzygear.analysis.rotor``), with the real
ross-rotordynamics 2.3.0 and opentorsion 0.3.2 (the ``rotor`` extra; skipped where it is not
installed, run in CI): the stiffness ROSS sees is the law's at every angle of the driving gear
and enters its stiffness matrix as k rb1^2; openTorsion's first torsional frequency is the
two-inertia closed form; what cannot be built is refused in one line. On the small pair of
test_ltca.py (module 2, 24 teeth) by the LTCA."""

from dataclasses import replace

import numpy as np
import pytest

from fuzzygear.errors import InputError

from .test_ltca import SMALL, isolated_cache  # noqa: F401 (the fixture)

pytest.importorskip("skfem")

TORQUE = 3.0e4  # SMALL's load.torque, N mm
TORQUES = [1.5e4, 3.0e4, 4.5e4]  # N mm, the drive flank only


@pytest.fixture(scope="module")
def case(tmp_path_factory, isolated_cache):  # noqa: F811
    from fuzzygear.case import load_case

    path = tmp_path_factory.mktemp("case") / "small.toml"
    path.write_text(SMALL)
    return load_case(path)


@pytest.fixture(scope="module")
def law(case):
    from fuzzygear.analysis.meshlaw import mesh_law

    return mesh_law(case, TORQUES, positions=32)


@pytest.fixture(scope="module")
def rotor(case, law):
    pytest.importorskip("ross")
    from fuzzygear.analysis.rotor import ross_multirotor

    return ross_multirotor(case, law)


def _law_stiffness(law, theta, torque, teeth=24):
    """The law's local stiffness (N/m) at the driving gear's angle theta (rad from c = 0)."""
    c = theta * teeth / (2 * np.pi)
    return 1e6 * law.stiffness_at(c, law.deflection(c, torque / law.base_radius))


def _table_mean(law, j):
    """The mean over the cycle of the table's stiffness at torque j (N/um), linear between
    the table's positions (periodic): the trapezoid rule on them."""
    return np.trapezoid(np.r_[law.stiffness[:, j], law.stiffness[0, j]],
                        np.r_[law.cycle_ratio, 1.0])


def test_ross_sees_the_law_s_stiffness_at_every_angle(case, law, rotor):
    """ROSS's own ``Mesh.interpolate_stiffness`` at 3000 angles over three mesh periods is the
    law's stiffness there (N/um times 1e6): to 1e-9 at the case's torque (a torque of the
    table: the law is linear between its positions) and within the 1e-6 asked between two
    tabulated torques, where its stiffness jumps where a second pair comes in."""
    from fuzzygear.analysis.rotor import ross_multirotor

    theta = np.random.default_rng(32).uniform(0, 3 * 2 * np.pi / 24, 3000)
    k = rotor.mesh.interpolate_stiffness(theta)
    assert k == pytest.approx(_law_stiffness(law, theta, TORQUE), rel=1e-9)
    assert 1.2 < k.max() / k.min() < 2  # a varying stiffness, single and double contact
    between = ross_multirotor(case, law, torque=3.7e4)
    k = between.mesh.interpolate_stiffness(theta)
    assert k == pytest.approx(_law_stiffness(law, theta, 3.7e4), rel=1.01e-6)
    # its modal stiffness is the curve's mean: the table's at a tabulated torque (the law
    # linear between its positions, which are not equally spaced: the trapezoid rule on them)
    j = int(np.flatnonzero(law.torque == TORQUE)[0])
    assert rotor.mesh.stiffness == pytest.approx(1e6 * _table_mean(law, j), rel=1e-9)


def test_ross_stiffness_matrix_takes_it_along_the_line_of_action(case, rotor):
    """The mesh stiffness enters ROSS's K on the gears' angles as k rb1^2, k rb1 rb2, k rb2^2
    (N m/rad, rb in m from the geometry: m z cos(alpha) / 2): N/m along the line of action.
    And ROSS's Newmark time response sets it from the law's curve at the driving gear's angle
    at each step (20 steps at 50 rad/s: its last step's)."""
    from fuzzygear.analysis.rotor import line_of_action

    rb = 1e-3 * 2.0 * 24 * np.cos(np.radians(20)) / 2
    drive = rotor.mesh.driving_gear.dof_global_index["theta_1"]
    driven = rotor.mesh.driven_gear.dof_global_index[f"theta_{rotor.mesh.driven_gear.n}"]
    dofs = np.ix_([drive, driven], [drive, driven])
    mesh = rotor.mesh
    k0 = mesh.stiffness
    try:
        mesh.stiffness = 1e8
        a = rotor.K(0.0)[dofs]
        mesh.stiffness = 3e8
        b = rotor.K(0.0)[dofs]
    finally:
        mesh.stiffness = k0
    assert np.abs(b - a) == pytest.approx(2e8 * rb**2 * np.ones((2, 2)), rel=1e-9)
    w = line_of_action(rotor)
    assert np.linalg.norm(w[[drive, driven]]) == pytest.approx(rb * np.sqrt(2), rel=1e-9)

    t = np.arange(20) * 1e-5
    speed = 50.0
    try:
        rotor.run_time_response(speed, np.zeros((t.size, rotor.ndof)), t, method="newmark")
        last = mesh.stiffness
    finally:
        mesh.stiffness = k0
    assert last == pytest.approx(mesh.interpolate_stiffness(speed * t[-1]), rel=1e-12)
    assert last != pytest.approx(k0, rel=1e-6)


def test_opentorsion_first_frequency_is_the_two_inertia_closed_form(case, law):
    """Two gears free to turn, coupled by the mesh: J1 th1'' + k_t (th1 + R th2) = 0,
    J2 th2'' + k_t R (th1 + R th2) = 0 (openTorsion's ElasticGear, R = rb2 / rb1), whose one
    non-zero mode has w^2 = k_t (1 / J1 + R^2 / J2), k_t = k rb1^2: here from the table's mean
    stiffness at the case's torque, the base radii of the pair and the gears' inertias of
    fuzzygear's dynamics (its mass matrix with rigid bodies, t mm^2 times 1e-3)."""
    pytest.importorskip("opentorsion")
    from fuzzygear.analysis.rotor import opentorsion_pair
    from fuzzygear.case.build import build_model, dynamic_settings
    from fuzzygear.model.dynamics import build_system

    model = build_model(case)
    j = int(np.flatnonzero(law.torque == TORQUE)[0])
    k = 1e6 * _table_mean(law, j)  # N/m
    rb1, rb2 = (1e-3 * g.base_radius for g in (model.pair.pinion, model.pair.gear))
    rigid = replace(model, body=None)  # the gear whole: its rim and hub turning together
    inertia = 1e-3 * build_system(rigid, dynamic_settings(case), 0.0, 1.0).mass[0, 0]
    kt = k * rb1**2
    w = np.sqrt(kt * (1 / inertia + (rb2 / rb1) ** 2 / inertia))
    pair = opentorsion_pair(case, law)
    assert pair.torsional_stiffness == pytest.approx(kt, rel=1e-9)
    assert pair.inertias == pytest.approx((inertia, inertia), rel=1e-9)
    assert pair.frequency == pytest.approx(w / (2 * np.pi), rel=1e-9)
    # openTorsion's own matrices: the mesh's on the two angles and the gears' inertias
    assert pair.assembly.K == pytest.approx(kt * np.array([[1, 1], [1, 1]]), rel=1e-12)
    assert np.diag(pair.assembly.M) == pytest.approx([inertia, inertia], rel=1e-12)


@pytest.mark.parametrize("torque, said", [
    (6.0e4, "torque: 60000 N mm is not held by the mesh law's table (15000 to 45000 N mm on "
            "that flank)"),
    (-3.0e4, "torque: -30000 N mm is not held by the mesh law's table (no torque of that "
             "sign on that flank)"),
])
def test_a_torque_the_table_does_not_hold_is_refused(case, law, torque, said):
    from fuzzygear.analysis.rotor import mesh_stiffness_curve, opentorsion_pair

    for build in (mesh_stiffness_curve, lambda law, t: opentorsion_pair(case, law, t)):
        with pytest.raises(InputError) as e:
            build(law, torque)
        assert str(e.value).startswith(said) and "\n" not in str(e.value)


def test_a_missing_tool_and_another_pair_s_law_are_refused(case, law, monkeypatch):
    from fuzzygear.analysis import rotor as bridge
    from fuzzygear.case import load_case

    for module, package, build in (("ross", "ross-rotordynamics", bridge.ross_multirotor),
                                   ("opentorsion", "opentorsion", bridge.opentorsion_pair)):
        with monkeypatch.context() as m:
            m.setitem(__import__("sys").modules, module, None)  # not importable
            with pytest.raises(InputError) as e:
                build(case, law)
        assert str(e.value) == (f"{package}: not installed ({module} missing): pip install "
                                "'fuzzygear[rotor]' installs the pinned ross-rotordynamics "
                                "2.3.0, plotly<6 and opentorsion 0.3.2")
    paper = load_case(__import__("pathlib").Path(__file__).parents[1] / "examples/paper.toml")
    with pytest.raises(InputError, match=r"^law: is of a pair with driven base radius "
                       r"22\.5526 mm, not this case's 70\.4769 mm"):
        bridge.opentorsion_pair(paper, law)


UNEQUAL = """
[geometry]
module = 2.0
face_width = 16.0
backlash = 0.05
bore_radius = 10.0
[geometry.pinion]
teeth = 20
[geometry.gear]
teeth = 31
[model.tooth]
k_phi = "analytic"
[model.contact]
k_con = "analytic"
[load]
torque = 3.0e4
driver = "gear"
"""


def test_the_driving_gear_is_the_case_s_driver_on_an_unequal_pair(tmp_path):
    """20 and 31 teeth, the gear driving (MUBOCO-PR's law, quick): ROSS's driving gear is the
    31-tooth one, its mesh period 2 pi / 31 of its angle, its stiffness the law's at
    c = 31 theta / (2 pi); openTorsion's frequency is the closed form with R = rb2 / rb1 =
    20 / 31 and each gear's own inertia (fuzzygear's dynamics, each in turn the driven)."""
    pytest.importorskip("ross")
    pytest.importorskip("opentorsion")
    from fuzzygear.analysis.meshlaw import mesh_law
    from fuzzygear.analysis.rotor import opentorsion_pair, ross_multirotor
    from fuzzygear.case import load_case
    from fuzzygear.case.build import build_model, dynamic_settings
    from fuzzygear.model.dynamics import build_system

    path = tmp_path / "unequal.toml"
    path.write_text(UNEQUAL)
    case = load_case(path)
    law = mesh_law(case, TORQUES, positions=32, solver="static")
    rotor = ross_multirotor(case, law)
    assert (rotor.mesh.driving_gear.n_teeth, rotor.mesh.driven_gear.n_teeth) == (31, 20)
    assert rotor.mesh.theta_range[-1] == pytest.approx(2 * np.pi / 31, rel=1e-12)
    theta = np.random.default_rng(7).uniform(0, 2 * 2 * np.pi / 31, 1000)
    assert rotor.mesh.interpolate_stiffness(theta) == pytest.approx(
        _law_stiffness(law, theta, TORQUE, teeth=31), rel=1e-9)

    model = replace(build_model(case), body=None)
    s = dynamic_settings(case)
    j_driven = 1e-3 * build_system(model, s, 0.0, 1.0).mass[0, 0]  # the pinion
    j_driver = 1e-3 * build_system(replace(model, driver="pinion"), s, 0.0, 1.0).mass[0, 0]
    rb_gear, rb_pinion = (1e-3 * g.base_radius for g in (model.pair.gear, model.pair.pinion))
    j = int(np.flatnonzero(law.torque == TORQUE)[0])
    kt = 1e6 * _table_mean(law, j) * rb_gear**2
    r = rb_pinion / rb_gear
    assert r == pytest.approx(20 / 31, rel=1e-12)
    pair = opentorsion_pair(case, law)
    assert pair.inertias == pytest.approx((j_driver, j_driven), rel=1e-9)
    assert pair.frequency == pytest.approx(
        np.sqrt(kt * (1 / j_driver + r**2 / j_driven)) / (2 * np.pi), rel=1e-9)
