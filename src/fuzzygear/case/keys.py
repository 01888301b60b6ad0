"""Every key a config file may hold, with its unit, default and meaning.

The keys are walked from the config schema itself (``schema.CaseConfig`` and the study's
``[fuzzy]`` and ``[study]`` sections, ``study.StudyConfig``), so a key added to the schema
without a line here is an error (``key_rows`` raises), and the docs' config reference
(docs/guide/config.md) is this module's output, put there as the docs are built (``python -m
fuzzygear.case.keys`` prints it; a test checks the page). Units: mm, N, s, rad
throughout (torque N mm, stiffness per mm or per rad, E in MPa, density t/mm^3).
"""

from typing import get_args, get_origin

from pydantic import BaseModel

# path: (unit, meaning). ``geometry.pinion.*`` and ``geometry.gear.*`` take their shared key's.
_DOC = {
    "geometry.module": ("mm", "module m"),
    "geometry.teeth": ("-", "teeth of both gears (or per gear)"),
    "geometry.pressure_angle_deg": ("deg", "reference pressure angle"),
    "geometry.profile_shift": ("-", "profile-shift coefficient x"),
    "geometry.tip_diameter": ("mm", "tip diameter (default from addendum_coefficient)"),
    "geometry.root_diameter": ("mm", "root diameter (default from dedendum_coefficient)"),
    "geometry.addendum_coefficient": ("-", "addendum / m"),
    "geometry.dedendum_coefficient": ("-", "dedendum / m"),
    "geometry.face_width": ("mm", "face width b"),
    "geometry.fillet_radius": ("mm", "tip radius of the generating rack (default 0.38 m)"),
    "geometry.backlash": ("mm", "circumferential backlash at the reference circle, split "
                                "equally as tooth thinning"),
    "geometry.centre_distance": ("mm", "operating centre distance (default m (z1 + z2) / 2)"),
    "geometry.bore_radius": ("mm", "hub radius, inside the root circle: body twist, dynamics "
                                   "inertia, FE hubs"),
    "geometry.thinning": ("mm", "tooth thinning at the reference circle, per gear (default: "
                                "half the backlash)"),
    "geometry.tip_relief": ("mm", "tip relief C_a at the tip, along the flank normal"),
    "geometry.tip_relief_start": ("mm", "diameter where the tip relief starts (default: the "
                                        "highest point of single-tooth contact)"),
    "geometry.tip_relief_shape": ("-", "\"linear\", \"parabolic\" or \"arc\" (default "
                                       "linear)"),
    "geometry.root_relief": ("mm", "root relief C_f at the start of the active profile"),
    "geometry.root_relief_end": ("mm", "diameter where the root relief ends (default: the "
                                       "lowest point of single-tooth contact)"),
    "geometry.root_relief_shape": ("-", "\"linear\", \"parabolic\" or \"arc\""),
    "geometry.profile_crowning": ("mm", "profile crowning C_alpha: removed at both ends of the "
                                        "active profile, parabolic"),
    "geometry.profile_slope_modification": ("mm", "profile slope modification C_Halpha over the "
                                                  "active profile (+: more material at the "
                                                  "tip)"),
    "geometry.profile_slope_deviation": ("mm", "profile slope deviation f_Halpha (ISO 1328-1), "
                                               "the same sense"),
    "geometry.profile_form_amplitude": ("mm", "profile form deviation: amplitude of a sinusoid "
                                              "along the roll length"),
    "geometry.profile_form_period": ("mm", "its period in roll length (default: a third of the "
                                           "active profile)"),
    "geometry.pitch_deviations": ("mm", "single pitch deviations f_pt, one per tooth in mesh "
                                        "order, summing to zero (per gear only)"),
    "geometry.pitch_deviation_random": ("mm", "or single pitch deviations drawn uniformly in "
                                              "+-this value, their mean removed"),
    "geometry.pitch_seed": ("-", "seed of that draw (default 0)"),
    "geometry.runout": ("mm", "runout: eccentricity e of the gear's centre from its axis"),
    "geometry.runout_phase": ("rad", "its angle from tooth 0's centre line towards tooth 1"),
    "model.tooth.k_phi": ("N mm/rad^n_kphi", "joint spring stiffness; \"analytic\": from the "
                                             "geometry"),
    "model.tooth.c_phi": ("N mm (s/rad)^n_cphi", "joint damping (dynamics); unset with c_con: "
                                                 "from model.damping.mesh_ratio"),
    "model.tooth.n_kphi": ("-", "exponent of the spring law"),
    "model.tooth.n_cphi": ("-", "exponent of the damping law"),
    "model.tooth.T0": ("N mm", "joint preload torque"),
    "model.tooth.phi0": ("rad", "joint spring's unloaded angle"),
    "model.tooth.joint_radius_offset": ("mm", "joint's radial offset from the root circle"),
    "model.tooth.joint_angle": ("rad", "joint's angle from the tooth centre line towards the "
                                       "drive flank"),
    "model.contact.k_con": ("N/mm^m1", "contact stiffness; \"analytic\": Hertz line contact"),
    "model.contact.c_con": ("N (s/mm)^m2 / mm^m3", "contact damping (dynamics; unset: 0)"),
    "model.contact.m1": ("-", "exponent of the penetration in the stiffness term"),
    "model.contact.m2": ("-", "exponent of the penetration rate in the damping term"),
    "model.contact.m3": ("-", "exponent of the penetration in the damping term"),
    "model.body.compliance": ("-", "body twist between hub and root circle; on whenever a "
                                   "bore radius is given unless false (the paper's rigid "
                                   "bodies)"),
    "model.body.k_pinion": ("N mm/rad", "pinion body stiffness (replaces the annulus "
                                        "formula)"),
    "model.body.k_gear": ("N mm/rad", "gear body stiffness (replaces the annulus formula)"),
    "model.damping.mesh_ratio": ("-", "mesh mode's damping ratio (of critical) where neither "
                                      "c_phi nor c_con is given: c_phi follows from the model "
                                      "linearised at its static state"),
    "model.damping.body_ratio": ("-", "each body spring's damping ratio with body compliance: "
                                      "c = 2 zeta sqrt(k I)"),
    "material.E": ("MPa", "Young's modulus"),
    "material.nu": ("-", "Poisson's ratio"),
    "material.density": ("t/mm^3", "density (dynamics)"),
    "load.torque": ("N mm", "resisting torque on the driven gear"),
    "load.driver": ("-", "\"pinion\" or \"gear\" drives"),
    "solver.kind": ("-", "\"static\" or \"dynamic\" (MUBOCO-PR), \"ltca\" (loaded tooth "
                         "contact analysis), or \"fem\" (a study of the FE model)"),
    "solver.positions": ("-", "positions per mesh cycle"),
    "solver.cycles": ("-", "mesh cycles solved: a number, or \"revolution\" (lcm(z1, z2), the "
                           "hunting-tooth period)"),
    "solver.xtol": ("mm", "Newton tolerance"),
    "solver.max_iter": ("-", "Newton iterations at most"),
    "dynamics.speed": ("rad/s", "pinion speed after the ramp"),
    "dynamics.initial_speed": ("rad/s", "pinion speed before the ramp"),
    "dynamics.speed_ramp": ("s", "(start, end) of the cubic speed step"),
    "dynamics.torque_ramp": ("s", "(start, end) of the cubic load-torque step"),
    "dynamics.settle": ("s", "time after the ramps before the STE is read"),
    "dynamics.cycles": ("-", "mesh cycles read"),
    "dynamics.extra_inertia": ("t mm^2", "(pinion, gear) inertia added to the bodies "
                                         "(shafts)"),
    "dynamics.rtol": ("-", "integrator relative tolerance"),
    "dynamics.atol": ("rad", "integrator absolute tolerance"),
    "dynamics.mesh": ("-", "the mesh of `sweep`: \"muboco\" (MUBOCO-PR's pseudo-rigid teeth) or "
                           "\"ltca\" (the LTCA's mesh law F(c, delta), both flanks)"),
    "fem.contact_size": ("mm", "element size near the contact points"),
    "fem.contact_radius": ("mm", "radius around each contact point meshed at contact_size"),
    "fem.zone_size": ("mm", "element size on the loaded teeth"),
    "fem.zone_radius": ("mm", "radius around the pitch point meshed at zone_size"),
    "fem.far_size": ("mm", "element size on the other teeth"),
    "fem.body_size": ("mm", "element size in the gear bodies"),
    "fem.penalty": ("N/mm^3", "contact penalty: pressure per overclosure"),
    "fem.positions": ("-", "positions of `fuzzygear fem`"),
    "fem.step_factors": ("-", "the first hub rotations, as multiples of MUBOCO-PR's "
                              "estimate; more are added until two bracket the torque"),
    "fem.study_positions": ("-", "cycle ratios a study with solver.kind = \"fem\" evaluates"),
    "fem.max_nodes": ("-", "nodes a position's mesh may have, estimated from the sizes before "
                           "meshing (or `fuzzygear fem --max-nodes`)"),
    "ltca.patch": ("mm", "half-width of the influence coefficients' unit loads (default m / 15)"),
    "ltca.flank_size": ("mm", "element size on the loaded flank (default half the patch)"),
    "ltca.points": ("-", "load points on the flank"),
    "ltca.near_size": ("mm", "element size on the neighbouring teeth's flanks (default m / 12)"),
    "ltca.far_size": ("mm", "element size on the other teeth (default m)"),
    "ltca.body_size": ("mm", "element size in the gear body (default 2 m)"),
    "ltca.max_nodes": ("-", "nodes each gear's model may have, estimated before meshing "
                       "(about 10 kB each to factorise)"),
    "ltca.max_positions": ("-", "positions one curve may solve (solver.positions times the "
                           "mesh cycles)"),
    "fuzzy.levels": ("-", "membership levels mu_j = j/levels"),
    "fuzzy.scheme": ("-", "\"general\", \"reduced\", \"grid\", \"extended\" or "
                          "\"adaptive\""),
    "fuzzy.rtol": ("-", "adaptive: refine until no interval end is predicted to move by more "
                        "than this fraction of its level's width"),
    "fuzzy.points": ("-", "points per interval (grid)"),
    "fuzzy.extended": ("-", "parameters given the general form (extended)"),
    "fuzzy.parameters.PATH.shape": ("-", "\"triangular\", \"trapezoidal\", \"gaussian\" or "
                                         "\"piecewise\""),
    "fuzzy.parameters.PATH.values": ("PATH's", "triangular (lower, modal, upper), trapezoidal "
                                               "(a, b, c, d), gaussian (mean, sigma, k)"),
    "fuzzy.parameters.PATH.relative": ("-", "values as multiples of PATH's crisp value"),
    "fuzzy.parameters.PATH.mu": ("-", "piecewise: membership levels"),
    "fuzzy.parameters.PATH.lower": ("PATH's", "piecewise: lower ends of the alpha-cuts"),
    "fuzzy.parameters.PATH.upper": ("PATH's", "piecewise: upper ends of the alpha-cuts"),
    "fuzzy.parameters.PATH.tolerance_class": ("-", "ISO 1328-1 class A1..A11 (1..11) whose "
                                                   "tolerance bands a deviation"),
    "study.membership_at": ("-", "cycle ratios whose membership functions are drawn and "
                                 "printed"),
    "study.report_positions": ("-", "cycle ratios tabulated in the report"),
    "study.sobol_samples": ("-", "probabilistic twin: Saltelli base samples N (N (D + 2) runs; "
                                 "0: none)"),
    "study.sobol_seed": ("-", "seed of its scrambled Sobol' sequence"),
}


