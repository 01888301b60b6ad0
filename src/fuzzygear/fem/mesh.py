"""2D meshes for the finite-element reference, with gmsh (mm).

Full gears: the tooth outline of ``fuzzygear.geometry`` (involute, rack-generated trochoid
fillet, thinned by the backlash) repeated around the gear, a bore of radius ``bore_radius``,
quadrilateral-dominant quadratic elements (gmsh's Blossom recombination and second-order
incomplete elements: 8-node quadrilaterals, CalculiX CPE8, and the few 6-node triangles, CPE6,
that the recombination leaves), graded from ``size_contact`` at the contact points to
``size_far`` away from the mesh. The two gears are separate bodies (never fragmented, so
touching teeth do not merge). The gmsh building blocks (outline, bore, size fields, starting
gmsh) are ``fem.meshing``'s, shared with the LTCA's gear meshes.
"""

from dataclasses import dataclass, field

import numpy as np

from ..geometry import Gear
from .meshing import (
    bore_curves,
    distance_field,
    gear_outline_curves,
    start_gmsh,
    threshold_field,
)

GMSH_TYPES = {16: "CPE8", 9: "CPE6"}  # gmsh element type -> CalculiX plane-strain type
CORNERS = {"CPE8": 4, "CPE6": 3}


class MeshCounts:
    """The node and element counts of a mesh with ``nodes`` (N, d) and ``elements`` by type,
    ``{type: (ids, connectivity)}`` (the 2D ``Mesh`` and ``mesh3d.Mesh3D``)."""

    @property
    def n_nodes(self):
        return int(self.nodes.shape[0])

    @property
    def n_elements(self):
        return sum(int(ids.size) for ids, _ in self.elements.values())


@dataclass
class Mesh(MeshCounts):
    """Nodes (N, 2) mm with ids 1..N; elements by CalculiX type, ``{"CPE8": (ids, (E, 8) node
    ids), "CPE6": (ids, (E, 6) node ids)}`` (counter-clockwise, corners then midsides); named
    node sets, element sets and edge sets (element id, local edge: 1 from corner 1 to 2, ...)."""

    nodes: np.ndarray
    elements: dict
    node_sets: dict = field(default_factory=dict)
    element_sets: dict = field(default_factory=dict)
    edge_sets: dict = field(default_factory=dict)


