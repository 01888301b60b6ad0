"""CalculiX decks of the 3D pair and one mesh position's STE from them (mm, N, MPa; STE um).

As the 2D reference (``fem.reference``): frictionless surface-to-surface contact with a linear
pressure-overclosure penalty on each touching pair's driver flank (slave) and driven flank
(master); the driver's hub cylinder held in x, y and z; the driven hub turned rigidly about its
axis (u = beta e_z x (x - c), u_z = 0) by prescribed rotations, one static step each; the held
hub's reaction moment about the driver's axis gives each step's torque, and the rotation that
carries the target, bracketed and interpolated (``bracket.search``), the STE ``r_b2 beta``.
Here the face's ends are free (no plane strain): the 3D tooth is the more compliant.
"""

import time
from pathlib import Path

import numpy as np

from ..model import MubocoPR, static_ste
from . import bracket
from .deck import Material, contact_lines, element_lines, id_lines, step_lines
from .run import hub_moment, read_reactions, run_ccx


def write_deck3d(path, mesh, material: Material, steps, pairs, penalty=1e8,
                 held="PINION", turned="GEAR"):
    """Write a deck of the ``Mesh3D``: ``held``'s hub fixed, one static step per entry of
    ``steps`` (the prescribed x, y displacements (n, 2) of ``turned``'s hub nodes, mm), a
    contact pair per (held tooth, turned tooth) of ``pairs``; the held hub's reactions
    printed (.dat) at every step."""
    out = ["*HEADING", "fuzzygear 3D finite-element reference", "*NODE"]
    out += [f"{i + 1}, {x:.10f}, {y:.10f}, {z:.10f}" for i, (x, y, z) in enumerate(mesh.nodes)]
    out += element_lines(mesh)
    for name in (f"{held}_HUB", f"{turned}_HUB"):
        out += [f"*NSET, NSET={name}", id_lines(mesh.node_sets[name], 16)]
    for k1, k2 in pairs:
        for name in (f"{held}_T{k1}", f"{turned}_T{k2}"):
            out.append(f"*SURFACE, NAME={name}, TYPE=ELEMENT")
            out += [f"{e}, S{f}" for e, f in mesh.face_sets[name]]
    out += ["*MATERIAL, NAME=STEEL", "*ELASTIC", f"{material.E}, {material.nu}"]
    for name in mesh.element_sets:
        out += [f"*SOLID SECTION, ELSET={name}, MATERIAL=STEEL"]
    out += contact_lines(pairs, held, turned, penalty,
                         [f"{held}_HUB, 1, 3, 0.", f"{turned}_HUB, 3, 3, 0."])
    hub = mesh.node_sets[f"{turned}_HUB"]
    for disp in steps:
        out += [*step_lines(hub, disp, held), "*END STEP"]
    Path(path).write_text("\n".join(out) + "\n")
    return path


def hub_rotations(mesh, turned, centre, betas):
    """x, y displacements (n, 2) of ``turned``'s hub nodes for rigid rotations ``betas`` (rad,
    counter-clockwise) about the axis through ``centre`` (x, y)."""
    rel = mesh.nodes[mesh.node_sets[f"{turned}_HUB"] - 1, :2] - np.asarray(centre)
    return [beta * np.column_stack([-rel[:, 1], rel[:, 0]]) for beta in betas]


def solve_position3d(model: MubocoPR, material: Material, mesh, pairs, c, folder,
                     step_factors=(1.4, 1.6), penalty=1e8, timeout=1200):
    """The 3D FE STE (um) of ``mesh`` (``mesh3d.pair_mesh3d`` at cycle ratio ``c``), its hub
    rotations bracketed.

    Returns a dict: ``ste_um``, the rotations ``betas`` (rad) and ``moments`` (N mm) of every
    step, ``rounds`` (CalculiX runs), ``ccx_s`` (their wall time, s); raises RuntimeError
    where no run brackets the target moment, or a run fails or exceeds ``timeout`` s."""
    p = model.mesh_pair
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    beta0 = static_ste(model, cycle=[c]).te[0] / p.gear.base_radius
    target = model.torque * p.pinion.base_radius / p.gear.base_radius
    spent = []

    def run(betas, rounds):
        deck = folder / f"pair3d_{rounds}.inp"
        disp = hub_rotations(mesh, "GEAR", (p.centre_distance, 0.0), betas)
        write_deck3d(deck, mesh, material, disp, pairs, penalty)
        t0 = time.perf_counter()
        dat = run_ccx(deck, 1, timeout=timeout)
        spent.append(time.perf_counter() - t0)
        reactions = read_reactions(dat)
        if len(reactions) != len(betas):
            raise RuntimeError(f"{dat}: {len(reactions)} result steps for {len(betas)} steps")
        return [{"beta": float(b), "moment": hub_moment(r, mesh.nodes[:, :2], (0.0, 0.0))}
                for b, r in zip(betas, reactions, strict=True)]

    br, steps, rounds = bracket.search(run, [f * beta0 for f in step_factors], target)
    b, m = [st["beta"] for st in steps], [st["moment"] for st in steps]
    if br is None:
        raise RuntimeError(f"{rounds} CalculiX runs did not bracket {target:.6g} N mm: "
                           f"rotations {b} rad carried {m} N mm")
    return {"ste_um": p.gear.base_radius * br.beta * 1e3, "betas": b, "moments": m,
            "target_moment": target, "rounds": rounds, "ccx_s": spent}
