"""Benchmark: how long a command takes to stop (issue 26), and what it leaves behind.

Each command runs in a session of its own; the script waits until it is busy, sends the
signal, and prints the seconds until the command has exited and until no process of its
group runs any more (workers, helpers, CalculiX):

* ``study`` (a grid of 6000-position runs, 2 workers): SIGINT to the group (Ctrl-C), SIGTERM
  to the PID, SIGKILL of the PID and its direct children (the workers are the fork server's);
* ``fem --jobs 2`` with a ``ccx`` that sleeps (a long CalculiX run): SIGINT to the PID (not
  from a terminal: 75 s before issue 26), SIGTERM, SIGKILL of the command and its workers.

    python bench/bench_signals.py
"""

import os
import signal
import sqlite3
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PAPER = ROOT / "examples" / "paper.toml"


def running_in(pgid):
    out = []
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                f = (d / "stat").read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(f[2]) == pgid and f[0] not in "ZX":
                out.append(int(d.name))
    return out


def wait(pred, timeout):
    end = time.time() + timeout
    while time.time() < end:
        if pred():
            return True
        time.sleep(0.02)
    return False


def stop(proc, how):
    """(seconds to exit, seconds until its group is empty, exit code) after ``how``."""
    t0 = time.perf_counter()
    if how == "SIGINT to the group":
        os.killpg(proc.pid, signal.SIGINT)
    elif how.startswith("SIGKILL"):
        kids = subprocess.run(["pgrep", "-P", str(proc.pid)], capture_output=True,
                              text=True).stdout.split()
        for pid in [proc.pid, *map(int, kids)]:
            os.kill(pid, signal.SIGKILL)
    else:
        os.kill(proc.pid, getattr(signal, how.split()[0]))
    proc.wait(timeout=300)
    exited = time.perf_counter() - t0
    wait(lambda: not running_in(proc.pid), 120)
    return exited, time.perf_counter() - t0, proc.returncode


def start(args, env=None):
    return subprocess.Popen([sys.executable, "-m", "fuzzygear.cli", *map(str, args)],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True, env=env)


def study(tmp):
    text = PAPER.read_text().replace("levels = 6 ", "levels = 3 ").replace(
        "points = 7\n", "points = 4\n").replace("positions = 64", "positions = 6000")
    cfg = tmp / "study.toml"
    cfg.write_text(text)
    for i, how in enumerate(("SIGINT to the group", "SIGTERM to the PID",
                             "SIGKILL of the PID and its children")):
        out = tmp / f"study{i}"
        proc = start(["study", cfg, "--out", out, "--workers", "2", "--quiet"])
        wait(lambda: _logged(out / "runlog.sqlite") >= 4, 300)  # noqa: B023
        exited, empty, code = stop(proc, how)
        print(f"  study, {how:>36}: exit {code} after {exited:.2f} s, nothing left after "
              f"{empty:.2f} s")


def _logged(db):
    try:
        con = sqlite3.connect(db)
        try:
            return con.execute("SELECT COUNT(*) FROM runs").fetchone()[0]
        finally:
            con.close()
    except sqlite3.Error:
        return 0


def fem(tmp):
    text = PAPER.read_text()
    for name, value in (("contact_size", 0.3), ("zone_size", 1.5)):
        text = text.replace(f"\n{name} = ", f"\n{name} = {value} #", 1)
    cfg = tmp / "fem.toml"
    cfg.write_text(text)
    pids = tmp / "ccx.pids"
    fake = tmp / "ccx"
    fake.write_text(f"#!/bin/sh\necho $$ >> {pids}\nexec sleep 300\n")
    fake.chmod(0o755)
    env = dict(os.environ, FUZZYGEAR_CCX=str(fake))
    for i, how in enumerate(("SIGINT to the PID", "SIGTERM to the PID",
                             "SIGKILL of the PID and its children")):
        pids.unlink(missing_ok=True)
        proc = start(["fem", cfg, "--out", tmp / f"fem{i}", "--positions", "2", "--jobs", "2"],
                     env)
        wait(lambda: pids.exists() and len(pids.read_text().split()) == 2, 300)
        exited, empty, code = stop(proc, how)
        print(f"  fem --jobs 2, {how:>29}: exit {code} after {exited:.2f} s, nothing left "
              f"(CalculiX included) after {empty:.2f} s")


def main():
    print(f"stopping a command ({os.cpu_count()} cores):")
    with tempfile.TemporaryDirectory() as tmp:
        study(Path(tmp))
        fem(Path(tmp))


if __name__ == "__main__":
    main()
