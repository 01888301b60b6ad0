"""A fuzzy speed sweep: the dynamic transmission error's periodic steady states as fuzzy numbers
at each speed (mm, N, s, rad; DTE in um).

Each run is one parameter set's run-up and run-down (``model.continuation.run_up_and_down``):
at every speed the two stable steady states an experiment reaches, the same state where only
one exists. Its outputs, in this order, are the run-up's DTE peak-to-peak, RMS and mesh-force
factor at each speed, then the run-down's: a state that did not converge is NaN, so that the
interval of that output at that level is marked not computed rather than taken from the
others. Where two stable states coexist at a speed, the fuzzy result gives both bands (the
run-up's and the run-down's), not their envelope: which one a gear reaches depends on its
history, and an envelope would draw a band no motion fills.

From each run's two passes follow four scalars (``sweep_scalars``): the run-up's and the
run-down's jump speeds, the resonance speed and the peak DTE, retransformed over the same runs
as the outputs are (``fuzzy.transformation.retransform``: a run that gives one as NaN leaves
its interval not computed at its level and below). They are computed from the outputs the run
log holds, not added to the model's: a sweep's run log written before them still serves, and
these step-valued numbers do not steer the adaptive scheme's refinement (which the DTE does).

Each parameter's influence on every output and scalar is the static study's (``METHODS``,
``fuzzy.influence``), not computed where the output's support is not: over the runs that
gave it alone, the measure would not be the study's.

The runs go through the study machinery (``runner.run_study``: the run log, every scheme, the
adaptive one included, resuming after a crash), keyed by the study's fingerprint with the
speeds and steps added, so a sweep's runs are never taken for a static study's.
"""

import hashlib
import json
import warnings
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from ..case.build import build_model, dynamic_settings
from ..case.schema import CaseConfig
from ..case.validate import validate
from ..fuzzy.transformation import retransform
from ..output.branches import MEASURES, PASSES, SCALARS

COEXIST = 0.02  # relative: passes whose DTE differ by more at a speed are in two states there


def _bands(two):
    """(first, last) index of each run of consecutive True in ``two``."""
    edges = np.diff(np.r_[0, two.astype(np.int8), 0])
    return list(zip(np.flatnonzero(edges == 1), np.flatnonzero(edges == -1) - 1, strict=True))


def sweep_scalars(speeds, up, down) -> np.ndarray:
    """One run's jump speeds, resonance speed (rad/s) and peak DTE (um) from its run-up's and
    run-down's DTE peak-to-peak ``up``, ``down`` (um) at ``speeds`` (rad/s, ascending; NaN
    where a pass has no stable state): ``[jump_up, jump_down, resonance, peak]``, NaN where
    not computed. No number lies off the grid but the midpoint of a bracket:

    - The passes are in two states at a speed where both have one and their DTE differ by
      more than ``COEXIST`` of the larger; the band is the run of such speeds with the
      largest difference. The run-up leaves it at its top: its jump is the midpoint of the
      band's last speed and the next one, where the two passes' states are one (the jump
      lies between those two grid speeds); the run-down leaves it at its bottom: the midpoint
      of the speed below the band and the band's first. NaN where there is no band (no jump
      the grid resolves: none, or both passes jump between the same two speeds), where the
      band reaches the range's end on that side (the jump lies beyond: never extrapolated),
      or where the speed past it has no state on a pass.
    - The peak DTE is the largest of both passes' DTE at the speeds, the resonance speed the
      grid speed where it lies (the peak of a one-peaked response lies between its grid
      neighbours). Both NaN where it lies at the range's first or last speed (the peak may
      lie beyond) or where a speed has no stable state on either pass (its motion, not
      periodic, may exceed it).
    """
    w, up, down = (np.asarray(v, float) for v in (speeds, up, down))
    n = w.size
    out = np.full(4, np.nan)
    both = np.isfinite(up) & np.isfinite(down)
    gap = np.where(both, np.abs(up - down), 0.0)
    two = both & (gap > COEXIST * np.fmax(up, down))
    one = both & ~two
    bands = _bands(two)
    if bands:
        a, b = max(bands, key=lambda ab: gap[ab[0]:ab[1] + 1].max())
        if b + 1 < n and one[b + 1]:
            out[0] = 0.5 * (w[b] + w[b + 1])
        if a >= 1 and one[a - 1]:
            out[1] = 0.5 * (w[a - 1] + w[a])
    best = np.fmax(up, down)
    if np.isfinite(best).all():
        k = int(np.argmax(best))
        if 0 < k < n - 1:
            out[2], out[3] = w[k], best[k]
    return out


def run_scalars(outputs, speeds) -> np.ndarray:
    """``sweep_scalars`` of each row of a sweep's outputs (runs, 6 n): (runs, 4)."""
    dte = np.asarray(outputs, float).reshape(len(outputs), len(PASSES), len(MEASURES),
                                             len(speeds))[:, :, 0]
    return np.array([sweep_scalars(speeds, u, d) for u, d in dte]).reshape(len(outputs),
                                                                          len(SCALARS))


@lru_cache(maxsize=4)
def _case(case_json: str) -> CaseConfig:
    return validate(CaseConfig, json.loads(case_json))


