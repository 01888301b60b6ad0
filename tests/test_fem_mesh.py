"""Element checks of the finite-element mesh (no gmsh or CalculiX needed): closed-form Jacobians
of quadratic elements, the repair of folded ones, and the deck's element blocks."""

import numpy as np
import pytest

from fuzzygear.fem.deck import Material, write_deck
from fuzzygear.fem.mesh import Mesh, check_jacobians, min_jacobians, straighten_folded


def _square_and_triangle(scale=2.0):
    """A square of side ``scale`` (CPE8, ids 1..8) and a right triangle with legs ``scale`` on
    its right (CPE6, ids 9..14), both counter-clockwise, straight-sided."""
    s = scale
    nodes = np.array([[0, 0], [s, 0], [s, s], [0, s],                       # square corners
                      [s / 2, 0], [s, s / 2], [s / 2, s], [0, s / 2],       # its midsides
                      [2 * s, 0], [1.5 * s, 0], [1.5 * s, s / 2]], float)   # triangle extras
    quad = np.array([[1, 2, 3, 4, 5, 6, 7, 8]])
    tri = np.array([[2, 9, 3, 10, 11, 6]])
    return Mesh(nodes, {"CPE8": (np.array([1]), quad), "CPE6": (np.array([2]), tri)},
                element_sets={"BODY": np.array([1, 2])})


def test_jacobians_of_straight_elements_are_their_area_ratios():
    m = _square_and_triangle(2.0)
    det = min_jacobians(m)
    # [-1, 1]^2 -> side 2 square: J = 1; unit reference triangle -> legs 2: J = 4
    assert det["CPE8"][0] == pytest.approx(1.0)
    assert det["CPE6"][0] == pytest.approx(4.0)
    check_jacobians(m)


def test_a_folded_element_is_refused_then_straightened():
    m = _square_and_triangle(2.0)
    m.nodes[4] = [1.0, 2.5]  # the bottom midside node pushed through the top edge
    assert min_jacobians(m)["CPE8"][0] < 0
    with pytest.raises(RuntimeError, match="folded CPE8"):
        check_jacobians(m)
    far, near = [50.0, 50.0], [2.2, 0.0]  # the second is 0.2 mm from a corner
    assert straighten_folded(m, keep=[(np.array([far, near]), 0.5)]) == 0  # a kept element
    assert straighten_folded(m, keep=[(near, 0.5), (far, 1.0)]) == 1  # near one, not the other
    m.nodes[4] = [1.0, 2.5]
    assert min_jacobians(m)["CPE8"][0] < 0
    assert straighten_folded(m, keep=[(np.array([far]), 0.5)]) == 1  # none kept near it
    assert min_jacobians(m)["CPE8"][0] == pytest.approx(1.0)
    assert straighten_folded(m) == 0  # nothing left to repair


def test_a_curved_but_valid_element_is_left_alone():
    m = _square_and_triangle(2.0)
    m.nodes[4] = [1.0, -0.3]  # bottom edge bulging outwards: still valid
    assert min_jacobians(m)["CPE8"][0] > 0
    assert straighten_folded(m) == 0
    assert m.nodes[4].tolist() == [1.0, -0.3]


def test_deck_writes_one_block_per_element_type_and_joins_them(tmp_path):
    m = _square_and_triangle(2.0)
    m.node_sets = {"BODY_HUB": np.array([1, 4]), "OTHER_HUB": np.array([9])}
    text = write_deck(tmp_path / "d.inp", m, Material(), 1.0, [np.zeros((1, 2))], [],
                      held="BODY", turned="OTHER").read_text()
    assert "*ELEMENT, TYPE=CPE8, ELSET=BODY_CPE8\n1, 1, 2, 3, 4, 5, 6, 7, 8\n" in text
    assert "*ELEMENT, TYPE=CPE6, ELSET=BODY_CPE6\n2, 2, 9, 3, 10, 11, 6\n" in text
    assert "*ELSET, ELSET=BODY\nBODY_CPE8, BODY_CPE6\n" in text


def test_a_position_is_reused_only_for_the_same_inputs(paper_case):
    from fuzzygear.case import build_model, fem_settings
    from fuzzygear.fem.reference import position_key

    def key(values, c=0.4):
        case = paper_case.with_values(values)
        settings, material = fem_settings(case)
        return position_key(build_model(case), material, settings, c)

    base = key({})
    assert key({}) == base
    assert key({}, c=0.45) != base
    for change in ({"load.torque": 2e5}, {"fem.contact_size": 0.05}, {"material.E": 2e5},
                   {"geometry.backlash": 0.1}, {"geometry.bore_radius": 25.0},
                   {"geometry.gear.bore_radius": 25.0}):
        assert key(change) != base, change
    assert key({"model.tooth.k_phi": 9e6}) == base  # the MUBOCO-PR laws do not enter the FE


def test_a_pair_off_the_path_is_refined_at_the_tip_corner_that_touches(paper_case):
    # past the end of the path the driver's tip corner touches the driven flank, before its
    # start the driven gear's touches the driver's: both on their gear's tip circle, and the
    # driver's is where the end point has turned to with the driver; on the path, the point
    # of the line of action
    from fuzzygear.case import build_model
    from fuzzygear.fem.reference import position_layout

    model = build_model(paper_case)
    p = model.mesh_pair
    aw, pb = p.operating_pressure_angle, p.base_pitch
    t1 = p.pinion.base_radius * np.array([np.cos(-aw), np.sin(-aw)])
    u = np.array([np.sin(aw), np.cos(aw)])
    centre2 = np.array([p.centre_distance, 0.0])
    seen = set()
    for c in (0.1, 0.5, 0.8, 0.95):
        _, pts, _, _, ks = position_layout(model, c)
        for k, q in zip(ks, pts, strict=True):
            s = p.start_of_contact + (c + k) * pb
            if s > p.end_of_contact:
                seen.add("past")
                assert np.hypot(*q) == pytest.approx(p.pinion.tip_radius, abs=1e-9)
                end = t1 + p.end_of_contact * u
                turned = np.arctan2(q[1], q[0]) - np.arctan2(end[1], end[0])
                assert turned * p.pinion.base_radius == pytest.approx(s - p.end_of_contact)
            elif s < p.start_of_contact:
                seen.add("before")
                assert np.hypot(*(q - centre2)) == pytest.approx(p.gear.tip_radius, abs=1e-9)
            else:
                seen.add("on")
                assert q == pytest.approx(t1 + s * u)
    assert seen == {"past", "before", "on"}
