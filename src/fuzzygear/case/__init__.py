"""The case file and the study file: their schema (``schema``; the study's ``[fuzzy]`` and
``[study]`` in ``study``), reading and validation (``reader``, ``validate``), the objects a case
builds (``build``: the gear pair, the MUBOCO-PR model, the solvers' settings) and the table of
every key (``keys``). It imports the geometry, the model, the stiffnesses, the FE settings and
the fuzzy numbers, and nothing that solves or writes.

The case's names are here; the study file's are in ``study`` (imported apart: it brings the
fuzzy numbers, which a case alone does not need).
"""

from .build import (
    bore_radii,
    build_body,
    build_flanks,
    build_model,
    build_pair,
    dynamic_settings,
    fem_settings,
    ltca_model,
    solver_cycles,
)
from .reader import leaf_paths, load_case, read_toml
from .schema import CaseConfig
from .validate import validate

__all__ = [
    "CaseConfig", "bore_radii", "build_body", "build_flanks", "build_model", "build_pair",
    "dynamic_settings", "fem_settings", "leaf_paths", "load_case", "ltca_model", "read_toml",
    "solver_cycles", "validate",
]
