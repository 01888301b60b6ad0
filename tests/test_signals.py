"""Signals (issue 26): SIGTERM is taken as Ctrl-C is, in study, fem, sweep and harris: one line
with what is saved, exit 143 (Ctrl-C 130), the workers and CalculiX runs stopped within
seconds, nothing half-written, and the rerun resumes; a SIGINT sent to the command's PID
alone (not from a terminal) stops its CalculiX runs too. Nothing of a command outlives it,
even killed with SIGKILL along with its direct children.

Each command runs in a session of its own, so that its processes are its process group."""

import os
import shutil
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pytest

from .conftest import PAPER
from .test_reliability import wait_for
from .test_study import small_study

STOPPED_WITHIN = 10.0  # s: "a few seconds" on a loaded two-core machine


def start(tmp_path, *args, env=None):
    """The command, in a session of its own, its stderr in a file of ``tmp_path``."""
    err = open(tmp_path / f"stderr-{time.time_ns()}", "w+")
    proc = subprocess.Popen([sys.executable, "-m", "fuzzygear.cli", *map(str, args)],
                            stdout=subprocess.PIPE, stderr=err, text=True,
                            start_new_session=True, env=env)
    proc.err_file = err
    return proc


def stderr_of(proc):
    proc.err_file.seek(0)
    return proc.err_file.read()


def finish(proc, timeout=120):
    out, _ = proc.communicate(timeout=timeout)
    return out, stderr_of(proc)


def _stat(pid):
    """(state, process group) of ``pid``, or None once it is gone."""
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except OSError:
        return None
    return fields[0], int(fields[2])


def running(pid):
    """Whether ``pid`` runs (a zombie, dead but not yet reaped by its parent, does not)."""
    st = _stat(pid)
    return st is not None and st[0] not in "ZX"


def alive(pgid):
    """PIDs of the running processes of process group ``pgid``."""
    return [int(d.name) for d in Path("/proc").iterdir()
            if d.name.isdigit() and running(d.name) and (_stat(d.name) or (0, 0))[1] == pgid]


def children(pid):
    return [int(p) for p in subprocess.run(["pgrep", "-P", str(pid)], capture_output=True,
                                           text=True).stdout.split()]


def gone_within(pgid, seconds=STOPPED_WITHIN):
    return wait_for(lambda: not alive(pgid), seconds)


def one_line(err):
    return [ln for ln in err.splitlines()
            if not ln.startswith(("running", "evaluations:", "speeds", "11 speeds", "mesh"))]


def logged(db):
    try:
        with sqlite3.connect(db) as con:
            return con.execute("SELECT COUNT(*) FROM runs").fetchone()[0]
    except sqlite3.OperationalError:
        return 0


def test_sigterm_stops_a_study_in_one_line_and_it_resumes(tmp_path):
    cfg = small_study(tmp_path, levels=3, points=4, positions=6000)
    out = tmp_path / "out"
    proc = start(tmp_path, "study", cfg, "--out", out, "--workers", "2", "--quiet")
    assert wait_for(lambda: logged(out / "runlog.sqlite") >= 4)
    t0 = time.time()
    os.kill(proc.pid, signal.SIGTERM)  # the main process alone, as `timeout` and docker do
    _, err = finish(proc)
    assert proc.returncode == 143
    assert gone_within(proc.pid), alive(proc.pid)
    stop_s = time.time() - t0
    lines = one_line(err)
    assert len(lines) == 1 and lines[0].startswith("stopped by SIGTERM: "), err
    saved = int(lines[0].split()[3])
    with sqlite3.connect(out / "runlog.sqlite") as con:
        assert saved == con.execute("SELECT COUNT(*) FROM runs WHERE status='ok'").fetchone()[0]
    assert "the same command resumes" in lines[0] and stop_s < STOPPED_WITHIN
    again = subprocess.run([sys.executable, "-m", "fuzzygear.cli", "study", str(cfg), "--out",
                            str(out), "--workers", "1", "--quiet"], capture_output=True,
                           text=True, timeout=600)
    assert again.returncode == 0 and f"{saved} reused" in again.stdout, again.stderr