@dataclass(frozen=True)
class SweepModel:
    """``SweepModel(case_json, speeds, steps)(**values)``: the run-up's and run-down's DTE
    peak-to-peak (um), RMS (um) and force factor at each speed (rad/s), one vector of
    6 x speeds (module docstring). Picklable: it travels to the pool's workers."""

    case_json: str
    speeds: tuple
    steps: int = 256

    @classmethod
    def from_case(cls, case: CaseConfig, speeds, steps=256) -> "SweepModel":
        return cls(json.dumps(case.model_dump(), sort_keys=True),
                   tuple(float(w) for w in np.unique(speeds)), int(steps))

    def __call__(self, **values) -> np.ndarray:
        from ..model.continuation import run_up_and_down

        case = _case(self.case_json).with_values(values) if values else _case(self.case_json)
        up, down = run_up_and_down(build_model(case), self.speeds, dynamic_settings(case),
                                   self.steps)
        rows = [[getattr(s, m) if s.converged and s.stable else np.nan for s in states]
                for states in (up, down) for m in MEASURES]
        return np.array(rows).ravel()


class SweepStudy:
    """A study config as the runner reads it, its fingerprint the sweep's (speeds, steps)."""

    def __init__(self, cfg, model: SweepModel):
        self._cfg, self._model = cfg, model

    def __getattr__(self, name):
        return getattr(self._cfg, name)

    def fingerprint(self) -> str:
        data = [self._cfg.fingerprint(), "sweep", self._model.speeds, self._model.steps]
        return hashlib.sha256(json.dumps(data).encode()).hexdigest()[:16]


METHODS = ("hanss", "paper_unit_free", "paper")  # the static study's influence measures


@dataclass(frozen=True)
class Shares:
    """Each parameter's influence on a set of outputs by one method (``fuzzy.influence``):
    ``rho`` {name: array}, summing to 1 over the parameters where defined; NaN where
    ``undefined`` (no parameter moves the output: every influence 0, the ratios 0/0) or
    where the output is not computed (a run gave it as NaN: the measure would be over the
    others alone)."""

    rho: dict
    undefined: np.ndarray

    def status(self, index):
        """"" where ``rho`` is defined at ``index``, else "undefined" or "not computed"."""
        if np.isfinite(next(iter(self.rho.values()))[index]):
            return ""
        return "undefined" if self.undefined[index] else "not computed"


@dataclass(frozen=True)
class FuzzySweep:
    """The fuzzy sweep's result: ``speeds`` (n,), ``mu`` (levels,), ``lower`` and ``upper``
    (levels, 2 passes, 3 measures, n): the interval of each measure at each level, speed and
    pass (NaN: not computed); ``scalar_lower``, ``scalar_upper`` (levels, 4): the intervals of
    ``SCALARS`` (``sweep_scalars``); ``influence`` and ``scalar_influence`` {method:
    ``Shares``} of the (2, 3, n) and (4,) outputs; ``incomplete`` (levels,): a run of the
    level failed; ``names`` the fuzzy parameters; ``fingerprint`` the run log's; ``steps``
    the integration steps a mesh cycle."""

    speeds: np.ndarray
    mu: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    influence: dict
    incomplete: np.ndarray
    evaluations: int
    scalar_lower: np.ndarray
    scalar_upper: np.ndarray
    scalar_influence: dict
    names: tuple
    fingerprint: str
    steps: int

    def modal(self):
        """The crisp (mu = 1) values (2, 3, n)."""
        return self.lower[-1]


def _shares(res, shape) -> dict:
    """{method: ``Shares``} of a ``TransformationResult``'s outputs, reshaped to ``shape``;
    not computed (NaN) where the support's interval is not (module docstring)."""
    lost = ~(np.isfinite(res.lower[0]) & np.isfinite(res.upper[0]))
    out = {}
    for method in METHODS:
        try:
            with warnings.catch_warnings():
                # the standardised gains of an output the crisp run lacks: masked below
                warnings.simplefilter("ignore", RuntimeWarning)
                inf = res.influence(method)
        except (ValueError, FloatingPointError):
            continue
        undefined = np.broadcast_to(np.asarray(inf.undefined, bool), lost.shape) & ~lost
        out[method] = Shares({n: np.where(lost, np.nan, np.asarray(inf.rho[n], float))
                              .reshape(shape) for n in res.names}, undefined.reshape(shape))
    return out


def fuzzy_sweep(cfg, speeds, out, executor=None, where="in this process", steps=256,
                quiet=True):
    """Run (or resume) the fuzzy sweep of the study ``cfg`` at ``speeds`` into ``out``; its
    ``FuzzySweep`` and the runner's outcome."""
    from .runner import run_study

    model = SweepModel.from_case(cfg.case, speeds, steps)
    study = SweepStudy(cfg, model)
    outcome = run_study(study, out, executor, where, quiet, outputs=False, model=model)
    res = outcome.result
    n = len(model.speeds)
    shape = (res.mu.size, len(PASSES), len(MEASURES), n)
    scalars = retransform(res.plan, run_scalars(res.outputs, model.speeds), res.ok,
                          res.failures)
    return FuzzySweep(np.array(model.speeds), res.mu, res.lower.reshape(shape),
                      res.upper.reshape(shape), _shares(res, shape[1:]),
                      np.asarray(res.incomplete), res.n_evaluations, scalars.lower,
                      scalars.upper, _shares(scalars, (len(SCALARS),)), tuple(res.names),
                      study.fingerprint(), model.steps), outcome