def modified_sides(gear: Gear, flank, tooth_number, n_flank=40):
    """Each tooth's "+" and "-" sides (fillet and flank, root to tip, in the tooth frame before
    the "-" side's mirroring), the flanks displaced along their normals by the plus material
    of ``flank`` (a ``FlankSpec``; the profile, and tooth ``tooth_number(k)``'s pitch position,
    + on the "+" flank, - on the "-" one). None for exact involutes: every tooth is the same."""
    if flank is None or flank.perfect:
        return None
    t = np.linspace(gear.form_roll, gear.tip_roll, n_flank)
    beta = gear.half_base_angle - t
    normal = np.column_stack([-np.sin(beta), np.cos(beta)])  # outward on the "+" flank
    fil, flk = gear.fillet_points(n_flank // 2), gear.flank_points(n_flank)
    prof = flank.profile(gear.base_radius * t)
    pitch = np.asarray(flank.pitch) if len(flank.pitch) else np.zeros(gear.teeth)
    out = []
    for k in range(gear.teeth):
        f = pitch[tooth_number(k)]
        plus = flk + (prof + f)[:, None] * normal
        minus = flk + (prof - f)[:, None] * normal
        out.append((np.vstack([fil, plus[1:]]), np.vstack([fil, minus[1:]])))
    return out


@dataclass(frozen=True)
class MeshSizes:
    """Element sizes (mm): ``contact`` within ``contact_radius`` of each contact point, growing
    to ``mesh_zone`` within ``zone_radius`` of the pitch point, to ``far`` on the other teeth and
    ``body`` inside the gear bodies. Nothing is refined off the loaded teeth: a folded element
    there (a far tooth's root fillet, a tip coming into mesh at coarse sizes) is straightened
    instead (``straighten_folded``)."""

    contact: float = 0.04
    contact_radius: float = 0.25
    mesh_zone: float = 0.5
    zone_radius: float = 12.0
    far: float = 4.0
    body: float = 8.0


def gear_pair_mesh(bodies, contact_points, sizes: MeshSizes, bore_radius, zone_centre,
                   contact_teeth):
    """Mesh two gears.

    Parameters
    ----------
    bodies : list of (name, Gear, angle, centre[, sides])
        The gears, each with the angle of its tooth 0's centre line and its centre, and
        optionally its teeth's modified sides (``modified_sides``).
    contact_points : (P, 2) array
        Where the teeth touch (refined to ``sizes.contact``).
    contact_teeth : list of lists
        For each body, the teeth whose "+" flank and tip are contact surfaces, in pair order
        (the i-th tooth of one body meshes with the i-th of the other).

    Returns
    -------
    Mesh with element sets and hub node sets named after the bodies (``PINION``,
    ``PINION_HUB``) and edge sets ``<NAME>_T<k>`` (tooth k's "+" flank and tip).
    """
    gmsh = start_gmsh()
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.model.add("pair")
        geo = gmsh.model.geo
        surf, hubs, flank_curves = {}, {}, {}
        radii = np.broadcast_to(np.asarray(bore_radius, float), (len(bodies),))
        for (name, gear, angle, centre, *rest), teeth, bore in zip(bodies, contact_teeth, radii,
                                                                  strict=True):
            loop, flanks, cen = gear_outline_curves(geo, gear, angle, centre,
                                                    sides=rest[0] if rest else None)
            hole, arcs = bore_curves(geo, centre, float(bore), cen)
            surf[name] = geo.addPlaneSurface([loop, hole])
            hubs[name] = arcs
            flank_curves[name] = {k: flanks[k % gear.teeth][1:] for k in teeth}
        cps = [geo.addPoint(x, y, 0.0) for x, y in np.atleast_2d(contact_points)]
        zc = geo.addPoint(zone_centre[0], zone_centre[1], 0.0)
        geo.synchronize()
        fld = gmsh.model.mesh.field
        fields = [
            threshold_field(fld, distance_field(fld, points=cps), sizes.contact, sizes.far,
                            sizes.contact_radius, sizes.contact_radius + 20 * sizes.mesh_zone),
            threshold_field(fld, distance_field(fld, points=[zc]), sizes.mesh_zone, sizes.body,
                            sizes.zone_radius, 4 * sizes.zone_radius),
        ]
        outline = [c for _, c in gmsh.model.getEntities(1)]
        fields.append(threshold_field(fld, distance_field(fld, curves=outline), sizes.far,
                                      sizes.body, 0.5, 15.0))
        fmin = fld.add("Min")
        fld.setNumbers(fmin, "FieldsList", fields)
        fld.setAsBackgroundMesh(fmin)
        for opt, val in (("Mesh.MeshSizeExtendFromBoundary", 0), ("Mesh.MeshSizeFromPoints", 0),
                         ("Mesh.MeshSizeFromCurvature", 0), ("Mesh.RecombineAll", 1),
                         ("Mesh.Algorithm", 8), ("Mesh.RecombinationAlgorithm", 1),
                         ("Mesh.ElementOrder", 2),
                         ("Mesh.SecondOrderIncomplete", 1)):
            gmsh.option.setNumber(opt, val)
        gmsh.model.mesh.generate(2)
        mesh = collect_mesh(gmsh, surf, hubs, flank_curves)
        # the loaded teeth: a tooth's depth around each contact, in the zone; a tooth coming
        # into mesh is not loaded, and its tip may fold at coarse sizes (a corner refined nearby)
        depth = max(gear.tip_radius - gear.root_radius for _, gear, *_ in bodies)
        straighten_folded(mesh, keep=[(np.atleast_2d(contact_points), depth),
                                      (np.asarray(zone_centre), sizes.zone_radius)])
        check_jacobians(mesh)
        return mesh
    finally:
        gmsh.finalize()


def _shape_derivatives(kind):
    """dN/dxi and dN/deta (P, n) at the Gauss points (CPE8: 3 x 3, serendipity
    quadrilateral on [-1, 1]^2; CPE6: 3, quadratic triangle on r, s >= 0, r + s <= 1)."""
    if kind == "CPE8":
        g = (-np.sqrt(0.6), 0.0, np.sqrt(0.6))
        pts = np.array([(a, b) for a in g for b in g])
        x, y = pts[:, 0:1], pts[:, 1:2]
        a, b = np.array([-1.0, 1.0, 1.0, -1.0]), np.array([-1.0, -1.0, 1.0, 1.0])
        dx = np.hstack([0.25 * a * (1 + b * y) * (2 * a * x + b * y),
                        -x * (1 - y), 0.5 * (1 - y * y), -x * (1 + y), -0.5 * (1 - y * y)])
        dy = np.hstack([0.25 * b * (1 + a * x) * (a * x + 2 * b * y),
                        -0.5 * (1 - x * x), -y * (1 + x), 0.5 * (1 - x * x), -y * (1 - x)])
        return dx, dy
    pts = np.array([(1 / 6, 1 / 6), (2 / 3, 1 / 6), (1 / 6, 2 / 3)])
    r, q = pts[:, 0:1], pts[:, 1:2]
    t = 1 - r - q
    z = np.zeros_like(r)
    dr = np.hstack([1 - 4 * t, 4 * r - 1, z, 4 * (t - r), 4 * q, -4 * q])
    ds = np.hstack([1 - 4 * t, z, 4 * q - 1, -4 * r, 4 * r, 4 * (t - q)])
    return dr, ds


def min_jacobians(mesh):
    """Smallest Jacobian determinant of each element over its Gauss points (where CalculiX
    checks it), by type: {type: (E,) array} (mm^2 per unit reference area; <= 0: folded)."""
    out = {}
    for kind, (_, conn) in mesh.elements.items():
        p = mesh.nodes[conn - 1]  # (E, n, 2)
        dx, dy = _shape_derivatives(kind)
        xa, ya = p[..., 0] @ dx.T, p[..., 1] @ dx.T
        xb, yb = p[..., 0] @ dy.T, p[..., 1] @ dy.T
        out[kind] = np.min(xa * yb - ya * xb, axis=1)
    return out


def straighten_folded(mesh, keep=None):
    """Put the midside nodes of folded elements back on their straight edges (in place).

    A coarse quadratic element on a tight concave curve (a far tooth's root fillet) folds when
    its midside node is put on the curve; on the chord it is valid, at a geometric error of
    ``h^2 / (8 rho)`` on a boundary that carries no contact. ``keep``, a list of (points,
    radius): elements with a corner within ``radius`` of one of the (P, 2) ``points`` of each
    are never changed (the loaded teeth; a folded element there is left for
    ``check_jacobians`` to refuse). Returns the number repaired."""
    n = 0
    for kind, det in min_jacobians(mesh).items():
        conn = mesh.elements[kind][1]
        nc = CORNERS[kind]
        for row in conn[det <= 0]:
            corners = mesh.nodes[row[:nc] - 1]
            if keep and all(_near(corners, *k) for k in keep):
                continue
            for i in range(nc):
                mesh.nodes[row[nc + i] - 1] = 0.5 * (corners[i] + corners[(i + 1) % nc])
            n += 1
    return n


def _near(corners, points, radius):
    points = np.atleast_2d(points)
    return np.min(np.linalg.norm(corners[:, None] - points[None], axis=2)) < radius


def check_jacobians(mesh):
    """Refuse a mesh with a folded element (CalculiX would stop on its Jacobian)."""
    for kind, det in min_jacobians(mesh).items():
        bad = np.flatnonzero(det <= 0)
        if bad.size:
            x, y = mesh.nodes[mesh.elements[kind][1][bad[0], 0] - 1]
            raise RuntimeError(f"{bad.size} folded {kind} elements (first near x = {x:.3f}, "
                               f"y = {y:.3f} mm): refine the mesh sizes")


def surface_integral(mesh, edges, nodal):
    """Integral over a surface (edge set) of a nodal field, per unit thickness: Simpson's rule
    on each quadratic edge (corner, midside, corner) with its chord length, exact for a field
    quadratic along the edge. ``nodal`` maps node ids to values (missing nodes count 0)."""
    rows = {}
    for _, (ids, conn) in mesh.elements.items():
        rows.update(zip(ids.tolist(), conn, strict=True))
    total = 0.0
    for eid, face in edges:
        row = rows[eid]
        nc = (row.size) // 2
        a, b, m = row[face - 1], row[face % nc], row[nc + face - 1]
        length = np.linalg.norm(mesh.nodes[b - 1] - mesh.nodes[a - 1])
        f = [nodal.get(int(n), 0.0) for n in (a, m, b)]
        total += length * (f[0] + 4.0 * f[1] + f[2]) / 6.0
    return total


def _ccw(xy, row, kind):
    """The element's node order made counter-clockwise (CalculiX wants positive area)."""
    nc = CORNERS[kind]
    p = xy[row[:nc] - 1]
    area = np.sum(p[:, 0] * np.roll(p[:, 1], -1) - np.roll(p[:, 0], -1) * p[:, 1])
    if area >= 0:
        return row
    corners = [0, *range(nc - 1, 0, -1)]
    mids = [nc + i for i in range(nc - 1, -1, -1)]
    return row[corners + mids]


def collect_mesh(gmsh, surf, hubs, flank_curves):
    """The ``Mesh`` of gmsh's current (generated, quadratic) model.

    Parameters
    ----------
    gmsh : module
        The initialized ``gmsh`` module (``meshing.start_gmsh``), its model meshed.
    surf : dict
        Body name -> its plane surface tag; each body's elements are its element set.
    hubs : dict
        Body name -> curve tags whose nodes are its node set ``<NAME>_HUB``.
    flank_curves : dict
        Body name -> {k: curve tags}: the contact surface ``<NAME>_T<k>`` (edge set, and node
        set ``<NAME>_T<k>_NODES``).

    Returns
    -------
    Mesh
        Nodes renumbered 1..N in gmsh's tag order, elements 1..E counter-clockwise (CPE8,
        CPE6); raises RuntimeError on any other element type.
    """
    tags, xyz, _ = gmsh.model.mesh.getNodes()
    order = np.argsort(tags)
    tags = tags[order]
    xy = xyz.reshape(-1, 3)[order, :2]
    new_id = np.zeros(int(tags.max()) + 1, dtype=np.int64)
    new_id[tags] = np.arange(1, tags.size + 1)
    blocks = {kind: ([], []) for kind in GMSH_TYPES.values()}
    element_sets, node_sets, edge_sets, edge_of = {}, {}, {}, {}
    eid = 0
    for name, s in surf.items():
        etypes, _, enodes = gmsh.model.mesh.getElements(2, s)
        ids = []
        for et, nodes in zip(etypes, enodes, strict=True):
            kind = GMSH_TYPES.get(int(et))
            if kind is None:
                raise RuntimeError(f"unexpected gmsh element type {et} (want quadratic "
                                   f"quadrilaterals and triangles)")
            nc = CORNERS[kind]
            for row in new_id[nodes.astype(np.int64)].reshape(-1, 2 * nc):
                row = _ccw(xy, row, kind)
                eid += 1
                blocks[kind][0].append(eid)
                blocks[kind][1].append(row)
                ids.append(eid)
                for e in range(nc):
                    a, b = row[e], row[(e + 1) % nc]
                    edge_of[(min(a, b), max(a, b))] = (eid, e + 1)
        element_sets[name] = np.array(ids)
        node_sets[f"{name}_HUB"] = _curve_nodes(gmsh, hubs[name], new_id)
        for k, curves in flank_curves[name].items():
            node_sets[f"{name}_T{k}_NODES"] = _curve_nodes(gmsh, curves, new_id)
            edges = []
            for c in curves:
                _, _, lnodes = gmsh.model.mesh.getElements(1, c)
                for ln in lnodes:
                    for a, b in new_id[ln.astype(np.int64)].reshape(-1, 3)[:, :2]:
                        edges.append(edge_of[(min(a, b), max(a, b))])
            edge_sets[f"{name}_T{k}"] = sorted(set(edges))
    elements = {kind: (np.array(ids, dtype=np.int64), np.array(rows, dtype=np.int64))
                for kind, (ids, rows) in blocks.items() if ids}
    return Mesh(xy, elements, node_sets, element_sets, edge_sets)


def _curve_nodes(gmsh, curves, new_id):
    on = set()
    for c in curves:
        nt, _, _ = gmsh.model.mesh.getNodes(1, c, includeBoundary=True)
        on.update(new_id[nt.astype(np.int64)].tolist())
    return np.array(sorted(on))