def test_sigkill_of_a_study_and_its_children_leaves_no_process(tmp_path):
    # the pool's workers are the fork server's children, not the study's: killed with the
    # study and the server, they used to wait for work for ever, with parent 1
    cfg = small_study(tmp_path, levels=3, points=4, positions=6000)
    out = tmp_path / "out"
    proc = start(tmp_path, "study", cfg, "--out", out, "--workers", "2", "--quiet")
    assert wait_for(lambda: logged(out / "runlog.sqlite") >= 4)
    group = alive(proc.pid)
    assert len(group) > len(children(proc.pid)) + 1  # grandchildren: the workers
    for pid in [proc.pid, *children(proc.pid)]:
        os.kill(pid, signal.SIGKILL)
    proc.wait()
    assert gone_within(proc.pid, 5.0), alive(proc.pid)


def fem_case(tmp_path):
    text = PAPER.read_text()
    for name, value in (("contact_size", 0.3), ("zone_size", 1.5), ("far_size", 4.0),
                        ("body_size", 8.0)):
        text = text.replace(f"\n{name} = ", f"\n{name} = {value} #", 1)
    cfg = tmp_path / "fem.toml"
    cfg.write_text(text)
    return cfg


def fake_ccx(tmp_path, real_at=None):
    """A ``ccx`` that records its PID and sleeps five minutes (a long CalculiX run), or runs
    the real one in the folder of the position ``real_at``."""
    pids = tmp_path / "ccx.pids"
    fake = tmp_path / "ccx"
    real = f'case "$PWD" in *{real_at}*) exec {shutil.which("ccx")} "$@";; esac\n' \
        if real_at else ""
    fake.write_text(f'#!/bin/sh\n{real}echo $$ >> {pids}\nexec sleep 300\n')
    fake.chmod(0o755)
    return dict(os.environ, FUZZYGEAR_CCX=str(fake)), pids


def sleeping(pids):
    return [int(p) for p in pids.read_text().split()] if pids.exists() else []


needs_fe = pytest.mark.skipif(shutil.which("ccx") is None or shutil.which("sh") is None,
                              reason="CalculiX ccx not installed")


