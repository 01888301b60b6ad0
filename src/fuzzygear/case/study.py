"""The study file's schema: the case file plus ``[fuzzy]`` (which parameters are fuzzy, by
their config paths, and the transformation-method settings) and ``[study]`` (outputs).

    [fuzzy]
    levels = 6                 # membership levels mu_j = j/levels, j = 0..levels
    scheme = "grid"            # general | reduced | grid | extended | adaptive
    points = 7                 # points per interval (grid)
    extended = []              # parameters given the general form (extended)

    [fuzzy.parameters."model.tooth.k_phi"]
    shape = "triangular"       # triangular | trapezoidal | gaussian | piecewise
    values = [0.80e7, 1.15e7, 1.50e7]
"""

import hashlib
import json
from typing import Literal

from pydantic import Field, model_validator

from ..errors import InputError
from ..fuzzy import (
    GaussianFuzzyNumber,
    PiecewiseLinearFuzzyNumber,
    TrapezoidalFuzzyNumber,
    TriangularFuzzyNumber,
)
from .build import build_body, build_model, build_pair
from .reader import leaf_paths, read_toml
from .schema import CaseConfig, _FlankKeys, _Section
from .validate import validate

_SHAPES = {"triangular": 3, "trapezoidal": 4, "gaussian": 3}


class FuzzyParameter(_Section):
    """One fuzzy parameter. ``values``: triangular (lower, modal, upper); trapezoidal
    (a, b, c, d); gaussian (mean, sigma, k: truncated at k sigma). ``piecewise``: ``mu``,
    ``lower``, ``upper`` lists of alpha-cuts. ``relative``: triangular or trapezoidal values
    as multiples of the crisp value (e.g. of ``k_phi = "analytic"``: [0.7, 1.0, 1.3])."""

    shape: Literal["triangular", "trapezoidal", "gaussian", "piecewise"] = "triangular"
    values: list[float] | None = None
    relative: list[float] | None = None
    mu: list[float] | None = None
    lower: list[float] | None = None
    upper: list[float] | None = None
    tolerance_class: int | None = None

    def number(self, crisp=None, tolerance=None):
        """The fuzzy number; ``crisp``: the config's value, which ``relative`` multiplies;
        ``tolerance``: the band (mm) of ``tolerance_class`` for this parameter."""
        if self.tolerance_class is not None:
            if self.values is not None or self.relative is not None:
                raise ValueError("tolerance_class takes the place of values")
            return self.model_copy(update={"values": list(tolerance),
                                           "tolerance_class": None}).number()
        if self.relative is not None:
            if self.values is not None or self.shape not in ("triangular", "trapezoidal"):
                raise ValueError("relative takes the place of values, for a triangular or "
                                 "trapezoidal shape")
            if crisp is None:
                raise ValueError("relative needs a crisp value of the parameter to multiply")
            return self.model_copy(update={"values": [r * crisp for r in self.relative],
                                           "relative": None}).number()
        if self.shape == "piecewise":
            if self.mu is None or self.lower is None or self.upper is None:
                raise ValueError("piecewise needs mu, lower and upper")
            return PiecewiseLinearFuzzyNumber(self.mu, self.lower, self.upper)
        n = _SHAPES[self.shape]
        if self.values is None or len(self.values) != n:
            raise ValueError(f"{self.shape} needs {n} values")
        cls = {"triangular": TriangularFuzzyNumber, "trapezoidal": TrapezoidalFuzzyNumber,
               "gaussian": GaussianFuzzyNumber}[self.shape]
        return cls(*self.values)


class FuzzySection(_Section):
    levels: int = Field(6, ge=1, le=50)
    scheme: Literal["general", "reduced", "grid", "extended", "adaptive"] = "grid"
    points: int = Field(7, ge=2, le=101)
    rtol: float = Field(1e-3, gt=0, lt=1)
    extended: list[str] = []
    parameters: dict[str, FuzzyParameter]

    @model_validator(mode="after")
    def _names(self):
        if not self.parameters:
            raise ValueError("at least one fuzzy parameter is needed")
        bad = set(self.extended) - set(self.parameters)
        if bad:
            raise ValueError(f"extended names parameters that are not fuzzy: {sorted(bad)}")
        return self


class StudySection(_Section):
    membership_at: list[float] = Field(default_factory=lambda: [0.2])
    report_positions: list[float] = Field(default_factory=lambda: [0.0, 0.2, 0.5, 0.8])
    # the probabilistic twin (fuzzy.probabilistic): Saltelli base samples, 0 = none
    sobol_samples: int = Field(0, ge=0, le=1 << 20)
    sobol_seed: int = Field(0, ge=0)