def _doc(path):
    for side in ("geometry.pinion.", "geometry.gear."):
        if path.startswith(side):
            return _DOC[f"geometry.{path[len(side):]}"]
    return _DOC[path]


def unit(path):
    """The unit of a config key (``model.tooth.k_phi`` -> ``N mm/rad^n_kphi``)."""
    return _doc(path)[0]


def _walk(cls, prefix=""):
    for name, f in cls.model_fields.items():
        a, path = f.annotation, prefix + name
        if isinstance(a, type) and issubclass(a, BaseModel):
            yield from _walk(a, path + ".")
        elif get_origin(a) is dict:
            yield from _walk(get_args(a)[1], path + ".PATH.")
        elif f.is_required():
            yield path, "required"
        else:
            yield path, _shown(f.default_factory() if f.default_factory else f.default)


def _shown(v):
    if v is None:
        return "-"
    if isinstance(v, float):
        return f"{v:g}"
    if isinstance(v, list):
        return "[" + ", ".join(_shown(x) for x in v) + "]"
    return f'"{v}"' if isinstance(v, str) else str(v)


def key_rows():
    """(key, unit, default, meaning) of every config key, in the schema's order."""
    from .study import StudyConfig

    rows = []
    for path, default in _walk(StudyConfig):
        if path.startswith("geometry.gear."):
            continue  # the same keys as geometry.pinion
        try:
            u, meaning = _doc(path)
        except KeyError:
            raise KeyError(f"config key {path} has no line in fuzzygear.case.keys") from None
        if path.startswith("geometry.pinion."):
            if path != "geometry.pinion.thinning":  # the one key without a shared value
                default = "shared value"
            path = path.replace("pinion", "{pinion,gear}", 1)
        rows.append((path, u, default, meaning))
    return rows


def markdown():
    """The config reference's table (docs/guide/config.md)."""
    out = ["| key | unit | default | meaning |", "| --- | --- | --- | --- |"]
    out += [f"| `{k}` | {u} | {d} | {m} |" for k, u, d, m in key_rows()]
    return "\n".join(out)


if __name__ == "__main__":
    print(markdown())
