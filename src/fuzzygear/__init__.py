"""fuzzygear: MUBOCO-PR spur-gear transmission error with fuzzy uncertainty propagation.

Units everywhere (configs, internals, outputs): mm, N, s, rad; so torque in N mm, stiffness in
N/mm or N mm/rad, mass in tonnes, stress in MPa. Static transmission error is reported in
micrometres.

What a script needs, from the top level (each imported on first use, so ``import fuzzygear``
stays light):

- ``load_case(path)``: a case TOML file as a validated ``CaseConfig``.
- ``build_model(case)``: its MUBOCO-PR model (``MubocoPR``).
- ``static_ste(model, positions=64)``: the quasi-static STE over one mesh cycle
  (``SteResult``: ``ste_um``, ``summary()``, load sharing); ``static_ste_batch(models)``: the
  STE of many models of one pair (laws, joints and torques differing) at once, one row each.
- ``solve_ste(case, kind=None)``: the case's solver (``"static"``, ``"dynamic"``, ``"ltca"``
  or ``"fem"``).
- ``ltca_model(case)`` and ``ltca_ste(model, positions=64)``: the loaded tooth contact
  analysis of a case (``LtcaModel``) and its STE (an ``SteResult``), the gears' influence
  coefficients computed once and cached.
- ``TriangularFuzzyNumber``, ``TrapezoidalFuzzyNumber``, ``GaussianFuzzyNumber``,
  ``PiecewiseLinearFuzzyNumber`` and ``transformation_method(model, numbers, ...)``: the fuzzy
  engine, for any callable.
- ``load_study(path)``, ``run_study(cfg, out)`` and ``SteModel``: fuzzy studies of the STE
  with their run log, dataset, figures and report.
- ``InputError``, ``ConvergenceError``: what bad input and a failed solve raise.
"""

import time

IMPORTED_AT = time.perf_counter()  # a worker's start-up is estimated from it (study.schedule)

from .errors import ConvergenceError, InputError  # noqa: E402

__version__ = "0.1.0"

_LAZY = {
    "load_case": "case", "build_model": "case", "solve_ste": "solve",
    "ltca_model": "case", "ltca_ste": "ltca",
    "static_ste": "model", "static_ste_batch": "model",
    "TriangularFuzzyNumber": "fuzzy", "TrapezoidalFuzzyNumber": "fuzzy",
    "GaussianFuzzyNumber": "fuzzy", "PiecewiseLinearFuzzyNumber": "fuzzy",
    "transformation_method": "fuzzy",
    "load_study": "case.study", "run_study": "study.runner", "SteModel": "study.model",
}
__all__ = ["ConvergenceError", "InputError", "__version__", *_LAZY]


def __getattr__(name):
    if name not in _LAZY:
        raise AttributeError(f"module 'fuzzygear' has no attribute {name!r}")
    import importlib

    value = getattr(importlib.import_module(f".{_LAZY[name]}", __name__), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(_LAZY))