@needs_fe
@pytest.mark.parametrize("sig, code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_a_signal_by_pid_stops_fem_s_calculix_runs_and_it_resumes(tmp_path, sig, code):
    pytest.importorskip("gmsh")
    env, pids = fake_ccx(tmp_path, real_at="pos_000")
    out = tmp_path / "fem"
    proc = start(tmp_path, "fem", fem_case(tmp_path), "--out", out, "--positions", "2", env=env)
    assert wait_for(lambda: sleeping(pids), 600), stderr_of(proc)  # position 1 is running
    done = (out / "pos_000_0.0000" / "result.json").stat().st_mtime_ns
    t0 = time.time()
    os.kill(proc.pid, sig)
    _, err = finish(proc)
    assert proc.returncode == code
    assert gone_within(proc.pid), alive(proc.pid)
    assert time.time() - t0 < STOPPED_WITHIN
    word = "interrupted" if sig == signal.SIGINT else "stopped by SIGTERM"
    assert one_line(err) == [f"{word} after 1 of 2 positions: 1 are saved under {out} "
                             "(pos_*/result.json); the same command resumes"]
    again = subprocess.run([sys.executable, "-m", "fuzzygear.cli", "fem",
                            str(fem_case(tmp_path)), "--out", str(out), "--positions", "2"],
                           capture_output=True, text=True, timeout=900)
    assert again.returncode == 0, again.stderr
    assert (out / "pos_000_0.0000" / "result.json").stat().st_mtime_ns == done  # reused


@needs_fe
@pytest.mark.parametrize("how", ["SIGTERM", "SIGKILL"])
def test_fem_s_workers_and_their_calculix_runs_end_with_it(tmp_path, how):
    pytest.importorskip("gmsh")
    env, pids = fake_ccx(tmp_path)
    proc = start(tmp_path, "fem", fem_case(tmp_path), "--out", tmp_path / "fem", "--positions", "2",
                 "--jobs", "2", env=env)
    assert wait_for(lambda: len(sleeping(pids)) == 2, 600), stderr_of(proc)
    if how == "SIGTERM":
        os.kill(proc.pid, signal.SIGTERM)
        _, err = finish(proc)
        assert proc.returncode == 143
        assert one_line(err)[0].startswith("stopped by SIGTERM after 0 of 2"), err
    else:  # the command and its workers: the CalculiX runs are their children
        for pid in [proc.pid, *children(proc.pid)]:
            os.kill(pid, signal.SIGKILL)
        proc.wait()
    assert gone_within(proc.pid), alive(proc.pid)
    assert not any(running(p) for p in sleeping(pids))


def test_sigterm_stops_a_sweep_s_workers_and_writes_nothing(tmp_path):
    out = tmp_path / "sweep"
    proc = start(tmp_path, "sweep", PAPER, "--out", out, "--workers", "2", "--quiet",
                 "--method", "settle")
    assert wait_for(lambda: "local process pool" in stderr_of(proc))
    time.sleep(1.0)  # the speeds are running
    os.kill(proc.pid, signal.SIGTERM)
    _, err = finish(proc)
    assert proc.returncode == 143
    assert gone_within(proc.pid), alive(proc.pid)
    lines = one_line(err)
    assert len(lines) == 1 and lines[0].startswith("stopped by SIGTERM after "), err
    assert "of 11 speeds: none is saved" in lines[0]
    assert not out.exists() or not list(out.iterdir())


def test_sigterm_stops_a_harris_map_in_one_line(tmp_path):
    cfg = tmp_path / "h.toml"
    cfg.write_text(PAPER.read_text().replace("positions = 64", "positions = 20000"))
    out = tmp_path / "harris"
    proc = start(tmp_path, "harris", cfg, "--torques", "1e4:1e5:200", "--relief", "0,0.005",
                 "--out", out)
    time.sleep(4.0)
    assert proc.poll() is None  # 400 points of 20,000 positions: a minute at least
    os.kill(proc.pid, signal.SIGTERM)
    _, err = finish(proc)
    assert proc.returncode == 143
    assert err.startswith("stopped by SIGTERM after ") and err.count("\n") == 1, err
    assert "of 400 torque and relief points: none is saved" in err
    assert not out.exists() or not list(out.iterdir())


@pytest.mark.parametrize("signal_exc,code,words", [("Terminated", 143, "stopped by SIGTERM"),
                                                  ("KeyboardInterrupt", 130, "interrupted")])
def test_a_signal_inside_a_compiled_call_is_a_stop_not_a_traceback(capsys, signal_exc, code,
                                                                   words):
    """SIGTERM (or Ctrl-C) whose handler ran inside a numba call reaches Python as numba's
    SystemError with the interrupt as its cause (a periodic sweep printed that traceback):
    the command stops in one line with the signal's code, the sweep saying how far it got;
    any other SystemError is raised as it was."""
    import typer

    from fuzzygear.commands.common import guard
    from fuzzygear.commands.sweep import _interruptible
    from fuzzygear.processes import Terminated

    def compiled_call():
        try:
            raise Terminated() if signal_exc == "Terminated" else KeyboardInterrupt()
        except KeyboardInterrupt as exc:
            raise SystemError("CPUDispatcher(cycle) returned a result with an exception "
                              "set") from exc

    class Bar:
        done, closed = 3, False

        def close(self):
            self.closed = True

    bar = Bar()

    def sweep():
        with _interruptible(bar, lambda: f"after {bar.done} steady states"):
            compiled_call()

    with pytest.raises(typer.Exit) as stop:
        guard(sweep)
    assert stop.value.exit_code == code and bar.closed
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [f"{words} after 3 steady states: none is saved (sweep.csv is written when "
                   "every speed is done); the same command runs them again"]

    def other():
        raise SystemError("a compiled call failed")

    with pytest.raises(SystemError, match="a compiled call failed"):
        guard(other)
