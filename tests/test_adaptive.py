"""The adaptive scheme: exact on monotone models with the reduced form's corners, refined by
real runs where a model is not monotone, resumable through the run log."""

import numpy as np
import pytest

from fuzzygear.fuzzy import TriangularFuzzyNumber as T
from fuzzygear.fuzzy import transformation_method


def bump(x, y):
    return -((x - 0.2) ** 2) + 0.1 * y


def wavy(x, y):
    return np.sin(3 * x) * np.cos(2 * y) + x * y


def linear(a, b, c):
    return 2 * a - 5 * b + 0.5 * c


def test_monotone_model_needs_no_refinement_and_is_exact():
    nums = {"a": T(0, 1, 3), "b": T(1, 1.2, 1.4), "c": T(-4, 0, 4)}
    res = transformation_method(linear, nums, levels=4, scheme="adaptive")
    # 4 levels x (8 corners + 12 edge midpoints) + the modal point: nothing more was needed
    assert res.n_evaluations == 4 * (8 + 12) + 1
    assert np.all(res.error_estimate == 0)
    ref = transformation_method(linear, nums, levels=4, scheme="reduced")
    assert np.allclose(res.lower, ref.lower) and np.allclose(res.upper, ref.upper)
    # influence from the corners, as for the reduced form
    for n in nums:
        assert res.influence("hanss").rho[n] == pytest.approx(ref.influence("hanss").rho[n])


def test_interior_extremum_is_found_not_assumed_away():
    # max over x of -(x - 0.2)^2 is inside every level's interval: the corners miss it (the
    # reduced form's upper bound is too low), the edge check flags it and the parabola finds it
    nums = {"x": T(-1, 0, 1), "y": T(0, 1, 2)}
    res = transformation_method(bump, nums, levels=4, scheme="adaptive")
    reduced = transformation_method(bump, nums, levels=4, scheme="reduced")
    y_hi = np.array([nums["y"].alpha_cut(m)[1] for m in res.mu])
    x_lo, x_hi = np.array([nums["x"].alpha_cut(m) for m in res.mu]).T
    exact = np.where((x_lo <= 0.2) & (x_hi >= 0.2), 0.0,
                     -np.minimum((x_lo - 0.2) ** 2, (x_hi - 0.2) ** 2)) + 0.1 * y_hi
    assert np.allclose(res.upper, exact, atol=1e-12)
    assert np.all(reduced.upper[:-1] < exact[:-1] - 1e-3)
    assert res.n_evaluations > 4 * (4 + 4) + 1  # it refined


def test_non_monotone_model_within_its_tolerance_of_a_dense_grid():
    nums = {"x": T(-1, 0, 1.2), "y": T(-0.5, 0.3, 1)}
    res = transformation_method(wavy, nums, levels=5, scheme="adaptive", rtol=1e-4)
    dense = transformation_method(wavy, nums, levels=5, scheme="grid", points=201)
    width = np.where(dense.upper > dense.lower, dense.upper - dense.lower, 1.0)
    assert np.max((res.lower - dense.lower) / width) < 1e-3
    assert np.max((dense.upper - res.upper) / width) < 1e-3
    assert res.n_evaluations < 0.01 * dense.n_evaluations
    # every reported end is a real run's output
    for j in range(len(res.mu)):
        assert np.min(np.abs(res.outputs - res.lower[j])) == 0
        assert np.min(np.abs(res.outputs - res.upper[j])) == 0


CALLS = {"n": 0, "limit": None}


def counted_bump(**values):
    """A picklable model of config paths that can be told to stop (Ctrl-C) after some calls."""
    CALLS["n"] += 1
    if CALLS["limit"] is not None and CALLS["n"] > CALLS["limit"]:
        raise KeyboardInterrupt
    x, y = values["model.tooth.joint_radius_offset"], values["geometry.backlash"]
    return np.array([bump(10 * x, 10 * y), -bump(10 * x, 10 * y)])


def test_an_interrupted_adaptive_study_resumes_without_repeating_runs(tmp_path):
    from fuzzygear.case.study import load_study
    from fuzzygear.errors import Interrupted
    from fuzzygear.study.runlog import RunLog
    from fuzzygear.study.runner import run_study

    from .test_flank import _study_file

    params = ('[fuzzy.parameters."model.tooth.joint_radius_offset"]\n'
              'values = [-0.1, 0.0, 0.1]\n'
              '[fuzzy.parameters."geometry.backlash"]\nvalues = [0.0, 0.07, 0.14]\n')
    path = _study_file(tmp_path, params)
    path.write_text(path.read_text().replace("levels = 2", 'levels = 3\nscheme = "adaptive"'))
    cfg = load_study(path)
    fresh = run_study(cfg, tmp_path / "fresh", model=counted_bump, outputs=False)
    total = fresh.result.n_evaluations
    assert total > 3 * 8 + 1  # refined: the bump's maximum is inside
    CALLS.update(n=0, limit=total - 3)  # stops in the refinement rounds
    with pytest.raises(Interrupted):
        run_study(cfg, tmp_path / "again", model=counted_bump, outputs=False)
    CALLS.update(n=0, limit=None)
    resumed = run_study(cfg, tmp_path / "again", model=counted_bump, outputs=False)
    assert 0 < resumed.evaluated_now < total and resumed.reused > 0
    assert resumed.result.n_evaluations == total
    assert np.array_equal(resumed.result.lower, fresh.result.lower)
    assert np.array_equal(resumed.result.upper, fresh.result.upper)
    log = RunLog(tmp_path / "again" / "runlog.sqlite", cfg.fingerprint())
    attempts = [a for (a,) in log.db.execute("SELECT attempts FROM runs")]
    log.close()
    assert set(attempts) == {1} and len(attempts) == total  # nothing was run twice


def test_a_trapezoidal_core_is_searched_too():
    # the core [-0.5, 0.5] holds the maximum of -(x - 0.2)^2: the top level's interval is
    # [min at the core's far end, 0]
    from fuzzygear.fuzzy import TrapezoidalFuzzyNumber

    res = transformation_method(lambda x: -((x - 0.2) ** 2),
                                {"x": TrapezoidalFuzzyNumber(-1, -0.5, 0.5, 1)}, levels=2,
                                scheme="adaptive")
    assert res.upper[-1] == pytest.approx(0.0, abs=1e-12)
    assert res.lower[-1] == pytest.approx(-0.49)


def test_an_interrupted_adaptive_study_counts_its_saved_runs_of_no_total():
    """The adaptive scheme's refinement adds runs until it converges: an interrupted study's
    line says how many are saved, not "of" the first round's plan (a sweep stopped at 2468
    runs once said "2468 of 673"); any other scheme's says of how many."""
    from types import SimpleNamespace

    from fuzzygear.study.runner import _of

    assert _of(SimpleNamespace(scheme="adaptive", n_evaluations=673)) == ""
    assert _of(SimpleNamespace(scheme="grid", n_evaluations=241)) == " of 241"
