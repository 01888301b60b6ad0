"""The run log never maps a stored value onto another point: run keys are named parameter sets."""

import json
import sqlite3
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fuzzygear.case.study import load_study
from fuzzygear.errors import InputError
from fuzzygear.study.runlog import params_texts, run_key, run_keys
from fuzzygear.study.runner import run_study

from .conftest import PAPER

TIPS = {  # two parameters with the same support: a swap of their values changes the result
    "geometry.pinion.tip_diameter": "values = [155.4, 156.0, 156.6]",
    "geometry.gear.tip_diameter": "values = [155.4, 156.0, 156.6]",
    "model.tooth.k_phi": "values = [0.80e7, 1.15e7, 1.50e7]",
}


def study_file(tmp_path, names, tag):
    """The reference case with the fuzzy parameters ``names``, in that order (levels 2,
    points 3, 16 positions)."""
    text = PAPER.read_text()
    text = text[:text.index('[fuzzy.parameters."model.tooth.k_phi"]')]
    text = text.replace("levels = 6 ", "levels = 2 ").replace("points = 7\n", "points = 3\n")
    text = text.replace("positions = 64", "positions = 16")
    for n in names:
        text += f'\n[fuzzy.parameters."{n}"]\n{TIPS[n]}\n'
    text += '\n[study]\nreport_positions = [0.2]\n'
    path = tmp_path / f"{tag}.toml"
    path.write_text(text)
    return load_study(path)


def test_run_key_is_independent_of_order_and_names_its_values():
    a = run_key(["b", "a"], [2.0, 1.0])
    assert a == run_key(["a", "b"], [1.0, 2.0])
    assert a != run_key(["a", "b"], [2.0, 1.0])  # the swapped values are another point
    assert json.loads(a) == {"a": "1.0", "b": "2.0"}
    assert run_key(["a"], [0.1 + 0.2]) != run_key(["a"], [0.3])  # full precision


def test_reordered_parameters_reuse_the_log_without_swapping_values(tmp_path):
    pin, gear = "geometry.pinion.tip_diameter", "geometry.gear.tip_diameter"
    out = tmp_path / "o"
    first = run_study(study_file(tmp_path, [pin, gear], "ab"), out, outputs=False)
    assert not (out / "runlog.sqlite-wal").exists()  # closed (``close_later``) on return
    swapped = study_file(tmp_path, [gear, pin], "ba")
    again = run_study(swapped, out, outputs=False)
    fresh = run_study(swapped, tmp_path / "fresh", outputs=False)
    assert again.evaluated_now == 0 and again.reused == first.result.n_evaluations
    assert np.array_equal(again.result.lower, fresh.result.lower)
    assert np.array_equal(again.result.upper, fresh.result.upper)
    assert np.array_equal(again.result.outputs, fresh.result.outputs)


def test_the_swap_would_change_the_runs(tmp_path):
    """Without named keys the swapped study would read each stored run at the mirrored point:
    those differ, so the test above can fail."""
    pin, gear = "geometry.pinion.tip_diameter", "geometry.gear.tip_diameter"
    res = run_study(study_file(tmp_path, [pin, gear], "ab"), tmp_path / "o",
                    outputs=False).result
    pts = res.plan.points
    mirrored = {tuple(p): i for i, p in enumerate(pts)}
    diffs = [np.max(np.abs(res.outputs[i] - res.outputs[mirrored[(p[1], p[0])]]))
             for i, p in enumerate(pts)]
    assert max(diffs) > 0.05  # um


@pytest.mark.parametrize("before,after", [
    (["model.tooth.k_phi"], ["model.tooth.k_phi", "geometry.pinion.tip_diameter"]),  # added
    (["model.tooth.k_phi", "geometry.pinion.tip_diameter"], ["model.tooth.k_phi"]),  # removed
])
def test_added_or_removed_parameter_is_another_study(tmp_path, before, after):
    out = tmp_path / "o"
    run_study(study_file(tmp_path, before, "before"), out, outputs=False)
    cfg = study_file(tmp_path, after, "after")
    with pytest.raises(InputError, match="different study"):
        run_study(cfg, out, outputs=False)
    renewed = run_study(cfg, out, outputs=False, new=True)
    fresh = run_study(cfg, tmp_path / "fresh", outputs=False)
    assert renewed.reused == 0
    assert np.array_equal(renewed.result.lower, fresh.result.lower)


def test_a_log_with_old_positional_keys_is_rekeyed_from_its_names(tmp_path):
    pin, gear = "geometry.pinion.tip_diameter", "geometry.gear.tip_diameter"
    out = tmp_path / "o"
    cfg = study_file(tmp_path, [pin, gear], "ab")
    run_study(cfg, out, outputs=False)
    db = sqlite3.connect(out / "runlog.sqlite")
    with db:  # the keys as written before named keys: values in the config's order
        for key, params in db.execute("SELECT key, params FROM runs").fetchall():
            old = ",".join(repr(float(v)) for v in json.loads(params).values())
            db.execute("UPDATE runs SET key=? WHERE key=?", (old, key))
        db.execute("DELETE FROM meta WHERE key='key_format'")
    db.close()
    swapped = study_file(tmp_path, [gear, pin], "ba")
    again = run_study(swapped, out, outputs=False)
    fresh = run_study(swapped, tmp_path / "fresh", outputs=False)
    assert again.evaluated_now == 0
    assert np.array_equal(again.result.outputs, fresh.result.outputs)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.text(min_size=1, max_size=12), min_size=1, max_size=5, unique=True),
       st.data())
