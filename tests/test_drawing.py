"""The helper process that draws and writes outputs (``fuzzygear.output.drawing``)."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

from fuzzygear.output import drawing

ROOT = Path(__file__).resolve().parents[1]


def _pid_and(x):
    return os.getpid(), x


def test_helper_runs_the_tasks_in_their_order_in_two_processes():
    with drawing.helper(()) as ex:
        if ex is None:
            pytest.skip("no second core or no fork here")
        out = drawing.run_all(ex, [(_pid_and, (k,)) for k in range(5)])
    assert [x for _, x in out] == [0, 1, 2, 3, 4]
    pids = {pid for pid, _ in out}
    # the first task in the helper's forked process, the rest in the helper: neither is this one
    assert len(pids) == 2 and os.getpid() not in pids
    assert out[0][0] != out[1][0] and len({pid for pid, _ in out[1:]}) == 1


def test_helper_keeps_dask_out():
    """In a fresh command's process the helper cannot import dask (xarray would, to tell dask
    arrays apart), and the process that started it still can. (Where dask is imported before
    the fork, the helper has it already, at no cost.)"""
    code = ("import sys\n"
            "from fuzzygear.output import drawing\n"
            "from tests.test_drawing import _dask_blocked\n"
            "with drawing.helper(()) as ex:\n"
            "    blocked = None if ex is None else ex.submit(_dask_blocked).result()\n"
            "import dask\n"
            "print(blocked, dask.__name__)\n")
    p = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    blocked, name = p.stdout.split()
    if blocked == "None":
        pytest.skip("no second core or no fork here")
    assert blocked == "True" and name == "dask"


def _dask_blocked():
    return "dask" in sys.modules and sys.modules["dask"] is None


def test_a_drawn_study_leaves_xarray_to_the_helper(tmp_path):
    """With the helper writing the dataset, the command's own process never imports xarray
    (with pandas and dask, about 40 MiB here), and the dataset is written."""
    from .test_study import small_study

    cfg = small_study(tmp_path, levels=1, points=2)
    words = _fresh_process("from fuzzygear.cli import app\n"
                           f"app(['study', {str(cfg)!r}, '--out', {str(tmp_path / 'out')!r}, "
                           "'--quiet'], standalone_mode=False)\n"
                           "print('xarray' in sys.modules)\n")
    assert words[-1] == "False"
    assert (tmp_path / "out" / "study.nc").stat().st_size > 1000


def _fresh_process(code):
    """The words ``code`` prints, run (after ``import sys``) by a fresh interpreter in the
    repository; skips where there is no second core (no helper, no forked processes)."""
    if (os.cpu_count() or 1) < 2:
        pytest.skip("no second core: the study's own process writes and draws")
    p = subprocess.run([sys.executable, "-c", "import sys\n" + code], cwd=ROOT,
                       capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    return p.stdout.split()


def test_a_large_study_writes_its_outputs_from_forked_processes(tmp_path):
    """A study whose curves stay in its own process (more than ``HAND_OVER``, or no helper)
    writes the dataset and draws the figures in processes forked from it: it imports neither
    xarray nor matplotlib, and the forked processes keep dask out as the helper does."""
    from fuzzygear.study.runner import FIGURES

    from .test_study import small_study

    cfg = small_study(tmp_path, levels=1, points=2)
    words = _fresh_process(
        "from fuzzygear.output import drawing\n"
        "from fuzzygear.study import runner\n"
        "from fuzzygear.case.study import load_study\n"
        "from tests.test_drawing import _dask_blocked\n"
        f"runner.run_study(load_study({str(cfg)!r}), {str(tmp_path / 'out')!r})\n"
        "print('xarray' in sys.modules, 'matplotlib' in sys.modules,\n"
        "      all(drawing.forked({k: (_dask_blocked, ()) for k in 'ab'}).values()))\n")
    assert words[-3:] == ["False", "False", "True"]
    assert (tmp_path / "out" / "study.nc").stat().st_size > 1000
    assert all((tmp_path / "out" / name).stat().st_size > 1000 for name in FIGURES.values())


def test_outputs_are_written_where_xarray_was_imported_first(tmp_path):
    """A process that imported xarray before (a user's script, a test session) hands its
    helpers and forked processes an xarray that has found dask installed: they keep dask in,
    or xarray's first dataset fails to import it. Both ways of writing the outputs."""
    from .test_study import small_study

    cfg = small_study(tmp_path, levels=1, points=2)
    words = _fresh_process(
        "import xarray\n"
        "from fuzzygear.cli import app\n"
        "from fuzzygear.study import runner\n"
        "from fuzzygear.case.study import load_study\n"
        f"runner.run_study(load_study({str(cfg)!r}), {str(tmp_path / 'forked')!r})\n"
        f"app(['study', {str(cfg)!r}, '--out', {str(tmp_path / 'helpers')!r}, '--quiet'],\n"
        "    standalone_mode=False)\n"
        "print('done')\n")
    assert words[-1] == "done"
    for out in ("forked", "helpers"):
        assert (tmp_path / out / "study.nc").stat().st_size > 1000


def test_a_large_study_hands_the_helper_its_figures_without_the_curves(tmp_path):
    """Above ``HAND_OVER`` the figures' helper gets the result without the runs' curves and the
    runs Fig 5 draws, and a forked process writes the dataset: the same figures, byte for
    byte, as the helper drawing from the whole result, and the same dataset."""
    import xarray as xr

    from fuzzygear.study.runner import FIGURES

    from .test_study import small_study

    cfg = small_study(tmp_path, levels=2, points=3)
    words = _fresh_process(
        "from fuzzygear.cli import app\n"
        "from fuzzygear.study import runner\n"
        f"for out, limit in (({str(tmp_path / 'whole')!r}, runner.HAND_OVER), "
        f"({str(tmp_path / 'light')!r}, 0)):\n"
        "    runner.HAND_OVER = limit\n"
        f"    app(['study', {str(cfg)!r}, '--out', out, '--quiet'], standalone_mode=False)\n"
        "print('xarray' in sys.modules)\n")
    assert words[-1] == "False"
    for name in FIGURES.values():
        assert (tmp_path / "light" / name).read_bytes() == (tmp_path / "whole" / name).read_bytes()
    with xr.open_dataset(tmp_path / "light" / "study.nc") as a, \
            xr.open_dataset(tmp_path / "whole" / "study.nc") as b:
        xr.testing.assert_identical(a, b)