class StudyConfig(CaseConfig):
    fuzzy: FuzzySection
    study: StudySection = StudySection()

    @property
    def case(self) -> CaseConfig:
        return validate(CaseConfig, self.model_dump(exclude={"fuzzy", "study"}))

    def fuzzy_numbers(self) -> dict:
        crisp = crisp_values(self.case) if any(
            fp.relative is not None for fp in self.fuzzy.parameters.values()) else {}
        return {p: fp.number(crisp.get(p), tolerance_band(self.case, p, fp))
                for p, fp in self.fuzzy.parameters.items()}

    def fingerprint(self) -> str:
        """Hash of everything that decides the evaluations: not the [study] output options, and
        not a solver's own section ([fem], [dynamics], [ltca]) unless it is the study's."""
        own = {"fem": "fem", "dynamic": "dynamics", "ltca": "ltca"}
        skip = {"study"} | {sec for kind, sec in own.items() if self.solver.kind != kind}
        data = _without_later_defaults(self.model_dump(exclude=skip))
        return hashlib.sha256(json.dumps(data, sort_keys=True).encode()).hexdigest()[:16]


# keys added after run logs were first written: left out of the fingerprint while unset, so
# that a log written before they existed still belongs to its study
_LATER_GEOMETRY = set(_FlankKeys.model_fields) | {"pitch_deviations"}


def _without_later_defaults(data):
    data.get("fem", {}).pop("max_nodes", None)  # a limit, not what the evaluations compute
    geo = data.get("geometry", {})
    for part in (geo, geo.get("pinion", {}), geo.get("gear", {})):
        for key in _LATER_GEOMETRY:
            if key in part and part[key] is None:
                del part[key]
    model = data.get("model", {})
    if data.get("solver", {}).get("kind", "static") != "dynamic":
        # the damping is the dynamic solver's alone: a log written when c_phi and c_con were 0
        # by default and model.damping did not exist still belongs to its study
        model.pop("damping", None)
        for part, key in (("tooth", "c_phi"), ("contact", "c_con")):
            if part in model and model[part].get(key, 0.0) is None:
                model[part][key] = 0.0
    if data.get("solver", {}).get("cycles") == 1:
        del data["solver"]["cycles"]
    if data.get("dynamics", {}).get("mesh") == "muboco":
        del data["dynamics"]["mesh"]  # round 30's key at its default: the mesh before it
    if data.get("fuzzy", {}).get("rtol") == 1e-3:
        del data["fuzzy"]["rtol"]
    for fp in data.get("fuzzy", {}).get("parameters", {}).values():
        if fp.get("tolerance_class") is None:
            fp.pop("tolerance_class", None)
    return data


def tolerance_band(case: CaseConfig, path: str, fp: FuzzyParameter):
    """The triangular values (mm) that ISO 1328-1 class ``fp.tolerance_class`` gives the
    deviation at ``path`` (``geometry.pinion.runout``, ...), or None without a class."""
    if fp.tolerance_class is None:
        return None
    from ..geometry.tolerance import BANDS, iso1328_tolerances

    field = f"fuzzy.parameters.{path}.tolerance_class"
    keys = {key: (q, band) for q, (key, band) in BANDS.items()}
    parts = path.split(".")
    if len(parts) != 3 or parts[0] != "geometry" or parts[1] not in ("pinion", "gear") \
            or parts[2] not in keys:
        raise InputError(field, "a tolerance class bounds geometry.pinion|gear." + "|".join(
            sorted(keys)))
    gear = getattr(build_pair(case.geometry), parts[1])
    q, band = keys[parts[2]]
    t = iso1328_tolerances(fp.tolerance_class, gear.module, gear.teeth, field=field)[q]
    return [1e-3 * v for v in band(t)]


def _check_fem_positions(cfg):
    """A study of the FE model reports at the positions it solves, whose meshes must fit."""
    at = set(cfg.fem.study_positions)
    for key in ("membership_at", "report_positions"):
        if not set(getattr(cfg.study, key)) <= at:
            raise InputError(f"study.{key}", f"with solver.kind = \"fem\" it must be among "
                             f"fem.study_positions {sorted(at)}")
    from ..fem.reference import check_mesh
    from .build import fem_settings

    case = cfg.case
    check_mesh(build_model(case), fem_settings(case)[0], cfg.fem.study_positions)


