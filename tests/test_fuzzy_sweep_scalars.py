"""The fuzzy sweep's scalars (``study.sweep.sweep_scalars``: the jump speeds, the resonance
speed, the peak DTE) and influences: the definitions on passes made by hand; through the
command, the scalars' intervals against the study's runs evaluated here, a jump between the
grid speeds of its pass's DTE step, a jump the range does not hold not computed, the
influences' normalisation, and report.html and fuzzy_sweep.nc holding them."""

import csv
import warnings

import numpy as np
import pytest

from fuzzygear.study.sweep import sweep_scalars

from .test_cli import run

W = np.array([300.0, 320.0, 340.0, 360.0, 380.0, 400.0])
NAN = np.nan


def test_a_band_of_two_states_gives_each_pass_s_jump_at_its_end():
    """Softening (the run-up low in the band 320-360, the run-down high) and hardening (the
    other way round): the run-up jumps past the band's top, between 360 and 380, the
    run-down below its bottom, between 300 and 320; the peak is the run-down's at 320."""
    up = [3.0, 2.5, 2.6, 2.8, 7.0, 5.0]
    down = [3.0, 11.0, 10.0, 9.0, 7.0, 5.0]
    assert list(sweep_scalars(W, up, down)) == [370.0, 310.0, 320.0, 11.0]
    hard = sweep_scalars(W, [2.0, 9.0, 10.0, 11.0, 3.0, 2.5], [2.0, 3.0, 3.1, 3.2, 3.0, 2.5])
    assert list(hard) == [370.0, 310.0, 360.0, 11.0]
    # an unequal grid: the midpoint of the bracket, nothing else
    w = np.array([300.0, 310.0, 340.0, 345.0, 400.0, 410.0])
    assert list(sweep_scalars(w, up, down)[:2]) == [372.5, 305.0]


def test_a_jump_the_range_does_not_hold_is_not_computed():
    up = np.array([2.5, 2.6, 2.8, 3.0, 3.2, 3.4])
    down = np.array([2.5, 11.0, 10.0, 9.0, 8.5, 8.0])
    s = sweep_scalars(W, up, down)  # the band reaches the top: the run-up jumps above 400
    assert np.isnan(s[0]) and s[1] == 310.0
    assert s[2] == 320.0 and s[3] == 11.0
    # the band from the first speed: the run-down jumps below 300, and the peak is at 300
    s = sweep_scalars(W, [2.0, 2.1, 2.2, 7.0, 6.0, 5.0], [12.0, 11.0, 10.0, 7.0, 6.0, 5.0])
    assert s[0] == 350.0 and np.isnan(s[1:]).all()
    # one state at every speed (within 2 %): no jump the grid resolves, a resonance inside
    s = sweep_scalars(W, [2.0, 3.0, 8.0, 4.0, 3.0, 2.0], [2.0, 3.0, 8.1, 4.0, 3.0, 2.0])
    assert np.isnan(s[:2]).all() and s[2] == 340.0 and s[3] == 8.1
    # below the band the run-down has no stable state: where it went is not known
    s = sweep_scalars(W, [2.4, 2.5, 2.6, 2.8, 7.0, 5.0], [NAN, 11.0, 10.0, 9.0, 7.0, 5.0])
    assert s[0] == 370.0 and np.isnan(s[1])
    assert s[2] == 320.0  # one pass's state at 300 is enough for the peak
    # no stable state on either pass at 300: the peak is not computed
    s = sweep_scalars(W, [NAN, 2.5, 2.6, 2.8, 7.0, 5.0], [NAN, 11.0, 10.0, 9.0, 7.0, 5.0])
    assert s[0] == 370.0 and np.isnan(s[1:]).all()


def test_of_two_bands_the_wider_gap_s_gives_the_jumps():
    up = [2.0, 2.2, 2.0, 2.0, 3.0, 7.0]
    down = [2.0, 2.6, 2.0, 9.0, 8.0, 7.0]  # 320: 0.4 apart, 360-380: 7 and 5 apart
    s = sweep_scalars(W, up, down)
    assert s[0] == 390.0 and s[1] == 350.0


