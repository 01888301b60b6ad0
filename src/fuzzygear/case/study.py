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
from .build import build_model, build_pair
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
    if data.get("solver", {}).get("cycles") == 1:
        del data["solver"]["cycles"]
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


def _check_elastic_study(cfg):
    """A study of the FE model or the loaded tooth contact analysis varies what they have (not
    MUBOCO-PR's lumped laws: the curve would not move); an FE one reports at the positions it
    solves."""
    kind = cfg.solver.kind
    name = {"fem": "the FE model", "ltca": "the loaded tooth contact analysis"}[kind]
    for path in cfg.fuzzy.parameters:
        if path.startswith("model."):
            raise InputError(f"fuzzy.parameters.{path}", f"{name} has no such parameter "
                             f"(solver.kind = \"{kind}\"): vary the geometry, material or load")
    if kind != "fem":
        return
    at = set(cfg.fem.study_positions)
    for key in ("membership_at", "report_positions"):
        if not set(getattr(cfg.study, key)) <= at:
            raise InputError(f"study.{key}", f"with solver.kind = \"fem\" it must be among "
                             f"fem.study_positions {sorted(at)}")
    from ..fem.reference import check_mesh
    from .build import fem_settings

    case = cfg.case
    check_mesh(build_model(case), fem_settings(case)[0], cfg.fem.study_positions)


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


def load_study(path) -> StudyConfig:
    """Read and check a study TOML: misspelt paths and invalid fuzzy numbers are refused here,
    before anything runs."""
    data = read_toml(path)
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
    if cfg.solver.kind in ("fem", "ltca"):
        _check_elastic_study(cfg)
    # every support end must make a valid model, so no evaluation fails on its input
    for path, num in numbers.items():
        for end in num.support:
            try:
                build_model(case.with_values({path: end}))
            except InputError as exc:
                raise InputError(f"fuzzy.parameters.{path}",
                                 f"support end {end:g} is not allowed: {exc}") from None
    return cfg