def test_run_keys_are_run_key_of_every_row(names, data):
    """The keys built at once are the reference ``run_key`` strings, for any names (quotes,
    non-ASCII) and any floats (signed zero, infinities, NaN, subnormals)."""
    rows = data.draw(st.lists(st.lists(st.floats(allow_nan=True), min_size=len(names),
                                       max_size=len(names)), min_size=1, max_size=6))
    assert run_keys(names, np.array(rows)) == [run_key(names, r) for r in rows]


@settings(max_examples=60, deadline=None)
@given(st.lists(st.text(min_size=1, max_size=12), min_size=1, max_size=5, unique=True),
       st.data())
def test_params_texts_are_the_json_of_every_row(names, data):
    """The params column built at once is json's text of each row's {name: value}, in the
    names' order, and reads back to the same floats, for any names and floats."""
    rows = data.draw(st.lists(st.lists(st.floats(allow_nan=True), min_size=len(names),
                                       max_size=len(names)), min_size=1, max_size=6))
    texts = params_texts(names, np.array(rows))
    assert texts == [json.dumps(dict(zip(names, map(float, r), strict=True))) for r in rows]
    back = [list(json.loads(t).values()) for t in texts]
    np.testing.assert_array_equal(np.array(back, float), np.array(rows, float))


def test_the_log_is_synced_to_the_disk_by_the_clock(tmp_path, monkeypatch):
    """Commits go to the write-ahead log (readable at once, by any connection); the database
    file itself takes them at a checkpoint, which ``record`` makes every CHECKPOINT_S."""
    from fuzzygear.study import runlog

    path = tmp_path / "runlog.sqlite"
    names = ["a", "b"]
    rng = np.random.default_rng(1)

    def batch(n):
        return rng.normal(size=(n, 2)), [(True, rng.normal(size=64), 0.0, "h")] * n

    monkeypatch.setattr(runlog, "CHECKPOINT_S", 1e9)
    log = runlog.RunLog(path, "fp")
    log.record(names, *batch(300))
    unsynced = path.stat().st_size
    other = sqlite3.connect(path)
    assert other.execute("SELECT COUNT(*) FROM runs").fetchone()[0] == 300
    other.close()
    monkeypatch.setattr(runlog, "CHECKPOINT_S", 0.0)
    log.record(names, *batch(1))
    assert path.stat().st_size > unsynced + 300 * 64 * 8  # the 301 curves are in the file
    log.close()


def test_close_later_checkpoints_into_the_file_from_another_thread(tmp_path, monkeypatch):
    """``close_later`` closes the connection from a thread of its own (which sqlite3 refuses
    unless the connection allows it): once joined, the database file alone holds every row and
    the WAL is gone."""
    from fuzzygear.study import runlog

    path = tmp_path / "runlog.sqlite"
    monkeypatch.setattr(runlog, "CHECKPOINT_S", 1e9)
    log = runlog.RunLog(path, "fp")
    rows = np.arange(400.0).reshape(200, 2)
    log.record(["a", "b"], rows, [(True, np.full(64, float(i)), 0.0, "h") for i in range(200)])
    size = path.stat().st_size
    closer = log.close_later()
    closer.join()
    assert not closer.is_alive()
    assert not Path(str(path) + "-wal").exists()
    assert path.stat().st_size > size + 200 * 64 * 8
    back = runlog.RunLog(path, "fp")
    curves, ok, failures, missing = back.fill(["a", "b"], rows)
    back.close()
    assert ok.all() and not failures and missing.size == 0
    np.testing.assert_array_equal(curves, np.repeat(np.arange(200.0)[:, None], 64, axis=1))


@pytest.mark.parametrize("collide", [False, True])
def test_fill_puts_every_curve_on_its_own_rows_even_when_key_hashes_collide(
        tmp_path, monkeypatch, collide):
    """``fill`` finds rows by their keys' hashes and confirms each by the whole key: with a hash
    that sends every key to one of three values, each row still gets its own curve, a logged
    point that is no row's is left out, a repeated point fills each of its rows, and the rows
    not logged are missing."""
    from fuzzygear.study import runlog

    if collide:
        monkeypatch.setattr(runlog, "_hash", lambda key: len(key) % 3)
    log = runlog.RunLog(tmp_path / "runlog.sqlite", "fp")
    logged = np.array([[0.1 * i, -1.0 * i] for i in range(40)])
    log.record(["a", "b"], logged, [(True, np.full(8, float(i)), 0.0, "h") for i in range(40)])
    log.record(["a", "b"], np.array([[9.5, 9.5]]), [(False, "diverged", 0.0, "h")])
    # asked for in another order, with a repeat, a failure and two points never run
    order = [7, 3, 3, 39, 0]
    points = np.vstack([logged[order], [[9.5, 9.5], [5.0, 5.0], [0.1, 0.0]]])
    curves, ok, failures, missing = log.fill(["a", "b"], points)
    log.close()
    assert ok.tolist() == [True] * 5 + [False] * 3
    np.testing.assert_array_equal(curves[:5], np.repeat(np.array(order, float)[:, None], 8, 1))
    assert failures == [(5, "diverged")]
    assert missing.tolist() == [6, 7]