# The config keys each solver reads, as prefixes (a key ending in "." a whole section), from the
# code that builds its model (case.build, solve): a fuzzy key it does not read leaves every run's
# curve the same, and the influences 0/0. The quasi-static solver has no velocities, so the
# damping laws (c_phi, n_cphi, c_con, m2, m3) are zero in it; the LTCA and the FE model have no
# lumped laws (their model.* keys set at most the FE's first load steps); the FE refuses runout.
_STATIC_LAWS = tuple(f"model.tooth.{k}" for k in (
    "k_phi", "n_kphi", "T0", "phi0", "joint_radius_offset", "joint_angle")) + (
    "model.contact.k_con", "model.contact.m1")
READS = {
    "static": ("geometry.", *_STATIC_LAWS, "model.body.", "material.E", "material.nu",
               "load.torque", "solver.xtol"),
    "dynamic": ("geometry.", "model.", "material.", "load.torque", "dynamics."),
    "ltca": ("geometry.", "material.E", "material.nu", "load.torque", "ltca."),
    "fem": ("geometry.", "material.E", "material.nu", "load.torque", "fem."),
}
SOLVER_NAMES = {"static": "the quasi-static MUBOCO-PR solver",
                "dynamic": "the dynamic MUBOCO-PR solver",
                "ltca": "the loaded tooth contact analysis", "fem": "the FE model"}
_RUNOUT = ("runout", "runout_phase")
# a flank key read only where its amount is not zero (for that gear: its own or the shared one)
_AMOUNT = {"tip_relief_start": "tip_relief", "root_relief_end": "root_relief",
           "profile_form_period": "profile_form_amplitude", "runout_phase": "runout"}
# a coefficient read only where its diameter is not given
_GIVEN = {"addendum_coefficient": "tip_diameter", "dedendum_coefficient": "root_diameter"}


def _reads(prefixes, path):
    return any(path == p or (p.endswith(".") and path.startswith(p)) for p in prefixes)


def _gear_key(path):
    """``geometry.[pinion.|gear.]KEY`` -> KEY, else None."""
    parts = path.split(".")
    if parts[0] != "geometry":
        return None
    return parts[-1] if len(parts) == 2 or parts[1] in ("pinion", "gear") else None


def _sides(path):
    parts = path.split(".")
    return ("pinion", "gear") if len(parts) == 2 else (parts[1],)


def _resolved(geo, side, key):
    own = getattr(getattr(geo, side), key, None)
    return own if own is not None else getattr(geo, key, None)


def _geometry_unread(cfg, case, path, compliant):
    """Why a geometry key is not read in ``case`` (see ``_unread_why``), or None."""
    key, geo = _gear_key(path), case.geometry
    fuzzy = {p.rsplit(".", 1)[-1] for p in cfg.fuzzy.parameters}
    if key in _AMOUNT and _AMOUNT[key] not in fuzzy and not any(
            _resolved(geo, side, _AMOUNT[key]) for side in _sides(path)):
        return f"reads it only where {_AMOUNT[key]} is not zero, and it is zero in this case"
    if key in _GIVEN and all(_resolved(geo, side, _GIVEN[key]) is not None
                             for side in _sides(path)):
        return f"reads it only where {_GIVEN[key]} is not given, and it is in this case"
    if cfg.solver.kind == "static" and key in ("bore_radius", "face_width") and not compliant:
        return ("reads it only through \"analytic\" stiffnesses or the bodies' twist "
                "(model.body), neither of which this case uses (its laws are lumped)")
    return None


def _case_at_modal(cfg, numbers):
    """The case with each fuzzy parameter at its modal value (which decides, for instance,
    whether the bodies twist when the bore radius is a fuzzy one left unset)."""
    try:
        return cfg.case.with_values({p: float(n.modal) for p, n in numbers.items()})
    except (InputError, ValueError):
        return cfg.case


def _unread_why(cfg, case, path):
    """Why ``solver.kind``'s solver does not read ``path`` in ``case``, or None if it does."""
    kind = cfg.solver.kind
    if not _reads(READS[kind], path):
        return "does not read it"
    if kind == "fem" and _gear_key(path) in _RUNOUT:
        return "does not model runout (its hubs are centred on the teeth)"
    if kind not in ("static", "dynamic"):
        return _geometry_unread(cfg, case, path, True) if _gear_key(path) else None
    body = build_body(case, build_pair(case.geometry))
    analytic = "analytic" in (case.model.tooth.k_phi, case.model.contact.k_con)
    if (path.startswith("model.body.") or path == "model.damping.body_ratio") and body is None:
        return "reads it only with body compliance (model.body), off in this case"
    t, c = case.model.tooth, case.model.contact
    if path == "model.damping.mesh_ratio" and (t.c_phi, c.c_con) != (None, None):
        return ("reads it only where neither model.tooth.c_phi nor model.contact.c_con is "
                "given, and this case gives them")
    if path in ("material.E", "material.nu"):
        b = case.model.body
        if not (analytic or (body is not None and None in (b.k_pinion, b.k_gear))):
            return ("reads it only through \"analytic\" stiffnesses or the bodies' annulus "
                    "formula (model.body), neither of which this case uses")
    if _gear_key(path):
        return _geometry_unread(cfg, case, path, analytic or body is not None)
    return None


