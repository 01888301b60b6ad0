"""A case's objects: its gear pair, flanks and body springs, its MUBOCO-PR model (with the
``"analytic"`` stiffnesses from ``fuzzygear.stiffness``) and the solvers' settings; mm, N, s,
rad.
"""

import numpy as np

from ..errors import InputError
from ..geometry import Gear, GearPair
from ..model import ContactLaw, MubocoPR, ToothLaw
from .schema import CaseConfig, GearSection, GeometrySection


def _gear(geo: GeometrySection, side: str, teeth_default) -> Gear:
    own: GearSection = getattr(geo, side)
    name = f"geometry.{side}"

    def pick(key, default=None):
        v = getattr(own, key)
        if v is not None:
            return v
        shared = getattr(geo, key, None)
        return shared if shared is not None else default

    z = pick("teeth")
    if z is None:
        raise InputError(f"{name}.teeth", "missing: give geometry.teeth or per gear")
    m, x = geo.module, pick("profile_shift", 0.0)
    da = pick("tip_diameter") or m * (z + 2 * pick("addendum_coefficient") + 2 * x)
    df = pick("root_diameter") or m * (z - 2 * pick("dedendum_coefficient") + 2 * x)
    rho = pick("fillet_radius", 0.38 * m)
    thin = own.thinning if own.thinning is not None else 0.5 * geo.backlash
    return Gear(
        teeth=z, module=m, pressure_angle=np.radians(geo.pressure_angle_deg),
        tip_radius=0.5 * da, root_radius=0.5 * df, face_width=pick("face_width"),
        profile_shift=x, thinning=thin, fillet_radius=rho, name=name,
    )


def build_pair(geo: GeometrySection) -> GearPair:
    """The gear pair; the centre distance defaults to the reference m (z1 + z2) / 2."""
    p, g = _gear(geo, "pinion", geo.teeth), _gear(geo, "gear", geo.teeth)
    a = geo.centre_distance or 0.5 * geo.module * (p.teeth + g.teeth)
    return GearPair(p, g, a)


def bore_radii(geo: GeometrySection, pair: GearPair):
    """Hub radii (pinion, gear), mm, or None where no bore radius is given; each must lie inside
    its gear's root circle (named as the user wrote it: per gear or shared)."""
    out = []
    for side, g in (("pinion", pair.pinion), ("gear", pair.gear)):
        own = getattr(geo, side).bore_radius
        r, key = (own, f"geometry.{side}.bore_radius") if own is not None else (
            geo.bore_radius, "geometry.bore_radius")
        if r is not None and r >= g.root_radius:
            raise InputError(key, f"{r:g} mm must lie inside the {side}'s root circle "
                                  f"(radius {g.root_radius:g} mm)")
        out.append(r)
    return tuple(out)


def build_body(case: CaseConfig, pair: GearPair):
    """The bodies' hub-to-rim torsional springs, or None for rigid bodies (no bore radius
    given, or ``model.body.compliance = false``)."""
    from ..model.body import BodyCompliance, annulus_torsional_stiffness

    b, m = case.model.body, case.material
    radii = bore_radii(case.geometry, pair)
    given = (b.k_pinion, b.k_gear)
    if b.compliance is False or (b.compliance is None and radii == (None, None)
                                 and given == (None, None)):
        return None
    ks = []
    for side, g, r, k in zip(("pinion", "gear"), (pair.pinion, pair.gear), radii, given,
                             strict=True):
        if k is None and r is None:
            raise InputError(f"model.body.k_{side}", "missing: body compliance needs "
                             "geometry.bore_radius or the stiffness itself (N mm/rad)")
        ks.append(k if k is not None else annulus_torsional_stiffness(
            m.E, m.nu, g.face_width, r, g.root_radius))
    return BodyCompliance(*ks, *radii)


def build_model(case: CaseConfig) -> MubocoPR:
    """The MUBOCO-PR model of a case; ``"analytic"`` stiffnesses come from the geometry
    (``fuzzygear.stiffness``)."""
    t, c = case.model.tooth, case.model.contact
    pair = build_pair(case.geometry)
    tooth = ToothLaw(t.k_phi, t.c_phi or 0.0, t.n_kphi, t.n_cphi, t.T0, t.phi0,
                     t.joint_radius_offset, t.joint_angle)
    contact = ContactLaw(c.k_con, c.c_con or 0.0, c.m1, c.m2, c.m3)
    if "analytic" in (t.k_phi, c.k_con):
        from dataclasses import replace

        from ..stiffness import analytic_parameters

        ap = analytic_parameters(pair, tooth, case.material.E, case.material.nu,
                                 bore_radii(case.geometry, pair))
        if t.k_phi == "analytic":
            tooth = replace(tooth, k_phi=ap.k_phi)
        if c.k_con == "analytic":
            contact = replace(contact, k_con=ap.k_con)
    body = build_body(case, pair)
    return MubocoPR(pair=pair, tooth=tooth, contact=contact, torque=case.load.torque,
                    driver=case.load.driver, body=body,
                    flanks=build_flanks(case.geometry, pair),
                    damping=damping_target(case, body is not None))