STUDY = """
[fuzzy]
levels = 2
scheme = "reduced"

[fuzzy.parameters."model.tooth.k_phi"]
shape = "triangular"
values = [1.10e7, 1.15e7, 1.20e7]

[fuzzy.parameters."model.tooth.c_phi"]
shape = "triangular"
values = [15.0, 20.0, 25.0]
"""
SPEEDS = [355.0, 365.0, 375.0, 390.0, 410.0]  # about the reference pair's fold, 369.68 rad/s
STEPS = 64


@pytest.fixture(scope="module")
def swept(tmp_path_factory):
    from .conftest import PAPER

    folder = tmp_path_factory.mktemp("fuzzy-scalars")
    text = PAPER.read_text()
    cfg = folder / "study.toml"
    cfg.write_text(text[:text.index("[fuzzy]")] + STUDY)
    out = folder / "out"
    p = run("sweep", cfg, "--fuzzy", "--speeds", ",".join(map(str, SPEEDS)), "--steps",
            STEPS, "--out", out, "--quiet", "--workers", "1")
    assert p.returncode == 0, p.stderr
    return cfg, out, p


@pytest.fixture(scope="module")
def by_hand(swept):
    """The study's runs evaluated here, one by one: its plan, the passes' DTE (runs, 2, n),
    and each run's scalars."""
    from fuzzygear.case.study import load_study
    from fuzzygear.study.runner import make_plan
    from fuzzygear.study.sweep import SweepModel

    cfg = load_study(swept[0], solver_kind="dynamic")
    plan = make_plan(cfg)
    model = SweepModel.from_case(cfg.case, SPEEDS, STEPS)
    outputs = np.array([model(**plan.parameters(i)) for i in range(plan.n_evaluations)])
    dte = outputs.reshape(len(outputs), 2, 3, len(SPEEDS))[:, :, 0]
    return plan, dte, np.array([sweep_scalars(SPEEDS, u, d) for u, d in dte])


@pytest.fixture(scope="module")
def dataset(swept):
    import xarray as xr

    with xr.open_dataset(swept[1] / "fuzzy_sweep.nc") as ds:
        return ds.load()


def _above(plan, j):
    """The runs whose outputs level j's interval holds: its own and every level's above."""
    return np.unique(np.concatenate([plan.members(k) for k in range(j, len(plan.mu))]))


def test_the_scalars_are_the_runs_evaluated_by_hand(by_hand, dataset):
    """Each level's interval of each scalar is the min and max over the runs of that level
    and those above, evaluated here; not computed (NaN) where one of them has none."""
    from fuzzygear.output.branches import SCALARS

    plan, _, scal = by_hand
    for j in range(len(plan.mu)):
        vals = scal[_above(plan, j)]
        for i, s in enumerate(SCALARS):
            lo, up = dataset[f"{s}_lower"].values[j], dataset[f"{s}_upper"].values[j]
            if np.isnan(vals[:, i]).any():
                assert np.isnan(lo) and np.isnan(up), (s, j)
            else:
                want = (vals[:, i].min(), vals[:, i].max())
                assert (lo, up) == pytest.approx(want, rel=1e-12), (s, j)
    # the crisp run's run-up jumps between 365 and 375 rad/s, where the continuation finds
    # the reference pair's fold (369.68 rad/s, tests/test_periodic.py)
    assert dataset["jump_up_speed_lower"].values[-1] == 370.0
    assert np.isfinite(scal[:, 0]).sum() >= len(scal) - 2  # a run past its jump may find none


def test_the_run_up_s_jump_lies_between_the_speeds_of_its_dte_step(by_hand, swept):
    """Each run's run-up jump is the midpoint of the two speeds between which its DTE rises
    most, where it joins the run-down's state; the CSV's support stands for the brackets of
    all the runs."""
    plan, dte, scal = by_hand
    w = np.array(SPEEDS)
    for (up, down), jump in zip(dte, scal[:, 0], strict=True):
        if np.isnan(jump):
            continue
        k = int(np.argmax(np.abs(np.diff(up))))
        assert w[k] < jump < w[k + 1] and jump == 0.5 * (w[k] + w[k + 1])
        assert up[k + 1] == pytest.approx(down[k + 1], rel=1e-4)
        assert up[k] < 0.7 * down[k]
    rows = [r for r in csv.DictReader((swept[1] / "fuzzy_sweep_scalars.csv").open())
            if r["output"] == "jump_up_speed"]
    for j, row in enumerate(rows):  # each level's runs jump between within_low and _high
        if row["lower"] == "":
            assert row["within_low"] == row["within_high"] == ""
            continue
        ks = [int(np.argmax(np.abs(np.diff(dte[r, 0])))) for r in _above(plan, j)]
        assert float(row["within_low"]) == w[min(ks)]
        assert float(row["within_high"]) == w[max(ks) + 1]


