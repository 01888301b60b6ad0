"""A case's dynamics on its mesh law (issue 32, part 2): the mesh-law model of
``model.meshdynamics`` wired from the case (mm, N, s, rad; mass t, inertia t mm^2).

* **The law**: ``analysis.meshlaw.mesh_law`` of the case by the LTCA (or MUBOCO-PR's statics,
  ``solver = "static"``), both flanks, at ``LAW_TORQUES`` times the case's load (from light
  loads, where the contact's stiffness grows, to four times it: a dynamic mesh force near
  resonance reaches about three times the static one), the case's load among them.
* **The inertia**: the driven gear's whole, as MUBOCO-PR's dynamics has it with rigid bodies
  (``dynamics.build_system``: the disc from ``geometry.bore_radius`` to the root circle, every
  tooth about the centre, ``dynamics.extra_inertia``), reduced to its base circle, the driver's
  speed prescribed: m_e = J2 / rb2^2 (MUBOCO-PR's ``m_eq``).
* **The bodies**: the LTCA's law holds each gear at its hub, so the bodies' compliance from the
  hub to the flank is in the table (quasi-static: their inertia moves with the gear);
  ``model.body``'s springs, MUBOCO-PR's model of the same twist, are not added again.
* **The damping**: ``model.damping.mesh_ratio`` of critical on the mean local mesh stiffness
  at the static state, where the case leaves ``c_phi`` and ``c_con`` unset (as MUBOCO-PR's
  default); where it gives them, the damping ratio those give MUBOCO-PR's mesh mode
  (``periodic.mesh_mode``), so that both models of the case are damped alike.
"""

from dataclasses import dataclass, replace

import numpy as np

from ..errors import InputError

# the law's torques, as multiples of the case's load (1 among them: the law passes through
# the solver's own curve at the case's load)
LAW_TORQUES = np.array([0.05, 0.1, 0.2, 0.35, 0.5, 0.75, 1.0, 1.5, 2.0, 3.0, 4.0])


@dataclass(frozen=True)
class LawDynamics:
    """The mesh-law model of a case: its ``cycle_map`` (``meshdynamics.LawCycleMap``), the
    ``law`` (``meshlaw.MeshLaw``) and where its damping ratio came from (``ratio_source``)."""

    cycle_map: object
    law: object
    ratio: float
    ratio_source: str


def law_dynamics(case, law=None, torques=None, positions=None, solver="ltca", steps=256,
                 ratio=None) -> LawDynamics:
    """The mesh-law dynamic model of ``case`` (module docstring); ``law`` a ready
    ``MeshLaw`` of the case (else computed at ``torques`` N mm, default ``LAW_TORQUES`` times
    the load, both flanks, on ``positions`` positions, default ``solver.positions``);
    ``ratio`` the mesh damping ratio in place of the case's; ``steps`` a mesh cycle."""
    from ..case import build_model, dynamic_settings
    from ..model.dynamics import build_system
    from ..model.meshdynamics import LawCycleMap, mesh_damping, reduced_mass
    from .meshlaw import mesh_law

    model = build_model(case)
    ds = dynamic_settings(case)
    load = float(case.load.torque)
    if law is None:
        t = np.abs(load) * LAW_TORQUES if torques is None else np.abs(torques)
        law = mesh_law(case, np.r_[-t[::-1], t], positions or case.solver.positions, solver)
    pair = model.mesh_pair
    rb2 = pair.gear.base_radius
    j2 = build_system(replace(model, body=None), ds, 0.0, 0.0).mass[0, 0]
    mass = reduced_mass(j2, rb2)
    if ratio is not None:
        source = "given"
    elif model.damping is not None and model.damping.mesh_ratio is not None:
        ratio, source = model.damping.mesh_ratio, "model.damping.mesh_ratio"
    else:
        ratio, source = _muboco_ratio(model, ds), "MUBOCO-PR's mesh mode with c_phi and c_con"
    table = law.table()
    f = load / rb2
    cm = LawCycleMap(table, mass, mesh_damping(table, mass, f, ratio), f, rb2, pair.pinion.teeth,
                     steps)
    return LawDynamics(cm, law, float(ratio), source)


def _muboco_ratio(model, settings):
    """The damping ratio of MUBOCO-PR's mesh mode, the model's own c_phi and c_con."""
    from ..model.damping import resolved
    from ..model.periodic import CycleMap, mesh_mode

    cm = CycleMap(resolved(model, settings), settings)
    return max(mesh_mode(cm, settings.speed)[1], 0.0)


def default_speeds(dyn: LawDynamics, count=11, span=(0.5, 1.5)):
    """Pinion speeds (rad/s) from ``span[0]`` to ``span[1]`` times the law's linear mesh
    resonance sqrt(k_mean / m_e) / z1."""
    cm = dyn.cycle_map
    w = cm.natural_frequency / cm.z1
    return np.linspace(span[0] * w, span[1] * w, count)


def law_sweep(dyn: LawDynamics, speeds, method="periodic", progress=None, executor=None,
              settle=30, max_settle=300):
    """The sweep of ``dyn`` at ``speeds`` (rad/s) by ``method``: "periodic" (run-up, run-down
    and the branches between through the folds, ``continuation.periodic_sweep``), "run-up" or
    "run-down" (time integration, ``continuation.integrated_pass``); ``progress`` as theirs
    (``(done, total)`` for the periodic sweep, ``(done)`` for a pass)."""
    from ..model import continuation

    if method == "periodic":
        return continuation.periodic_sweep(None, speeds, progress=progress, executor=executor,
                                           cycle_map=dyn.cycle_map)
    if method in ("run-up", "run-down"):
        return continuation.integrated_pass(None, speeds, direction=method.split("-")[1],
                                            settle=settle, max_settle=max_settle,
                                            cycle_map=dyn.cycle_map, progress=progress)
    raise InputError("--method", f"the mesh-law dynamics run periodic, run-up or run-down, "
                     f"got {method!r}")


def describe(dyn: LawDynamics) -> str:
    """One line on the model: the law's size and solver, k_mean, m_e, the damping."""
    cm, law = dyn.cycle_map, dyn.law
    k = cm.table.mean_stiffness(cm.load)
    extra = law.cycle_ratio.size - law.positions
    return (f"mesh law ({law.solver}, {law.positions} positions + {extra} where the contacts "
            f"change or the STE curves, x {law.torque.size} torques): mean local stiffness "
            f"{1e-3 * k:.5g} N/µm at the static state, m_e = "
            f"{cm.mass:.5g} t, sqrt(k/m_e) = {cm.natural_frequency:.5g} rad/s; mesh damping "
            f"c_m = {cm.damping:.4g} N s/mm, {100 * dyn.ratio:.3g} % of critical "
            f"({dyn.ratio_source})")
