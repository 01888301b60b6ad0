"""Benchmark: fuzzy studies end to end through the CLI (fresh output folders).

1. The reference study (examples/paper.toml: 6 levels x 7^2 grid), including figures and report,
   against issue 11's target of 1.5 s.
2. A 4-parameter study (k_phi, k_con, joint radius offset, backlash; 6 x 7^4 = 14,406 runs) with
   its wall time and peak memory (main process and largest child), each against the reference
   study's same process: the ratios show memory does not grow with the run count.

3. With --five, a 5-parameter study (the four and load.torque: 99,385 runs), the same figures.

    python bench/bench_study.py [--skip-large] [--five]
"""

import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PAPER = ROOT / "examples" / "paper.toml"

EXTRA = """
[fuzzy.parameters."model.tooth.joint_radius_offset"]
values = [-0.5, 0.0, 0.5]

[fuzzy.parameters."geometry.backlash"]
values = [0.05, 0.07, 0.09]
"""

FIFTH = """
[fuzzy.parameters."load.torque"]
values = [8e4, 1e5, 1.2e5]
"""


def run(cfg, out):
    t0 = time.perf_counter()
    p = subprocess.run([sys.executable, "-m", "fuzzygear.cli", "study", str(cfg), "--out",
                        str(out), "--quiet"], capture_output=True, text=True,
                       env={**os.environ, "FUZZYGEAR_REPORT_PEAK": "1"})
    wall = time.perf_counter() - t0
    if p.returncode != 0:
        raise SystemExit(p.stderr)
    main_kb, child_kb = map(int, p.stderr.rsplit("PEAK_KB", 1)[1].split()[:2])
    return wall, main_kb / 1024, child_kb / 1024, p.stdout


def main():
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        wall, mem, child, out = run(PAPER, tmp / "paper")
        print(f"reference study (6 x 7^2 grid, 241 distinct runs), end to end: {wall:.2f} s "
              f"({wall / 1.5:.2f} x the 1.5 s target); peak memory of the main process "
              f"{mem:.0f} MiB, of the largest child {child:.0f} MiB")
        if "--skip-large" in sys.argv:
            return
        large(tmp / "four", EXTRA, "4-parameter study (6 x 7^4 grid", 5.0, (mem, child))
        if "--five" in sys.argv:
            large(tmp / "five", EXTRA + FIFTH, "5-parameter study (6 x 7^5 grid", 40.0,
                  (mem, child))


def large(folder, extra, title, target, ref):
    """Run a larger study into ``folder`` and print its wall time and peak memory against the
    reference study's ``ref`` (main process, largest child), like against like."""
    cfg = folder.with_suffix(".toml")
    cfg.write_text(PAPER.read_text() + extra)
    wall, mem, child, out = run(cfg, folder)
    n = int(out.split(" distinct")[0].split()[-1])
    print(f"{title}, {n} distinct runs): {wall:.1f} s ({wall / target:.2f} x the {target:g} s "
          f"target), {n / wall:.0f} runs/s; peak memory main {mem:.0f} MiB "
          f"({mem / ref[0]:.2f} x the reference study's main), largest child {child:.0f} MiB "
          f"({child / ref[1]:.2f} x its largest child)")


if __name__ == "__main__":
    main()
