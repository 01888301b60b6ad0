"""The 3D FE pair mesh (the 2D mesh extruded with a twist) and its CalculiX deck; no ccx run.

Checked against what does not come from the extrusion: the gear's area from its tooth outline
(``Gear.tooth_outline``, the shoelace formula) times the face width, Cavalieri's principle (a
twisted extrusion keeps the volume), the helix's closed form (an end section turned by
b tan(beta) / r), and the contact faces' corners on the flank's nodes, between root and tip.
"""

import numpy as np
import pytest

pytest.importorskip("gmsh")

from fuzzygear.case import build_model, load_case  # noqa: E402
from fuzzygear.fem.deck import Material  # noqa: E402
from fuzzygear.fem.deck3d import hub_rotations, write_deck3d  # noqa: E402
from fuzzygear.fem.mesh import MeshSizes  # noqa: E402
from fuzzygear.fem.mesh3d import compact, pair_mesh3d  # noqa: E402

CASE = "validation/cases/ref.toml"
SIZES = MeshSizes(0.5, 0.5, 2.0, 10.0, 3.0, 16.0)  # far teeth finer: chords
LAYERS = 3
HELIX = np.radians(15.0)
# CalculiX's faces S3..S6 of a C3D20R and S3..S5 of a C3D15 by their corner nodes (0-based)
FACE_CORNERS = {"C3D20R": {3: (0, 1, 5, 4), 4: (1, 2, 6, 5), 5: (2, 3, 7, 6), 6: (3, 0, 4, 7)},
                "C3D15": {3: (0, 1, 4, 3), 4: (1, 2, 5, 4), 5: (2, 0, 3, 5)}}


@pytest.fixture(scope="module")
def model():
    return build_model(load_case(CASE))


@pytest.fixture(scope="module")
def meshes(model):
    return {beta: pair_mesh3d(model, 0.25, SIZES, 20.0, beta, LAYERS) for beta in (0.0, HELIX)}


def _corner_volumes(mesh):
    """Volume of each element's straight-edged corner solid (mm^3): tetrahedra from a corner."""
    out = {}
    tets = {"C3D20R": [(0, 1, 3, 4), (1, 2, 3, 6), (1, 3, 4, 6), (3, 4, 6, 7), (1, 4, 5, 6)],
            "C3D15": [(0, 1, 2, 3), (1, 2, 3, 4), (2, 3, 4, 5)]}
    for kind, (_, conn) in mesh.elements.items():
        p = mesh.nodes[conn - 1]
        v = 0.0
        for a, b, c, d in tets[kind]:
            v = v + np.einsum("ij,ij->i", p[:, b] - p[:, a],
                              np.cross(p[:, c] - p[:, a], p[:, d] - p[:, a])) / 6.0
        out[kind] = v
    return out


def _shoelace(pts):
    x, y = pts[:, 0], pts[:, 1]
    return 0.5 * abs(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def _gear_area(gear, mesh, name, centre):
    """A full gear's area less its bore (mm^2): z wedges of one tooth outline's pitch, less
    the polygon of the bore's corner nodes (the corner solids' bore, 8 chords at 16 mm)."""
    wedge = _shoelace(np.vstack([[0.0, 0.0], gear.tooth_outline(2000)]))
    hub = mesh.nodes[mesh.node_sets[f"{name}_HUB"] - 1]
    z_mid = -gear.face_width / 2 + gear.face_width / (2 * LAYERS)
    ring = hub[np.isclose(hub[:, 2], z_mid), :2] - centre  # corners only on a mid-plane
    ring = ring[np.argsort(np.arctan2(ring[:, 1], ring[:, 0]))]
    assert len(ring) >= 8
    return gear.teeth * wedge - _shoelace(ring)


def test_volume_is_the_outline_area_times_the_face_width(model, meshes):
    b = model.mesh_pair.pinion.face_width
    p = model.mesh_pair
    area = (_gear_area(p.pinion, meshes[0.0][0], "PINION", (0.0, 0.0))
            + _gear_area(p.gear, meshes[0.0][0], "GEAR", (p.centre_distance, 0.0)))
    vols = {beta: _corner_volumes(m[0]) for beta, m in meshes.items()}
    for v in vols.values():
        assert all(np.all(x > 0) for x in v.values())  # every element the right way round
    spur, helical = (sum(float(np.sum(x)) for x in vols[k].values()) for k in (0.0, HELIX))
    # the far teeth's few chords cross their concave fillets (+0.2 % at 3 mm, +0.09 % at 1.5)
    assert spur == pytest.approx(area * b, rel=3e-3)
    # Cavalieri: each section is a turned copy; the helical pair's 2D mesh is refined along
    # every section's contact points, so its chords cross the fillets elsewhere (1.4e-4)
    assert helical == pytest.approx(spur, rel=5e-4)


def test_end_sections_turn_by_b_tan_beta_over_r(model, meshes):
    p = model.mesh_pair
    b = p.pinion.face_width
    mesh, *_, mesh2d = meshes[HELIX]
    n2 = compact(mesh2d).n_nodes
    bottom, top = mesh.nodes[:n2], mesh.nodes[LAYERS * n2:(LAYERS + 1) * n2]
    assert np.allclose(bottom[:, 2], -b / 2) and np.allclose(top[:, 2], b / 2)
    for name, centre, gear, sign in (("PINION", (0.0, 0.0), p.pinion, 1.0),
                                     ("GEAR", (p.centre_distance, 0.0), p.gear, -1.0)):
        ids = mesh.node_sets[f"{name}_HUB"]
        ids = ids[ids <= n2]
        u, v = bottom[ids - 1, :2] - centre, top[ids - 1, :2] - centre
        turn = np.arctan2(u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0], np.einsum("ij,ij->i", u, v))
        assert np.allclose(turn, sign * b * np.tan(HELIX) / gear.pitch_radius, atol=1e-9)
        assert np.allclose(np.hypot(*u.T), np.hypot(*v.T))
        assert np.allclose(np.hypot(*u.T), 20.0, atol=1e-6)  # the hub is the bore's cylinder


