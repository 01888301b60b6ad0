"""3D meshes of a gear pair for one mesh position: the 2D mesh extruded with a twist (mm, rad).

A helical tooth is a spur tooth's transverse section turned about the gear's axis as it goes
along the face: the section at height z (from the face's middle, -b/2 <= z <= b/2) is the one at
z = 0 turned by ``z tan(beta) / r`` (beta the helix angle at the reference radius r; the same
lead at every radius), one gear the other way about its centre (the mating hand). The 2D pair
mesh of ``fem.mesh`` (its outlines, hubs, grading and folded-element checks) is extruded in
``layers`` equal layers: each 8-node quadrilateral (CPE8) becomes a 20-node hexahedron
(C3D20R), each 6-node triangle (CPE6) a 15-node wedge (C3D15), every node turned with its
section. A 2D contact edge becomes a 3D element face (edge e is face e + 2 in CalculiX's
numbering of both), the hub's nodes the hub's cylinder. The 2D mesh is refined around the
contact points of every section mapped back to the z = 0 section (``section_points``): for a
helical pair a band along each flank, the locus of its contact line.
"""

from dataclasses import dataclass, field, replace

import numpy as np

from ..model import MubocoPR
from .mesh import MeshCounts, MeshSizes, gear_pair_mesh
from .reference import position_layout

KINDS_3D = {"CPE8": "C3D20R", "CPE6": "C3D15"}
CORNERS_2D = {"CPE8": 4, "CPE6": 3}


@dataclass
class Mesh3D(MeshCounts):
    """Nodes (N, 3) mm with ids 1..N; elements by CalculiX type {"C3D20R": (ids, (E, 20)),
    "C3D15": (ids, (E, 15))}; named node sets, element sets and face sets (element id, face)."""

    nodes: np.ndarray
    elements: dict
    node_sets: dict = field(default_factory=dict)
    element_sets: dict = field(default_factory=dict)
    face_sets: dict = field(default_factory=dict)


def twist_rate(gear, helix_angle, sign=1.0):
    """The section's turn per unit height, rad/mm: ``sign tan(beta) / r`` (r the reference
    radius, mm): the lead 2 pi r / tan(beta) is the same at every radius."""
    return sign * np.tan(helix_angle) / gear.pitch_radius


def _rotate(xy, centre, angle):
    """Points (N, 2) turned by ``angle`` (N,) rad counter-clockwise about ``centre``."""
    c, s = np.cos(angle), np.sin(angle)
    v = xy - np.asarray(centre)
    return np.asarray(centre) + np.column_stack([c * v[:, 0] - s * v[:, 1],
                                                 s * v[:, 0] + c * v[:, 1]])


def extrude(mesh2d, bodies, width, layers):
    """The 2D ``fem.mesh.Mesh`` extruded over ``-width/2 <= z <= width/2`` in ``layers`` layers.

    Parameters
    ----------
    mesh2d : fem.mesh.Mesh
        The pair's 2D mesh (its element sets named after the bodies).
    bodies : dict
        Body name -> (centre (2,) mm, twist rate rad/mm): each section turned by ``rate z``.
    width : float
        Face width b, mm.
    layers : int
        Element layers along the face.

    Returns
    -------
    Mesh3D
        Node ids: plane k (z_k = -b/2 + k b / layers) holds every 2D node, ``k N2 + i``; the
        mid-planes between them the 2D elements' corner nodes only. Node sets of the 2D mesh
        hold their nodes on every plane; its edge sets are face sets.
    """
    mesh2d = compact(mesh2d)
    xy, n2 = mesh2d.nodes, mesh2d.n_nodes
    corner = np.zeros(n2 + 1, bool)
    for kind, (_, conn) in mesh2d.elements.items():
        corner[conn[:, :CORNERS_2D[kind]].ravel()] = True
    corner_ids = np.flatnonzero(corner)  # 2D ids (1-based) of corner nodes
    cidx = np.full(n2 + 1, -1)
    cidx[corner_ids] = np.arange(corner_ids.size)
    nc = corner_ids.size
    rate = np.zeros(n2 + 1)
    centre = np.zeros((n2 + 1, 2))
    for name, (cen, r) in bodies.items():
        for ids, conn in mesh2d.elements.values():
            rows = conn[np.isin(ids, mesh2d.element_sets[name])]
            rate[rows.ravel()] = r
            centre[rows.ravel()] = cen
    z_planes = np.linspace(-width / 2, width / 2, layers + 1)
    z_mid = 0.5 * (z_planes[1:] + z_planes[:-1])
    blocks = [_section(xy, centre[1:], rate[1:], z) for z in z_planes]
    blocks += [_section(xy[corner_ids - 1], centre[corner_ids], rate[corner_ids], z)
               for z in z_mid]
    nodes = np.vstack(blocks)

    def plane(k, ids):  # 3D ids of 2D nodes ``ids`` on plane k
        return k * n2 + ids

    def mid(k, ids):  # 3D ids of 2D corner nodes on mid-plane k
        return (layers + 1) * n2 + k * nc + cidx[ids] + 1

    elements, eid_of, eid = {}, {}, 0
    for kind, (ids2, conn) in mesh2d.elements.items():
        m = CORNERS_2D[kind]
        rows, ids3 = [], []
        for k in range(layers):
            c, s = conn[:, :m], conn[:, m:]
            rows.append(np.hstack([plane(k, c), plane(k + 1, c), plane(k, s), plane(k + 1, s),
                                   mid(k, c)]))
            ids3.append(eid + np.arange(1, ids2.size + 1))
            for e2, e3 in zip(ids2, ids3[-1], strict=True):
                eid_of.setdefault(int(e2), []).append(int(e3))
            eid += ids2.size
        elements[KINDS_3D[kind]] = (np.concatenate(ids3), np.vstack(rows))
    node_sets = {}
    for name, ids in mesh2d.node_sets.items():
        on = [plane(k, ids) for k in range(layers + 1)]
        cs = ids[corner[ids]]
        on += [mid(k, cs) for k in range(layers)]
        node_sets[name] = np.sort(np.concatenate(on))
    element_sets = {name: np.array([e for e2 in ids for e in eid_of[int(e2)]])
                    for name, ids in mesh2d.element_sets.items()}
    face_sets = {name: [(e, f + 2) for e2, f in edges for e in eid_of[int(e2)]]
                 for name, edges in mesh2d.edge_sets.items()}
    return Mesh3D(nodes, elements, node_sets, element_sets, face_sets)