def damping_target(case: CaseConfig, compliant: bool):
    """The damping a dynamic run derives (``model.damping``, ``model.damping.resolved``): the
    mesh damping ratio where the case gives neither c_phi nor c_con (an explicit 0 stays 0:
    undamped on purpose), and with body compliance the bodies' ratio; None when there is none
    to derive. The static solver reads neither."""
    from ..model import DampingTarget

    d, t, c = case.model.damping, case.model.tooth, case.model.contact
    mesh = d.mesh_ratio if t.c_phi is None and c.c_con is None else None
    body = d.body_ratio if compliant else 0.0
    return None if mesh is None and not body else DampingTarget(mesh, body)


def build_flanks(geo: GeometrySection, pair: GearPair):
    """The pinion's and the gear's ``FlankSpec`` (per-gear keys over shared ones), or None
    when both flanks are exact involutes."""
    from ..geometry.flank import FlankInput, flank_spec

    specs = []
    for side in ("pinion", "gear"):
        own = getattr(geo, side)
        given = {}
        for key in FlankInput.__dataclass_fields__:
            v = getattr(own, key, None)
            v = getattr(geo, key, None) if v is None else v
            if v is not None:
                given[key] = tuple(v) if isinstance(v, list) else v
        specs.append(flank_spec(pair, side, FlankInput(**given)))
    from ..geometry.bounds import check_runout

    check_runout(pair, specs[0].runout, specs[1].runout)  # the pair still runs, not jams
    return None if all(s.perfect for s in specs) else tuple(specs)


def solver_cycles(case: CaseConfig) -> int:
    """Mesh cycles the static solver covers: ``solver.cycles``, or for ``"revolution"`` the
    hunting-tooth period lcm(z1, z2) (every tooth of one gear meets every tooth of the other
    it can meet)."""
    import math

    c = case.solver.cycles
    if c != "revolution":
        return c
    p = build_pair(case.geometry)
    return math.lcm(p.pinion.teeth, p.gear.teeth)


def _driven_bore(case: CaseConfig) -> float:
    """Hub radius of the driven gear's body (0, a solid disc, when none is given), mm."""
    pair = build_pair(case.geometry)
    r = bore_radii(case.geometry, pair)[1 if case.load.driver == "pinion" else 0]
    return 0.0 if r is None else r


def dynamic_settings(case: CaseConfig):
    """The dynamics section as solver settings."""
    from ..model.dynamics import DynamicSettings

    d = case.dynamics
    extra = tuple(d.extra_inertia)  # the case's (pinion, gear), the solver's (driver, driven)
    return DynamicSettings(
        speed=d.speed, speed_ramp=tuple(d.speed_ramp), torque_ramp=tuple(d.torque_ramp),
        settle=d.settle, cycles=d.cycles, bore_radius=_driven_bore(case),
        extra_inertia=extra if case.load.driver == "pinion" else extra[::-1],
        density=case.material.density, rtol=d.rtol,
        atol=d.atol, initial_speed=d.initial_speed,
    )


def fem_settings(case: CaseConfig):
    """The fem section as FE settings and material."""
    from ..fem.deck import Material
    from ..fem.mesh import MeshSizes
    from ..fem.reference import FemSettings

    f = case.fem
    radii = bore_radii(case.geometry, build_pair(case.geometry))
    if None in radii:
        raise InputError("geometry.bore_radius", "missing: the FE model holds the gears at "
                         "their hubs; give the hub radius (mm)")
    if case.load.driver == "gear":
        radii = radii[::-1]  # the FE bodies are in the solver's roles: driver first
    bore = radii[0] if radii[0] == radii[1] else radii
    sizes = MeshSizes(f.contact_size, f.contact_radius, f.zone_size, f.zone_radius,
                      f.far_size, f.body_size)
    settings = FemSettings(bore, sizes, f.penalty, tuple(f.step_factors), max_nodes=f.max_nodes)
    return settings, Material(case.material.E, case.material.nu)


def ltca_model(case: CaseConfig, model=None):
    """The case as the loaded tooth contact analysis sees it (``ltca.LtcaModel``); ``model``:
    the case's MUBOCO-PR model when the caller has built it (a study's run replaces its torque
    there), whose pair, load and flanks it takes."""
    from ..ltca.system import LtcaModel, LtcaSettings

    model = model or build_model(case)
    radii = bore_radii(case.geometry, model.pair)
    if None in radii:
        raise InputError("geometry.bore_radius", "missing: the loaded tooth contact analysis "
                         "holds the gears at their hubs; give the hub radius (mm)")
    lt = case.ltca.model_dump()
    limits = {k: lt.pop(k) for k in ("max_nodes", "max_positions")}
    return LtcaModel(model.pair, float(model.torque), radii, case.material.E, case.material.nu,
                     model.driver, model.flanks, LtcaSettings(**lt), **limits)
