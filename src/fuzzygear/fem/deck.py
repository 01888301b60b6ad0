"""CalculiX input decks (units: mm, N, MPa).

Plane strain (CPE8 and CPE6) with the face width as section thickness, frictionless
surface-to-surface contact with a linear pressure-overclosure penalty, the driving gear's hub
held, the driven gear's hub turned rigidly about its centre in steps (u = beta z x (x - c)).
"""

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Material:
    E: float = 206000.0  # MPa
    nu: float = 0.3


def id_lines(values, per=8):
    """``values`` as a deck's data lines, ``per`` to a line (CalculiX reads at most 16)."""
    values = list(values)
    return "\n".join(", ".join(str(v) for v in values[i:i + per])
                     for i in range(0, len(values), per))


def element_lines(mesh):
    """The elements of each of ``mesh``'s element sets, one ``*ELEMENT`` block a type, and
    the set of those blocks; a row of more than 16 entries (a C3D20R's 21) goes on over a
    second line, as CalculiX reads at most 16 a line."""
    out = []
    for name, members in mesh.element_sets.items():
        parts = []
        for kind, (ids, conn) in mesh.elements.items():
            rows = np.isin(ids, members)
            if rows.any():
                parts.append(f"{name}_{kind}")
                out.append(f"*ELEMENT, TYPE={kind}, ELSET={parts[-1]}")
                for e, r in zip(ids[rows], conn[rows], strict=True):
                    vals = [str(e), *map(str, r)]
                    out += ([", ".join(vals)] if len(vals) <= 16 else
                            [", ".join(vals[:16]) + ",", ", ".join(vals[16:])])
        out += [f"*ELSET, ELSET={name}", ", ".join(parts)]
    return out


def contact_lines(pairs, held, turned, penalty, boundary):
    """The linear pressure-overclosure interaction (``penalty`` MPa/mm), the ``boundary``
    lines of the hubs and a surface-to-surface pair per (held tooth, turned tooth) of
    ``pairs``, the held tooth's surface the slave."""
    out = ["*SURFACE INTERACTION, NAME=SI", "*SURFACE BEHAVIOR, PRESSURE-OVERCLOSURE=LINEAR",
           f"{penalty:g}, 0.01, 1e-4", "*BOUNDARY", *boundary]
    for k1, k2 in pairs:
        out += ["*CONTACT PAIR, INTERACTION=SI, TYPE=SURFACE TO SURFACE",
                f"{held}_T{k1}, {turned}_T{k2}"]
    return out


def step_lines(hub, disp, held, outputs=()):
    """A static step prescribing the x, y displacements ``disp`` (n, 2) mm of the ``hub``
    nodes, printing the held hub's reactions and ``outputs`` (the step's end not written)."""
    out = ["*STEP, INC=200", "*STATIC", "1., 1., 1e-6, 1.", "*BOUNDARY"]
    for n, (dx, dy) in zip(hub, disp, strict=True):
        out += [f"{n}, 1, 1, {dx:.12e}", f"{n}, 2, 2, {dy:.12e}"]
    return out + [f"*NODE PRINT, NSET={held}_HUB", "RF", *outputs]


def write_deck(path, mesh, material: Material, thickness, steps, pairs, penalty=1e8,
               held="PINION", turned="GEAR"):
    """Write a deck: ``held``'s hub fixed, one static step per entry of ``steps`` (the
    prescribed displacements (n, 2) of ``turned``'s hub nodes, mm), one contact pair per entry
    of ``pairs`` ((held tooth, turned tooth) indices, the held tooth's surface the slave);
    reactions of the held hub and each pair's total contact force are printed (.dat) and the
    nodal contact pressures written (.frd) at every step."""
    out = ["*HEADING", "fuzzygear finite-element reference, plane strain", "*NODE"]
    out += [f"{i + 1}, {x:.10f}, {y:.10f}" for i, (x, y) in enumerate(mesh.nodes)]
    out += element_lines(mesh)
    for name, ids in mesh.node_sets.items():
        out += [f"*NSET, NSET={name}", id_lines(ids, 16)]
    for name, edges in mesh.edge_sets.items():
        out.append(f"*SURFACE, NAME={name}, TYPE=ELEMENT")
        out += [f"{e}, S{f}" for e, f in edges]
    out += ["*MATERIAL, NAME=STEEL", "*ELASTIC", f"{material.E}, {material.nu}"]
    for name in mesh.element_sets:
        out += [f"*SOLID SECTION, ELSET={name}, MATERIAL=STEEL", f"{thickness}"]
    out += contact_lines(pairs, held, turned, penalty, [f"{held}_HUB, 1, 2, 0."])
    hub = mesh.node_sets[f"{turned}_HUB"]
    for disp in steps:
        out += step_lines(hub, disp, held, ["*CONTACT FILE", "CSTR"])
        for k1, k2 in pairs:
            out += [f"*CONTACT PRINT, SLAVE={held}_T{k1}, MASTER={turned}_T{k2}", "CF"]
        out.append("*END STEP")
    path.write_text("\n".join(out) + "\n")
    return path


def rotation_steps(mesh, turned, centre, betas):
    """Hub displacements of small rigid rotations beta (rad, CCW) about ``centre``:
    u = beta z x (x - c)."""
    rel = mesh.nodes[mesh.node_sets[f"{turned}_HUB"] - 1] - np.asarray(centre)
    return [beta * np.column_stack([-rel[:, 1], rel[:, 0]]) for beta in betas]