def compact(mesh2d):
    """The 2D mesh without the nodes no element uses (gmsh's mesh holds a node at every point
    of the outline's splines: two thirds of the reference pair's nodes at coarse sizes),
    renumbered 1..N in their order; node sets keep their used nodes."""
    used = np.unique(np.concatenate([conn.ravel() for _, conn in mesh2d.elements.values()]))
    new = np.zeros(mesh2d.n_nodes + 1, dtype=np.int64)
    new[used] = np.arange(1, used.size + 1)
    elements = {k: (ids, new[conn]) for k, (ids, conn) in mesh2d.elements.items()}
    node_sets = {k: new[v[new[v] > 0]] for k, v in mesh2d.node_sets.items()}
    return replace(mesh2d, nodes=mesh2d.nodes[used - 1], elements=elements,
                   node_sets=node_sets)


def _section(xy, centre, rate, z):
    """Nodes (N, 2) of the z = 0 section turned to height z: (N, 3)."""
    c, s = np.cos(rate * z), np.sin(rate * z)
    v = xy - centre
    turned = centre + np.column_stack([c * v[:, 0] - s * v[:, 1], s * v[:, 0] + c * v[:, 1]])
    return np.column_stack([turned, np.full(len(xy), z)])


def section_points(model: MubocoPR, c, helix_angle, width, samples):
    """The contact points of ``samples`` sections across the face, each gear's mapped back to
    the z = 0 section (where the 2D mesh is refined), and the tooth pairs k in contact in any.

    Section z is the spur pair at cycle ratio ``c + rate_1 z z_1 / (2 pi)``: the driver's
    section is turned on by ``rate_1 z`` and the driven gear's back by the gear ratio's share.
    Returns (points (P, 2) mm, sorted offsets k of the pairs that touch in some section)."""
    p = model.mesh_pair
    r1, r2 = twist_rate(p.pinion, helix_angle), twist_rate(p.gear, helix_angle, -1.0)
    zs = np.linspace(-width / 2, width / 2, samples) if helix_angle else np.zeros(1)
    pts, ks = [], set()
    for z in zs:
        _, cp, _, _, k = position_layout(model, c + r1 * z * p.pinion.teeth / (2 * np.pi))
        ks.update(k)
        pts.append(_rotate(cp, (0.0, 0.0), np.full(len(cp), -r1 * z)))
        pts.append(_rotate(cp, (p.centre_distance, 0.0), np.full(len(cp), -r2 * z)))
    return np.unique(np.round(np.vstack(pts), 6), axis=0), sorted(ks)


def pair_mesh3d(model: MubocoPR, c, sizes: MeshSizes, bore_radius, helix_angle=0.0,
                layers=8, samples=None):
    """The 3D mesh of the pair at cycle ratio ``c`` (its z = 0 section the 2D reference's).

    Parameters
    ----------
    model : MubocoPR
        The pair (its transverse geometry), as the 2D reference takes it.
    c : float
        Cycle ratio of the z = 0 section.
    sizes : MeshSizes
        The 2D mesh's sizes (``contact`` around every section's contact points).
    bore_radius : float or (2,)
        Hub radii, mm.
    helix_angle : float
        beta at the reference radius, rad (0: spur); the driver right-handed.
    layers : int
        Element layers along the face.
    samples : int or None
        Sections whose contact points refine the 2D mesh (helical); None: one per
        ``sizes.contact_radius`` of the contact's travel across the face.

    Returns
    -------
    (Mesh3D, the contact pairs (pinion tooth, gear tooth), their offsets k, the 2D mesh)
    """
    p = model.mesh_pair
    b = min(p.pinion.face_width, p.gear.face_width)
    if samples is None:
        travel = p.pinion.base_radius * abs(twist_rate(p.pinion, helix_angle)) * b
        samples = max(2, int(np.ceil(travel / sizes.contact_radius)) + 1)
    pts, ks = section_points(model, c, helix_angle, b, samples)
    bodies, _, _, pitch, _ = position_layout(model, c)
    teeth = [[k % p.pinion.teeth for k in ks], [(-k) % p.gear.teeth for k in ks]]
    mesh2d = gear_pair_mesh(bodies, pts, sizes, bore_radius, pitch, teeth)
    rates = {"PINION": ((0.0, 0.0), twist_rate(p.pinion, helix_angle)),
             "GEAR": ((p.centre_distance, 0.0), twist_rate(p.gear, helix_angle, -1.0))}
    return extrude(mesh2d, rates, b, layers), list(zip(*teeth, strict=True)), ks, mesh2d