def check_read(cfg, numbers):
    """Refuse, before any run, a fuzzy parameter that ``solver.kind``'s solver does not read
    (``READS`` and the conditions of ``_unread_why``): one line naming the key, the solver and
    the keys it reads."""
    case = _case_at_modal(cfg, numbers)
    kind = cfg.solver.kind
    for path in cfg.fuzzy.parameters:
        why = _unread_why(cfg, case, path)
        if why is not None:
            reads = ", ".join(p + "*" if p.endswith(".") else p for p in READS[kind])
            raise InputError(f"fuzzy.parameters.{path}",
                             f"{SOLVER_NAMES[kind]} (solver.kind = \"{kind}\") {why}, so every "
                             f"run would give the same curve; it reads {reads}")


def crisp_values(case: CaseConfig, model=None) -> dict:
    """{path: value} of every real config leaf, None where unset (it inherits), and the values
    that ``"analytic"`` stiffnesses take from the geometry (from ``model``, the case's built
    model, when the caller has it)."""
    leaves = leaf_paths(case, unset=True)
    t, c = case.model.tooth, case.model.contact
    if "analytic" in (t.k_phi, c.k_con):
        model = model or build_model(case)
        if t.k_phi == "analytic":
            leaves["model.tooth.k_phi"] = model.tooth.k_phi
        if c.k_con == "analytic":
            leaves["model.contact.k_con"] = model.contact.k_con
    return leaves


def load_study(path, solver_kind=None) -> StudyConfig:
    """Read and check a study TOML: misspelt paths and invalid fuzzy numbers are refused here,
    before anything runs. ``solver_kind`` replaces the file's ``solver.kind`` (a fuzzy sweep
    evaluates the dynamics, whatever solver the file names for its static study)."""
    data = read_toml(path)
    if solver_kind is not None:
        data.setdefault("solver", {})["kind"] = solver_kind
    if "fuzzy" not in data:
        raise InputError("fuzzy", "missing: a study needs a [fuzzy] section with parameters")
    cfg = validate(StudyConfig, data)
    case = cfg.case
    model = build_model(case)  # an error of the gear case itself is named by its own key
    leaves = crisp_values(case, model)
    numbers = {}
    for path, fp in cfg.fuzzy.parameters.items():
        field = f"fuzzy.parameters.{path}"
        if path not in leaves:
            raise InputError(field, "not a numeric config path (e.g. model.tooth.k_phi, "
                                    "model.contact.k_con, geometry.backlash)")
        if isinstance(leaves[path], int):
            raise InputError(field, "integer config values cannot be fuzzy")
        try:
            numbers[path] = num = fp.number(leaves[path], tolerance_band(case, path, fp))
        except ValueError as exc:
            raise InputError(field, str(exc)) from None
        lo, up = num.support
        if not up > lo:
            raise InputError(field, f"support [{lo:g}, {up:g}] has zero width: give the value "
                                    f"as the crisp {path} instead")
        crisp, (c0, c1) = leaves[path], num.core
        if crisp is not None and not c0 - 1e-12 * abs(c0) <= crisp <= c1 + 1e-12 * abs(c1):
            raise InputError(field, f"its core [{c0:g}, {c1:g}] does not hold the crisp value "
                                    f"{path} = {crisp:g}: the crisp value is the modal one "
                                    "(`fuzzygear ste` runs it); make them agree")
    check_read(cfg, numbers)
    if cfg.solver.kind == "fem":
        _check_fem_positions(cfg)
    # every support end must make a valid model, so no evaluation fails on its input
    for path, num in numbers.items():
        for end in num.support:
            try:
                build_model(case.with_values({path: end}))
            except InputError as exc:
                raise InputError(f"fuzzy.parameters.{path}",
                                 f"support end {end:g} is not allowed: {exc}") from None
    return cfg
