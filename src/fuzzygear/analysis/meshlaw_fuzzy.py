"""The mesh law's band from a fuzzy study (issue 32, part 1): the mesh stiffness and the loaded
TE at the case's torque as fuzzy outputs of the transformation method. Units: torque N mm,
stiffness N/um, TE um.

Each run is one parameter set's mesh law (``meshlaw.mesh_law``, the case's flank alone: the
outputs are at the case's torque, which the other flank does not carry), and its outputs, in
this order, are

* the mean local mesh stiffness over the cycle at the case's torque (1),
* the local stiffness dF/ddelta at each of the table's positions at that torque (P),
* the loaded TE there, the law's deflection carrying the case's load (P; the solver's own TE
  where the table holds the case's torque: the law passes through its points).

The runs go through the study machinery (``study.runner.run_study`` with ``model=`` and a
study whose fingerprint adds the torques, positions and solver, ``MeshModel.study``): the run
log, every scheme, resuming after a crash; ``fuzzygear mesh STUDY --fuzzy`` wires it.
"""

import hashlib
import json
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from ..case.schema import CaseConfig
from ..case.validate import validate
from ..errors import InputError
from .meshlaw import _check_torques, case_stiffness, mesh_law

OPTION = "--torques"
QUANTITIES = ("mean_stiffness", "stiffness", "te")  # the outputs' blocks, as above


@lru_cache(maxsize=4)
def _case(case_json: str) -> CaseConfig:
    return validate(CaseConfig, json.loads(case_json))


@dataclass(frozen=True)
class MeshModel:
    """``MeshModel(...)(**values)``: the run's mean mesh stiffness, local stiffness and loaded
    TE at the case's torque, one vector of 1 + 2 P (module docstring). Picklable: it travels
    to the pool's workers.

    Attributes
    ----------
    case_json : str
        The study's case as JSON.
    torques : tuple of float
        The table's torques on the case's flank (N mm, signed as the case's load), sorted.
    positions : int
        Positions of the mesh cycle, P.
    solver : str
        ``"ltca"`` or ``"static"`` (MUBOCO-PR).
    """

    case_json: str
    torques: tuple
    positions: int = 64
    solver: str = "ltca"

    @classmethod
    def from_study(cls, cfg, torques, positions=64, solver="ltca") -> "MeshModel":
        """The model of the study ``cfg`` (``case.study.load_study``) at ``torques`` (N mm,
        magnitudes, taken on the flank of the case's load).

        Raises
        ------
        InputError
            Naming ``--torques``: a table that cannot make a law (``meshlaw.mesh_law``), or
            that does not hold the case's load between two torques, the crisp one and, where
            ``load.torque`` is fuzzy, each end of its support.
        """
        case = cfg.case
        load = float(case.load.torque)
        t = np.abs(np.asarray(torques, float)) * (-1.0 if load < 0 else 1.0)
        t = _check_torques(t, load, OPTION)
        number = cfg.fuzzy_numbers().get("load.torque")
        for end in () if number is None else number.support:
            try:
                _check_torques(t, float(end), OPTION)
            except InputError as exc:
                raise InputError(OPTION, f"{exc.message} (an end of the support of "
                                 "fuzzy.parameters.load.torque: each run's load must lie "
                                 "in the table)") from None
        return cls(json.dumps(case.model_dump(), sort_keys=True), tuple(map(float, t)),
                   int(positions), solver)

    @property
    def case(self) -> CaseConfig:
        return _case(self.case_json)

    def cycle_ratio(self) -> np.ndarray:
        """The outputs' cycle ratios, j / P."""
        return np.arange(self.positions) / self.positions

    def __call__(self, **values) -> np.ndarray:
        case = self.case.with_values(values) if values else self.case
        law = mesh_law(case, np.array(self.torques), self.positions, self.solver, OPTION)
        k = case_stiffness(law)
        te = law.deflection(self.cycle_ratio(), law.case_torque / law.base_radius)
        return np.concatenate([[k.mean()], k, te])

    def study(self, cfg) -> "MeshStudy":
        """``cfg`` as ``run_study`` reads it, its fingerprint this model's."""
        return MeshStudy(cfg, self)

    def band(self, result) -> "FuzzyMesh":
        """The ``FuzzyMesh`` of a ``run_study`` result of this model."""
        p = self.positions
        blocks = (slice(0, 1), slice(1, 1 + p), slice(1 + p, 1 + 2 * p))
        influence = {}
        for method in ("hanss", "paper_unit_free"):
            try:
                inf = result.influence(method)
            except (ValueError, FloatingPointError):
                continue
            influence[method] = {n: np.asarray(inf.rho[n], float) for n in result.names}
        lo, up = np.asarray(result.lower, float), np.asarray(result.upper, float)
        return FuzzyMesh(
            cycle_ratio=self.cycle_ratio(), mu=np.asarray(result.mu, float),
            lower={q: lo[:, b].squeeze(axis=1) if q == "mean_stiffness" else lo[:, b]
                   for q, b in zip(QUANTITIES, blocks, strict=True)},
            upper={q: up[:, b].squeeze(axis=1) if q == "mean_stiffness" else up[:, b]
                   for q, b in zip(QUANTITIES, blocks, strict=True)},
            influence={m: {n: {q: v[b] for q, b in zip(QUANTITIES, blocks, strict=True)}
                           for n, v in by.items()} for m, by in influence.items()},
            incomplete=np.asarray(result.incomplete, bool), evaluations=result.n_evaluations,
            names=tuple(result.names), torques=np.array(self.torques),
            case_torque=float(self.case.load.torque), solver=self.solver)


class MeshStudy:
    """A study config as the runner reads it, its fingerprint the mesh law's (torques,
    positions, solver): a run log of another table, or of a static study, is not taken."""

    def __init__(self, cfg, model: MeshModel):
        self._cfg, self._model = cfg, model

    def __getattr__(self, name):
        return getattr(self._cfg, name)

    def fingerprint(self) -> str:
        m = self._model
        data = [self._cfg.fingerprint(), "mesh", m.torques, m.positions, m.solver]
        return hashlib.sha256(json.dumps(data).encode()).hexdigest()[:16]


@dataclass(frozen=True)
class FuzzyMesh:
    """The mesh law's band: for each quantity of ``QUANTITIES`` its interval at each level,
    ``lower[q]`` and ``upper[q]`` ((L,) for the mean stiffness, (L, P) along the cycle; NaN:
    not computed); ``influence`` {method: {parameter: {quantity: array}}} (Hanss's
    normalised degree and the paper's unit-free ratio); the crisp values at mu = 1."""

    cycle_ratio: np.ndarray
    mu: np.ndarray
    lower: dict
    upper: dict
    influence: dict
    incomplete: np.ndarray
    evaluations: int
    names: tuple
    torques: np.ndarray
    case_torque: float
    solver: str

    UNITS = {"mean_stiffness": "N/um", "stiffness": "N/um", "te": "um"}

    def crisp(self, quantity):
        """The crisp (mu = 1) value of ``quantity``."""
        return self.lower[quantity][-1]
