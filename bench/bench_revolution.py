"""Benchmark: long revolutions.

1. The STE of the reference pair over a full revolution (50 mesh cycles, 64 positions each)
   with deviations on every tooth, on one core (issue 12's target: 40 ms). Every tooth has its
   own pitch deviation (seeded draws within +-3 um on both gears), the gear a 10 um runout and
   both a 2 um tip relief. Prints the best time of ``static_ste`` over the revolution, its
   ratio to the target, and against the same revolution of perfect teeth and one mesh cycle.
2. ``fuzzygear ste`` end to end on a 37/41 hunting-tooth pair (module 3, 64 positions a mesh
   cycle) over 40, 160 and 640 mesh cycles and the whole hunting period
   (``solver.cycles = "revolution"``: 1517 cycles, 97,088 positions; issue 26's target: 10 s
   or less on two cores, memory linear in the positions): the command's wall time and peak
   memory (its own process and the figures' helper), then each output phase in-process
   (solve, ste.csv, spectrum, ste.png, ste_spectrum.png). Before issue 26 the command was
   quadratic in the positions: 2.6 s for 40 cycles, 11.8 s for 160, 153 s for 640, the
   revolution unfinished after 5 minutes (ste.csv alone 118 s for 640 cycles).

    python bench/bench_revolution.py            # both
    python bench/bench_revolution.py --hunting  # the second only
"""

import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

from fuzzygear.case import CaseConfig, build_model, load_case, validate  # noqa: E402
from fuzzygear.model import static_ste  # noqa: E402

PAPER = Path(__file__).resolve().parents[1] / "examples" / "paper.toml"
TARGET = 40e-3  # s per revolution
HUNTING_TARGET = 10.0  # s for the 37/41 revolution, end to end

HUNTING = """
[geometry]
module = 3.0
face_width = 20.0
fillet_radius = 0.75
backlash = 0.07
[geometry.pinion]
teeth = 37
[geometry.gear]
teeth = 41
[model.tooth]
k_phi = 1.15e7
[model.contact]
k_con = 3.48e6
[load]
torque = 1.0e5
[solver]
positions = 64
cycles = {cycles}
"""


def best_of(fn, repeats=7):
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def deviated(case):
    d = case.model_dump()
    d["geometry"]["tip_relief"] = 0.002
    for side in ("pinion", "gear"):
        d["geometry"][side]["pitch_deviation_random"] = 0.003
    d["geometry"]["gear"]["runout"] = 0.01
    return validate(CaseConfig, d)


def kernel_revolution():
    case = load_case(PAPER)
    model, perfect = build_model(deviated(case)), build_model(case)
    static_ste(model, 64, cycles=2)  # compile or load the kernel
    rev = best_of(lambda: static_ste(model, 64, cycles=50))
    flat = best_of(lambda: static_ste(perfect, 64, cycles=50))
    one = best_of(lambda: static_ste(perfect, 64), repeats=30)
    print(f"revolution with deviations (3200 positions): {rev * 1e3:.1f} ms "
          f"({rev / TARGET:.2f} x the {TARGET * 1e3:.0f} ms target)")
    print(f"the same revolution of perfect teeth: {flat * 1e3:.1f} ms ({rev / flat:.2f} x); "
          f"one mesh cycle: {one * 1e3:.2f} ms (x 50 = {50 * one * 1e3:.1f} ms)")


def command(config, out):
    """Wall time (s) and peak memory (MiB: the command's process, its largest child) of
    ``fuzzygear ste``."""
    env = dict(os.environ, FUZZYGEAR_REPORT_PEAK="1")
    t0 = time.perf_counter()
    p = subprocess.run([sys.executable, "-m", "fuzzygear.cli", "ste", str(config), "--out",
                        str(out)], capture_output=True, text=True, env=env)
    wall = time.perf_counter() - t0
    if p.returncode:
        sys.exit(f"fuzzygear ste failed (exit {p.returncode}): {p.stderr.strip()}")
    own, kids = next(line.split()[1:] for line in p.stderr.splitlines()
                     if line.startswith("PEAK_KB"))
    return wall, int(own) / 1024, int(kids) / 1024


def phases(config, out):
    """Seconds of each phase of the command, run here one after another."""
    from fuzzygear.model.spectrum import ste_spectrum
    from fuzzygear.output import figures
    from fuzzygear.output.files import write_ste_csv
    from fuzzygear.solve import solve_ste

    case = load_case(config)
    got, t = {}, time.perf_counter()

    def lap(name):
        nonlocal t
        got[name] = time.perf_counter() - t
        t = time.perf_counter()

    res = solve_ste(case)
    lap("solve")
    write_ste_csv(res, out / "ste.csv")
    lap("ste.csv")
    spectrum = ste_spectrum(res)
    lap("spectrum")
    figures.save(figures.plot_ste_rotation(res), out / "ste.png")
    lap("ste.png")
    figures.save(figures.plot_spectrum(spectrum), out / "ste_spectrum.png")
    lap("ste_spectrum.png")
    return res.cycle_ratio.size, got


def hunting():
    print("fuzzygear ste, 37/41 pair, 64 positions a mesh cycle "
          f"({os.cpu_count()} cores):")
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        phases(_config(tmp, 2), tmp)  # load the kernel and the figures' fonts once
        for cycles in (40, 160, 640, '"revolution"'):
            config = _config(tmp, cycles)
            wall, own, kid = command(config, tmp / "cli")
            n, ph = phases(config, tmp)
            name = "revolution (1517)" if cycles == '"revolution"' else f"{cycles} cycles"
            goal = (f" ({wall / HUNTING_TARGET:.2f} x the {HUNTING_TARGET:.0f} s target)"
                    if cycles == '"revolution"' else "")
            print(f"  {name:>18}, {n:6d} positions: {wall:5.2f} s wall{goal}, peak "
                  f"{own:.0f} MiB (+ helper {kid:.0f} MiB); in-process "
                  + ", ".join(f"{k} {v:.2f} s" for k, v in ph.items()))


def _config(folder, cycles):
    name = str(cycles).strip('"')
    path = folder / f"hunting_{name}.toml"
    path.write_text(HUNTING.format(cycles=cycles))
    return path


if __name__ == "__main__":
    if "--hunting" not in sys.argv:
        kernel_revolution()
    hunting()
