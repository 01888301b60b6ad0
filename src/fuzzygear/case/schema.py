"""The case file's schema: a spur pair, its MUBOCO-PR model, load and solver, as read from
TOML (``reader``) and built into objects (``build``).

Units: mm, N, s, rad (torque in N mm, k_phi in N mm/rad, k_con in N/mm, E in MPa, density in
t/mm^3), except ``pressure_angle_deg``, which says so in its name. Parameters are addressed by
dotted paths (``model.tooth.k_phi``, ``geometry.backlash``), which the fuzzy studies use.
"""

from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

from .validate import validate


class _Section(BaseModel):
    # strict: a real field takes a TOML number (not a string, not a boolean), an integer field
    # an integer; NaN and infinities are refused everywhere
    model_config = ConfigDict(extra="forbid", frozen=True, strict=True, allow_inf_nan=False)


_MM = Annotated[float, Field(ge=0)]
_SHAPE = Literal["linear", "parabolic", "arc"]


class _FlankKeys(_Section):
    """Flank modifications and deviations (``geometry.flank``), per gear or shared; lengths in
    mm (amounts along the flank normal, ``*_start``/``*_end`` as diameters)."""

    tip_relief: _MM | None = None
    tip_relief_start: float | None = Field(None, gt=0)
    tip_relief_shape: _SHAPE | None = None
    root_relief: _MM | None = None
    root_relief_end: float | None = Field(None, gt=0)
    root_relief_shape: _SHAPE | None = None
    profile_crowning: _MM | None = None
    profile_slope_modification: float | None = None
    profile_slope_deviation: float | None = None
    profile_form_amplitude: _MM | None = None
    profile_form_period: float | None = Field(None, gt=0)
    pitch_deviation_random: _MM | None = None
    pitch_seed: int | None = Field(None, ge=0)
    runout: _MM | None = None
    runout_phase: float | None = None


class GearSection(_FlankKeys):
    """Values of one gear that differ from the shared ``[geometry]`` ones."""

    teeth: int | None = Field(None, ge=6)
    profile_shift: float | None = None
    tip_diameter: float | None = Field(None, gt=0)
    root_diameter: float | None = Field(None, gt=0)
    addendum_coefficient: float | None = Field(None, ge=0)
    dedendum_coefficient: float | None = Field(None, gt=0)
    face_width: float | None = Field(None, gt=0)
    fillet_radius: float | None = Field(None, ge=0)
    thinning: float | None = Field(None, ge=0)
    bore_radius: float | None = Field(None, gt=0)
    pitch_deviations: list[float] | None = None


class GeometrySection(_FlankKeys):
    """Shared geometry; diameters given directly win over the coefficients."""

    module: float = Field(gt=0)
    teeth: int | None = Field(None, ge=6)
    pressure_angle_deg: float = Field(20.0, gt=0, lt=45)
    profile_shift: float = 0.0
    tip_diameter: float | None = Field(None, gt=0)
    root_diameter: float | None = Field(None, gt=0)
    addendum_coefficient: float = Field(1.0, ge=0)
    dedendum_coefficient: float = Field(1.25, gt=0)
    face_width: float = Field(gt=0)
    fillet_radius: float | None = Field(None, ge=0)
    backlash: float = Field(0.0, ge=0)
    centre_distance: float | None = Field(None, gt=0)
    bore_radius: float | None = Field(None, gt=0)
    pinion: GearSection = GearSection()
    gear: GearSection = GearSection()


ANALYTIC = Literal["analytic"]
_POSITIVE = Annotated[float, Field(gt=0)]


class ToothSection(_Section):
    k_phi: _POSITIVE | ANALYTIC
    c_phi: float | None = Field(None, ge=0)  # None: from model.damping.mesh_ratio
    n_kphi: float = Field(1.0, gt=0)
    n_cphi: float = Field(1.0, gt=0)
    T0: float = 0.0
    phi0: float = 0.0
    joint_radius_offset: float = 0.0
    joint_angle: float = 0.0


class ContactSection(_Section):
    k_con: _POSITIVE | ANALYTIC
    c_con: float | None = Field(None, ge=0)  # None: 0, or c_phi's from the mesh ratio
    m1: float = Field(1.0, gt=0)
    m2: float = Field(1.0, gt=0)
    m3: float = Field(1.0, ge=0)


class BodySection(_Section):
    """Torsional compliance of the gear bodies between hub (``geometry.bore_radius``) and
    rim: on whenever a bore radius is given, unless ``compliance = false`` (the paper's rigid
    bodies); ``k_pinion``, ``k_gear`` (N mm/rad) replace the annulus formula."""

    compliance: bool | None = None
    k_pinion: float | None = Field(None, gt=0)
    k_gear: float | None = Field(None, gt=0)


class DampingSection(_Section):
    """The damping of a dynamic run as ratios of critical (``model.damping``): the mesh mode's,
    used where the case gives neither c_phi nor c_con, and each body spring's mode's."""

    mesh_ratio: float = Field(0.05, ge=0, lt=1)
    body_ratio: float = Field(0.02, ge=0, lt=1)


class ModelSection(_Section):
    tooth: ToothSection
    contact: ContactSection
    body: BodySection = BodySection()
    damping: DampingSection = DampingSection()


class MaterialSection(_Section):
    E: float = Field(206000.0, gt=0)
    nu: float = Field(0.3, gt=-1, lt=0.5)
    density: float = Field(7.85e-9, gt=0)