def test_a_jump_below_the_range_is_not_computed(by_hand, swept, dataset):
    """The run-down's band of two states reaches the range's first speed in every run: its
    jump lies below it, so the scalar is not computed at any level, its cells empty, and the
    command and report say so, never printing NaN."""
    import re

    _, _, scal = by_hand
    assert np.isnan(scal[:, 1]).all()
    assert np.isnan(dataset["jump_down_speed_lower"].values).all()
    rows = [r for r in csv.DictReader((swept[1] / "fuzzy_sweep_scalars.csv").open())
            if r["output"] == "jump_down_speed"]
    assert len(rows) == 3 and all(r["lower"] == r["upper"] == "" for r in rows)
    out, report = swept[2].stdout, (swept[1] / "report.html").read_text()
    assert "run-down's jump speed: support not computed" in out
    report = re.sub(r"base64,[A-Za-z0-9+/=]+", "", report)  # the figure's bytes
    assert "not computed" in report and not re.search(r"\bnan\b", out + report, re.I)


def test_the_influences_are_the_static_study_s_and_sum_to_one(by_hand, swept, dataset):
    """Each output's shares sum to 1 over the parameters (not computed where its interval
    is not); on the scalars they are fuzzy.influence's of the runs evaluated here."""
    from fuzzygear.fuzzy.transformation import retransform
    from fuzzygear.output.branches import SCALARS

    plan, _, scal = by_hand
    groups = {}
    for r in csv.DictReader((swept[1] / "fuzzy_sweep_influence.csv").open()):
        groups.setdefault((r["output"], r["pass"], r["speed_rad_s"], r["method"]), []).append(r)
    assert len(groups) == 3 * (3 * 2 * len(SPEEDS) + len(SCALARS))
    for key, rows in groups.items():
        assert [r["parameter"] for r in rows] == ["model.tooth.k_phi", "model.tooth.c_phi"]
        if rows[0]["status"] == "":
            assert sum(float(r["rho"]) for r in rows) == pytest.approx(1.0, abs=1e-7), key
        else:
            assert all(r["rho"] == "" and r["status"] == rows[0]["status"] for r in rows)
    assert groups[("jump_down_speed", "", "", "hanss")][0]["status"] == "not computed"
    res = retransform(plan, scal, np.ones(len(scal), bool))
    for method in ("hanss", "paper_unit_free", "paper"):
        with warnings.catch_warnings():  # the gains standardised by a crisp value it lacks
            warnings.simplefilter("ignore", RuntimeWarning)
            inf = res.influence(method)
        got = dataset[f"scalar_influence_{method}"].values
        for i, s in enumerate(SCALARS):
            if np.isnan(scal[:, i]).any():  # a run has none: not computed
                assert np.isnan(got[:, i]).all(), (method, s)
                continue
            want = [inf.rho[n][i] for n in plan.names]
            assert got[:, i] == pytest.approx(want, rel=1e-12, nan_ok=True), (method, s)


def test_the_report_and_the_dataset_hold_them(swept, dataset):
    """report.html: the scalars' table with the dataset's crisp jump, the influence
    tables, the figure inlined; fuzzy_sweep.nc: the units in each scalar's attributes."""
    from html import unescape

    from fuzzygear.output.branches import SCALAR_UNITS, SCALARS

    html = unescape((swept[1] / "report.html").read_text())
    lo, up = (dataset[f"jump_up_speed_{e}"].values[-1] for e in ("lower", "upper"))
    assert f"<td>1.000</td><td>[{lo:.5g}, {up:.5g}] (within 365 to 375)</td>" in html
    for text in ("run-up's jump speed (rad/s)", "peak DTE peak-to-peak (µm)", "Hanss",
                 "paper, unit-free", "model.tooth.c_phi", "data:image/png;base64,"):
        assert text in html
    for s in SCALARS:
        assert dataset[f"{s}_lower"].attrs["units"] == SCALAR_UNITS[s]
    assert dataset["speed"].attrs["units"] == "rad/s"
    assert dataset["influence_hanss"].dims == ("parameter", "pass", "measure", "speed")
