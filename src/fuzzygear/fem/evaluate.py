"""The FE model as a study's evaluated model (``solver.kind = "fem"``): the FE STE at a few
positions (mm, N, rad; STE in um).

Each evaluation solves its positions in a temporary folder (decks and results are large; the
study's run log keeps the STE), one CalculiX job per position in turn: a study's pool runs as
many evaluations at once as it has workers.
"""

import tempfile

import numpy as np

from .reference import check_fem_flanks, check_mesh, solve_position


def fem_study_ste(model, material, settings, positions) -> np.ndarray:
    """FE STE (um) of ``model`` (its geometry, load and flanks) at the cycle ratios
    ``positions``, with ``material`` and ``settings`` (``FemSettings``)."""
    check_fem_flanks(model)
    check_mesh(model, settings, positions)  # a study's evaluation is refused, not meshed
    out = []
    with tempfile.TemporaryDirectory(prefix="fuzzygear-fem-") as tmp:
        for i, c in enumerate(positions):
            res = solve_position(model, material, settings, float(c), f"{tmp}/pos_{i}")
            out.append(float(res["ste_um"]))
    return np.array(out)