class LoadSection(_Section):
    torque: float = 1e5
    driver: Literal["pinion", "gear"] = "pinion"


class DynamicsSection(_Section):
    """The dynamic procedure: pinion speed and resisting torque on cubic step ramps."""

    speed: float = Field(0.1, gt=0)
    initial_speed: float = Field(0.0, ge=0)
    speed_ramp: list[float] = Field([0.0, 0.5], min_length=2, max_length=2)
    torque_ramp: list[float] = Field([0.0, 0.5], min_length=2, max_length=2)
    settle: float = Field(0.5, ge=0)
    cycles: int = Field(1, ge=1)
    extra_inertia: list[float] = Field([0.0, 0.0], min_length=2, max_length=2)
    rtol: float = Field(1e-6, gt=0, lt=1)
    atol: float = Field(1e-11, gt=0)
    # the sweep's mesh: MUBOCO-PR's pseudo-rigid teeth, or the LTCA's mesh law F(c, delta)
    # (``analysis.meshdynamics``)
    mesh: Literal["muboco", "ltca"] = "muboco"

    @field_validator("speed_ramp", "torque_ramp")
    @classmethod
    def _ramp(cls, v):
        if v[0] < 0 or v[1] < v[0]:
            raise ValueError("must be [start, end] with 0 <= start <= end (s)")
        return v

    @field_validator("extra_inertia")
    @classmethod
    def _inertia(cls, v):
        if min(v) < 0:
            raise ValueError("must be >= 0 (t mm^2)")
        return v


class FemSection(_Section):
    """The finite-element reference: mesh sizes (mm), contact penalty, load steps (the hubs are
    at ``geometry.bore_radius``)."""

    contact_size: float = Field(0.04, gt=0)
    contact_radius: float = Field(0.25, gt=0)
    zone_size: float = Field(0.5, gt=0)
    zone_radius: float = Field(12.0, gt=0)
    far_size: float = Field(4.0, gt=0)
    body_size: float = Field(8.0, gt=0)
    penalty: float = Field(1e8, gt=0)
    positions: int = Field(16, ge=1, le=512)
    # the first prescribed hub rotations, as multiples of the MUBOCO-PR estimate; more are
    # added until two bracket the load torque (fem.bracket). The default suits stiffnesses
    # from the geometry, within about 10 % of the FE
    step_factors: list[float] = Field([0.9, 1.3], min_length=2, max_length=8)
    # the cycle ratios a study evaluates with solver.kind = "fem"
    study_positions: list[float] = Field([0.2], min_length=1, max_length=64)
    # nodes a position's mesh may have, estimated from the sizes before gmsh starts
    # (``fem.estimate``): the finest mesh of the README's convergence table has 177,330
    max_nodes: int = Field(250_000, ge=1)

    @field_validator("step_factors")
    @classmethod
    def _steps(cls, f):
        if min(f) <= 0 or any(b <= a for a, b in zip(f, f[1:], strict=False)):
            raise ValueError("must be positive and increasing")
        return f


_SIZE = Annotated[float, Field(gt=0)] | None


class LtcaSection(_Section):
    """The loaded tooth contact analysis: its influence coefficients' load and mesh sizes (mm;
    unset: relative to the module, ``ltca.system.LtcaSettings``) and load points."""

    patch: _SIZE = None
    flank_size: _SIZE = None
    points: int = Field(24, ge=8, le=200)
    near_size: _SIZE = None
    far_size: _SIZE = None
    body_size: _SIZE = None
    # limits of memory and time (``ltca.bounds``), not part of the coefficients
    max_nodes: int = Field(200_000, ge=1)
    max_positions: int = Field(2_000_000, ge=1)


class SolverSection(_Section):
    kind: Literal["static", "dynamic", "fem", "ltca"] = "static"
    positions: int = Field(64, ge=2, le=100000)
    cycles: Annotated[int, Field(ge=1, le=10000)] | Literal["revolution"] = 1
    xtol: float = Field(1e-10, gt=0)
    max_iter: int = Field(60, ge=1)


class CaseConfig(_Section):
    """A gear pair, its MUBOCO-PR model, load and solver."""

    geometry: GeometrySection
    model: ModelSection
    material: MaterialSection = MaterialSection()
    load: LoadSection = LoadSection()
    solver: SolverSection = SolverSection()
    dynamics: DynamicsSection = DynamicsSection()
    fem: FemSection = FemSection()
    ltca: LtcaSection = LtcaSection()

    @model_validator(mode="after")
    def _cycles(self):
        if self.solver.kind == "fem" and self.solver.cycles != 1:
            raise ValueError("solver.cycles: the FE model is solved at fem.study_positions; "
                             "leave solver.cycles at 1 with solver.kind = \"fem\"")
        if self.solver.kind == "dynamic" and self.solver.cycles != 1:
            raise ValueError("solver.cycles: the dynamic solver reads dynamics.cycles mesh "
                             "cycles; leave solver.cycles at 1 with solver.kind = \"dynamic\"")
        return self

    def with_values(self, values: dict) -> "CaseConfig":
        """A copy with the leaves at the dotted paths in ``values`` replaced (validated)."""
        data = self.model_dump()
        for path, v in values.items():
            node = data
            *parents, leaf = path.split(".")
            for p in parents:
                node = node[p]
            # an integer stays one (strict validation refuses 31.0 teeth), a switch or a name
            # too, and a list; all else is real
            node[leaf] = v if isinstance(v, (int, bool, str, list, tuple)) else float(v)
        return validate(type(self), data)
