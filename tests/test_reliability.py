"""What a kill loses, what two concurrent studies do, and outputs that are whole or absent."""

import os
import signal
import subprocess
import sys
import time

import pytest

from fuzzygear.output.atomic import atomic_path, write_text

from .conftest import PAPER

SLOW_FIGURES = """
import sys, time
import matplotlib.figure
def slow(self, fname, *a, **k):
    open(fname, "wb").write(b"\\x89PNG partial")
    time.sleep(60)
matplotlib.figure.Figure.savefig = slow
from fuzzygear.cli import main
sys.argv = ["fuzzygear"] + sys.argv[1:]
main()
"""


def study_file(tmp_path, positions=16):
    text = PAPER.read_text().replace("levels = 6 ", "levels = 2 ").replace(
        "points = 7\n", "points = 3\n").replace("positions = 64", f"positions = {positions}")
    path = tmp_path / "s.toml"
    path.write_text(text)
    return path


def start(*args, script=None):
    cmd = [sys.executable, "-c", script, *map(str, args)] if script else [
        sys.executable, "-m", "fuzzygear.cli", *map(str, args)]
    return subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def wait_for(pred, timeout=120):
    end = time.time() + timeout
    while time.time() < end:
        if pred():
            return True
        time.sleep(0.05)
    return False


def test_second_study_on_the_same_folder_is_refused_and_a_killed_lock_does_not_block(tmp_path):
    cfg, out = study_file(tmp_path, positions=2000), tmp_path / "out"
    first = start("study", cfg, "--out", out, "--workers", "1", "--quiet")
    lock = out / ".fuzzygear.lock"
    assert wait_for(lambda: lock.exists() and f"PID {first.pid}" in lock.read_text())
    second = subprocess.run([sys.executable, "-m", "fuzzygear.cli", "study", str(cfg), "--out",
                             str(out), "--quiet"], capture_output=True, text=True, timeout=120)
    assert second.returncode == 2
    assert second.stderr.strip().count("\n") == 0
    assert f"in use by another study (PID {first.pid}" in second.stderr
    os.kill(first.pid, signal.SIGKILL)  # the lock file stays, the lock does not
    first.wait()
    assert lock.exists()
    third = subprocess.run([sys.executable, "-m", "fuzzygear.cli", "study", str(cfg), "--out",
                            str(out), "--workers", "1", "--quiet"], capture_output=True,
                           text=True, timeout=600)
    assert third.returncode == 0, third.stderr


def test_kill_during_the_figures_leaves_no_partial_file(tmp_path):
    cfg, out = study_file(tmp_path), tmp_path / "out"
    proc = start("study", cfg, "--out", out, "--workers", "1", "--quiet", script=SLOW_FIGURES)
    assert wait_for(lambda: list(out.glob(".fig5_runs.png.*")))  # drawing the first figure
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    assert (out / "study.nc").stat().st_size > 1000  # written whole before the figures
    assert not (out / "fig5_runs.png").exists()
    rerun = subprocess.run([sys.executable, "-m", "fuzzygear.cli", "study", str(cfg), "--out",
                            str(out), "--workers", "1", "--quiet"], capture_output=True,
                           text=True, timeout=600)
    assert rerun.returncode == 0, rerun.stderr
    assert "0 run now" in rerun.stdout
    png = (out / "fig5_runs.png").read_bytes()
    assert png.startswith(b"\x89PNG\r\n\x1a\n") and len(png) > 1000


def test_atomic_write_keeps_the_old_file_on_failure_and_replaces_links(tmp_path):
    target = tmp_path / "report.html"
    target.write_text("old")
    with pytest.raises(RuntimeError), atomic_path(target) as tmp:
        tmp.write_text("half")
        raise RuntimeError("killed")
    assert target.read_text() == "old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["report.html"]  # no temporary left
    elsewhere = tmp_path / "precious.txt"
    elsewhere.write_text("keep me")
    link = tmp_path / "ste.csv"
    link.symlink_to(elsewhere)
    write_text(link, "new")
    assert elsewhere.read_text() == "keep me"
    assert not link.is_symlink() and link.read_text() == "new"
    mask = os.umask(0o022)
    os.umask(mask)
    assert link.stat().st_mode & 0o777 == 0o666 & ~mask  # not private like a temporary file


def test_run_log_behind_a_symlink_is_refused(tmp_path):
    cfg, out = study_file(tmp_path), tmp_path / "out"
    out.mkdir()
    (out / "runlog.sqlite").symlink_to(tmp_path / "elsewhere.sqlite")
    p = subprocess.run([sys.executable, "-m", "fuzzygear.cli", "study", str(cfg), "--out",
                        str(out), "--quiet"], capture_output=True, text=True, timeout=120)
    assert p.returncode == 2 and "symbolic link" in p.stderr
    assert not (tmp_path / "elsewhere.sqlite").exists()
