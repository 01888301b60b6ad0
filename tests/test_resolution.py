"""The steps a mesh cycle needs (``model.resolution``): a state the default 256 steps do not
resolve is solved again finer until its numbers stop changing, and then agrees with the same
state at 4096 steps, an independent, finer solution; a state they resolve stops at the first
doubling; a sweep's states carry their steps and change into sweep.csv."""

import csv

import numpy as np
import pytest

from fuzzygear.case import build_model, dynamic_settings
from fuzzygear.model import resolution
from fuzzygear.model.damping import resolved
from fuzzygear.model.periodic import CycleMap

from .test_cli import run


@pytest.fixture(scope="module")
def paper_map(paper_case):
    model, s = build_model(paper_case), dynamic_settings(paper_case)
    return CycleMap(resolved(model, s), s)


def _numbers(st):
    return np.array([st.dte_pp, st.dte_rms, st.force_factor])


def test_an_unresolved_force_factor_is_solved_finer_until_it_agrees_with_4096_steps(paper_map):
    """At 346 rad/s the reference pair's stable state has its force factor 4 % off at 256 steps
    (its teeth's highest modes make some 70 oscillations a mesh cycle, 3.6 steps each): the
    check finds it, solves it again finer (1024 steps at once: 8 an oscillation of that
    mode) until it stops changing, and the state it returns has DTE, RMS and
    force factor within 0.1 % of those of the same state at 4096 steps."""
    cm = paper_map
    st = cm.steady(346.0)
    assert st.converged and st.stable
    fine = resolution.with_steps(cm, 4096).steady(346.0, st.y0)
    assert fine.converged
    assert abs(st.force_factor / fine.force_factor - 1) > 0.02  # the trouble is real
    (out,), steps, change = resolution.resolve(cm, [st])
    assert out.converged and out.stable and steps[0] > 256 and change[0] <= resolution.TOL
    assert _numbers(out) == pytest.approx(_numbers(fine), rel=1e-3)


def test_a_resolved_state_stops_at_the_first_doubling(paper_map):
    """At 500 rad/s the teeth's highest mode makes 51 oscillations a mesh cycle (8 steps each
    at least: 408) and the state's numbers change by less than the tolerance at 512: one
    doubling, the state kept at 512 steps. At 350 rad/s they change as little, but the mode
    makes 73: refined to 1024 steps (8 an oscillation at least), its numbers as little
    changed."""
    cm = paper_map
    assert cm.highest_frequency / (cm.z1 * 500.0) == pytest.approx(51.0, abs=0.5)
    st = cm.steady(500.0)
    (out,), steps, change = resolution.resolve(cm, [st])
    assert steps[0] == 512 and change[0] <= resolution.TOL and out.te.size == 513
    st = cm.steady(350.0)
    (out,), steps, change = resolution.resolve(cm, [st])
    assert steps[0] == 1024 and change[0] < 1e-3 and out.te.size == 1025
    assert _numbers(out) == pytest.approx(_numbers(st), rel=2e-3)


def test_an_unconverged_state_is_left_as_it_is(paper_map):
    st = paper_map.steady(350.0, max_iter=1)
    assert not st.converged
    (out,), steps, change = resolution.resolve(paper_map, [st])
    assert out is st and steps[0] == 256 and np.isnan(change[0])


def test_the_sweep_csv_gives_each_state_its_steps_and_change(tmp_path):
    p = run("sweep", "examples/paper.toml", "--speeds", "340,346", "--out", tmp_path, "--quiet")
    assert p.returncode == 0, p.stderr
    rows = list(csv.DictReader((tmp_path / "sweep.csv").open()))
    assert rows and all(r["converged"] == "1" for r in rows)
    assert all(int(r["steps"]) >= 1024 and float(r["resolution"]) <= resolution.TOL
               for r in rows)  # 8 steps an oscillation of the 74-75 a cycle, at least
    assert "steps a mesh cycle: 1024" in p.stdout