def test_contact_faces_lie_on_the_flanks(model, meshes):
    p = model.mesh_pair
    for mesh, pairs, ks, mesh2d in meshes.values():
        rows = {}
        for kind, (ids, conn) in mesh.elements.items():
            rows.update({int(e): (kind, r) for e, r in zip(ids, conn, strict=True)})
        assert len(pairs) == len(ks) >= 3
        for k1, k2 in pairs:
            for name, centre, gear in (
                    (f"PINION_T{k1}", (0.0, 0.0), p.pinion),
                    (f"GEAR_T{k2}", (p.centre_distance, 0.0), p.gear)):
                faces = mesh.face_sets[name]
                assert len(faces) == LAYERS * len(mesh2d.edge_sets[name]) > 0
                on = set(mesh.node_sets[f"{name}_NODES"].tolist())
                corners = [rows[e][1][list(FACE_CORNERS[rows[e][0]][f])] for e, f in faces]
                assert all(set(c.tolist()) <= on for c in corners)
                r = np.hypot(*(mesh.nodes[np.concatenate(corners) - 1, :2] - centre).T)
                assert r.min() > gear.root_radius - 1e-6
                assert r.max() < gear.tip_radius + 1e-6
                z = mesh.nodes[np.concatenate(corners) - 1, 2]
                assert z.min() == pytest.approx(-10.0) and z.max() == pytest.approx(10.0)


def test_deck_names_its_sets_and_rows(model, meshes, tmp_path):
    mesh, pairs, *_ = meshes[HELIX]
    disp = hub_rotations(mesh, "GEAR", (model.mesh_pair.centre_distance, 0.0), [1e-4, 2e-4])
    hub = mesh.nodes[mesh.node_sets["GEAR_HUB"] - 1, :2] - (model.mesh_pair.centre_distance, 0)
    # a rigid rotation: displacement perpendicular to the radius, |u| = beta r
    assert np.allclose(np.einsum("ij,ij->i", disp[1], hub), 0.0, atol=1e-12)
    assert np.allclose(np.hypot(*disp[1].T), 2e-4 * 20.0)
    text = write_deck3d(tmp_path / "d.inp", mesh, Material(), disp, pairs).read_text()
    lines = text.splitlines()
    assert text.count("*STEP") == 2 and text.count("*CONTACT PAIR") == len(pairs)
    for k1, k2 in pairs:
        assert f"PINION_T{k1}, GEAR_T{k2}" in lines
    at = lines.index("*ELEMENT, TYPE=C3D20R, ELSET=PINION_C3D20R")
    assert len((lines[at + 1] + lines[at + 2]).split(",")) == 21  # id and 20 nodes
    assert "PINION_HUB, 1, 3, 0." in lines and "GEAR_HUB, 3, 3, 0." in lines
