"""The fuzzy speed sweep (``study.sweep``, ``fuzzygear sweep --fuzzy``): its intervals against
the model evaluated by hand at the support's ends, its resumption from the run log, and the
retransformation of an output a run could not compute (NaN: not computed at its level and
below, never the interval of the others)."""

import csv

import numpy as np
import pytest

from fuzzygear.fuzzy import TriangularFuzzyNumber
from fuzzygear.fuzzy.transformation import transformation_method

from .test_cli import run

STUDY = """
[fuzzy]
levels = 2
scheme = "reduced"

[fuzzy.parameters."model.tooth.k_phi"]
shape = "triangular"
values = [1.10e7, 1.15e7, 1.20e7]
"""


def test_an_output_a_run_could_not_compute_is_not_computed_below_it():
    """A model whose second output is NaN at one end of the support: that output's interval at
    the lowest level (which holds the end) is NaN, not the level above's; the first output's
    is the whole range; a NaN at a higher level's point leaves every level below it NaN."""

    def model(x):
        return np.array([x, np.nan if x > 1.9 else x])

    res = transformation_method(model, {"x": TriangularFuzzyNumber(0.0, 1.0, 2.0)}, levels=2,
                                scheme="reduced")
    assert res.lower[0, 0] == 0.0 and res.upper[0, 0] == 2.0
    assert np.isnan(res.lower[0, 1]) and np.isnan(res.upper[0, 1])
    assert res.lower[1, 1] == 0.5 and res.upper[1, 1] == 1.5 and res.lower[2, 1] == 1.0

    def high(x):
        return np.array([np.nan if abs(x - 1.5) < 1e-9 else x])

    res = transformation_method(high, {"x": TriangularFuzzyNumber(0.0, 1.0, 2.0)}, levels=2,
                                scheme="reduced")
    assert np.isnan(res.lower[:2, 0]).all() and res.lower[2, 0] == 1.0


@pytest.fixture(scope="module")
def swept(tmp_path_factory):
    from .conftest import PAPER

    folder = tmp_path_factory.mktemp("fuzzy-sweep")
    text = PAPER.read_text()
    cfg = folder / "study.toml"
    cfg.write_text(text[:text.index("[fuzzy]")] + STUDY)
    out = folder / "out"
    p = run("sweep", cfg, "--fuzzy", "--speeds", "340,360", "--out", out, "--quiet",
            "--workers", "1")
    assert p.returncode == 0, p.stderr
    return cfg, out, p


def test_the_fuzzy_sweep_is_its_runs_evaluated_by_hand(swept):
    """Level 0 of the reduced scheme with one parameter: the interval of every output is the
    range of the model over the study's five runs (the ends of the support and of the level
    0.5 cut, and the crisp value: each level's interval holds the ones above it), evaluated
    here by hand, to the CSV's 8 digits (the run-up's and the run-down's DTE at each speed:
    the run-down's the upper state, 8 to 10 um)."""
    from fuzzygear.case.study import load_study
    from fuzzygear.study.sweep import SweepModel

    cfg_path, out, _ = swept
    cfg = load_study(cfg_path, solver_kind="dynamic")
    model = SweepModel.from_case(cfg.case, [340.0, 360.0])
    ends = np.array([model(**{"model.tooth.k_phi": v})
                     for v in (1.10e7, 1.125e7, 1.15e7, 1.175e7, 1.20e7)])
    rows = list(csv.DictReader((out / "fuzzy_sweep.csv").open()))
    got = {(float(r["speed_rad_s"]), r["pass"], r["measure"]): (float(r["lower"]),
                                                                float(r["upper"]))
           for r in rows if float(r["mu"]) == 0.0}
    order = [(p, m, w) for p in ("run-up", "run-down")
             for m in ("dte_pp", "dte_rms", "force_factor") for w in (340.0, 360.0)]
    for k, (p, m, w) in enumerate(order):
        assert got[(w, p, m)] == pytest.approx((ends[:, k].min(), ends[:, k].max()), rel=1e-7)
    down = [got[(w, "run-down", "dte_pp")] for w in (340.0, 360.0)]
    assert all(8.0 < lo < up < 10.5 for lo, up in down)


def test_a_fuzzy_sweep_run_again_resumes_from_its_run_log(swept):
    cfg, out, first = swept
    again = run("sweep", cfg, "--fuzzy", "--speeds", "340,360", "--out", out, "--quiet",
                "--workers", "1")
    assert again.returncode == 0, again.stderr
    assert "0 evaluations run now" in again.stdout
    assert (out / "fuzzy_sweep.nc").is_file() and (out / "fuzzy_sweep.png").is_file()


def test_the_crisp_run_s_steps_are_checked_and_the_steps_it_names_resolve_it(swept):
    """The command says how far the crisp run's stable states move when resolved
    (``study.sweepcheck``); run again at the steps it names, they move by no more than the
    tolerance."""
    from fuzzygear.case.study import load_study
    from fuzzygear.model.resolution import TOL
    from fuzzygear.study.sweepcheck import crisp_resolution

    cfg_path, _, p = swept
    assert "the crisp run's stable states" in p.stdout + p.stderr
    cfg = load_study(cfg_path, solver_kind="dynamic")
    change, need = crisp_resolution(cfg, [340.0, 360.0], 256)
    assert change > 0 and need >= 512
    again, _ = crisp_resolution(cfg, [340.0, 360.0], need)
    assert again <= TOL
