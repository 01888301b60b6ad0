"""MUBOCO-PR against the stored FE curves of the validation matrix (validation/): the model
side is recomputed, the FE side is the committed result of `fuzzygear fem` on each case."""

import numpy as np
import pytest

from fuzzygear.analysis.validation import format_table, read_index, run_validation

from .conftest import ROOT

FOLDER = ROOT / "validation"

# what the validation table of docs/guide/validation.md states, as bounds: parameters from the
# geometry, nothing calibrated (the FE side is fixed, so these fail only if the model or the
# formulation changes).
# The targets are 5 % (mean) and 15 % (peak-to-peak); that page names the cases that miss them
# and why, and their own bounds are the next ones here.
MEAN_TOL, P2P_TOL = 0.05, 0.15
SHORTFALL = {"ref_hub45": ("mean", 0.07), "hcr_z40": ("p2p", 0.18),
             "m5_z30_hub": ("p2p", 0.18), "ref_t50": ("p2p", 0.28), "ref_relief": ("p2p", 0.47)}


@pytest.fixture(scope="module")
def analytic():
    return {r.name: r for r in run_validation(FOLDER, "analytic")}


def test_every_case_has_its_config_and_fe_curve():
    index = read_index(FOLDER)
    assert len({i["family"] for i in index.values()}) >= 5
    for name in index:
        assert (FOLDER / "cases" / f"{name}.toml").is_file()
        assert (FOLDER / "fem" / f"{name}.csv").is_file()


def test_parameters_from_geometry_against_the_fe(analytic):
    print("\n" + format_table(list(analytic.values())))
    for r in analytic.values():
        what, bound = SHORTFALL.get(r.name, ("", 0.0))
        assert abs(r.mean_error) < (bound if what == "mean" else MEAN_TOL), r
        assert abs(r.p2p_error) < (bound if what == "p2p" else P2P_TOL), r


def test_paper_values_on_other_pairs_are_far_off():
    """What a new pair silently inherited before: the paper's k_phi and k_con, rigid bodies."""
    res = run_validation(FOLDER, "paper")
    assert all(abs(r.mean_error) > 0.25 for r in res)


def test_identified_on_one_case_carries_to_its_family(analytic):
    """k_phi identified on the reference pair carries to its other torques within 3 % (mean);
    not to the other hub radius, whose effect is in the body and foundation terms."""
    res = {r.name: r for r in run_validation(FOLDER, "identified")}
    index = read_index(FOLDER)
    for name, r in res.items():
        family = [n for n, i in index.items() if i["family"] == index[name]["family"]]
        if len(family) > 1:
            assert abs(r.mean_error) < (0.12 if name == "ref_hub45" else 0.03), r
            head = next(n for n in family if index[n]["identify"])
            factor = res[head].k_phi / analytic[head].k_phi
            assert r.k_phi == pytest.approx(factor * analytic[name].k_phi, rel=1e-12)
    assert np.isfinite([r.rms for r in res.values()]).all()


@pytest.fixture(scope="module")
def with_ltca(tmp_path_factory):
    """The matrix with the loaded tooth contact analysis beside MUBOCO-PR, its coefficients
    computed here from an empty cache."""
    pytest.importorskip("skfem")
    pytest.importorskip("gmsh")
    import os

    old = os.environ.get("FUZZYGEAR_CACHE")
    os.environ["FUZZYGEAR_CACHE"] = str(tmp_path_factory.mktemp("ltca-cache"))
    try:
        yield {r.name: r for r in run_validation(FOLDER, "analytic", ltca=True)}
    finally:
        if old is None:
            os.environ.pop("FUZZYGEAR_CACHE")
        else:
            os.environ["FUZZYGEAR_CACHE"] = old


def test_the_ltca_against_the_fe(with_ltca):
    """The LTCA's targets against the FE at its converged mesh (issue 27): mean within 0.5 %,
    peak-to-peak within 2 % or 0.03 um where it is small (5 % on ref_relief), every position
    within 2 % of the mean STE, each pair's load share within 0.03."""
    print("\n" + format_table(list(with_ltca.values())))
    for r in with_ltca.values():
        mean, p2p, worst, share = r.ltca_errors
        assert abs(mean) < 0.005, r
        tol = 0.05 if r.name == "ref_relief" else 0.02
        assert abs(p2p) < tol or abs(r.ltca["p2p"] - r.fem_p2p) < 0.03, r
        assert worst < 0.02 and share < 0.03, r


def test_muboco_pr_calibrated_on_the_ltca_against_the_fe(with_ltca):
    """MUBOCO-PR with k_phi, k_con and the joint radius identified on each case's LTCA curves
    (no FE): mean within 3 %, peak-to-peak within 8 % of the FE (issue 27)."""
    res = run_validation(FOLDER, "ltca")
    print("\n" + format_table(res))
    for r in res:
        assert abs(r.mean_error) < 0.03 and abs(r.p2p_error) < 0.08, r
