"""Benchmark: periodic steady states of the dynamics (issue 31), against the settling sweep in
the same run. Prints:

- one speed's steady state of the reference case (350 rad/s, the run-up's state), its
  Newton iterations, and one mesh cycle with and without the monodromy;
- ``fuzzygear sweep examples/paper.toml --speeds 50:400:8`` end to end through the CLI with
  ``--method periodic`` (every branch) and ``--method settle`` (each speed from the static
  state: the sweep before), and 64 speeds from 300 to 400 rad/s with both branches and the
  unstable one; one fuzzy sweep's run (its run-up and run-down at 16 speeds);
- the accuracy of each stable state at a few speeds: scipy's Radau at rtol 1e-8 integrating
  on from it for ``--cycles`` mesh cycles (default 10), its last cycle's DTE peak-to-peak,
  RMS and force factor against the shooting's, and the drift between its first and last
  cycle (0 for the steady state); with ``--pairs``, the same (and only that) on two other
  pairs, one with stiffnesses from its geometry and one with a tip relief, each with and
  without body compliance, at five speeds around each one's linear mesh resonance.

Run with nothing else on the machine:

    python bench/bench_periodic.py [--cycles N] [--skip-accuracy]
    python bench/bench_periodic.py --pairs [--cycles N] [--steps N]  # accuracy, two other pairs
"""

import subprocess
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
PAPER = ROOT / "examples" / "paper.toml"


def cli(*args):
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        p = subprocess.run([sys.executable, "-m", "fuzzygear.cli", "sweep", str(PAPER), *args,
                            "--out", tmp, "--quiet"], capture_output=True, text=True)
        wall = time.perf_counter() - t0
        if p.returncode != 0:
            raise SystemExit(p.stderr)
        rows = (Path(tmp) / "sweep.csv").read_text().count("\n") - 1
    return wall, rows, p.stdout


def steady_timing(model, s):
    from fuzzygear.model.periodic import CycleMap

    cm = CycleMap(model, s)
    cm.steady(350.0)  # loads the kernel
    t = []
    for _ in range(5):
        t0 = time.perf_counter()
        st = cm.steady(350.0)
        t.append(time.perf_counter() - t0)
    x = st.y0
    c1 = min(_timed(lambda: cm.run(x, 350.0)) for _ in range(5))
    c2 = min(_timed(lambda: cm.run(x, 350.0, monodromy=True)) for _ in range(5))
    print(f"one steady state at 350 rad/s: {1e3 * min(t):.1f} ms (median {1e3 * np.median(t):.1f}"
          f" ms; {st.iterations} Newton iterations; target 50 ms: {min(t) / 0.05:.2f} x), "
          f"DTE {st.dte_pp:.4f} um, largest multiplier {np.max(np.abs(st.multipliers)):.4f}")
    print(f"one mesh cycle of {cm.steps} steps: {1e3 * c1:.2f} ms, with the monodromy "
          f"{1e3 * c2:.2f} ms")


def fuzzy_run(model, s):
    """One run of a fuzzy sweep (``run_up_and_down``) at 16 speeds from 300 to 400 rad/s."""
    from fuzzygear.model.continuation import run_up_and_down

    w = np.linspace(300.0, 400.0, 16)
    t = [_timed(lambda: run_up_and_down(model, w, s)) for _ in range(3)]
    print(f"one fuzzy sweep's run (run-up and run-down, 16 speeds 300:400): {min(t):.2f} s "
          f"(median {np.median(t):.2f} s of 3)")


def _timed(f):
    t0 = time.perf_counter()
    f()
    return time.perf_counter() - t0


def _radau_cycle(model, s, cm, st, cycles):
    """Radau at rtol 1e-8 from ``st`` on for ``cycles`` mesh cycles: the last cycle's TE (um)
    and total normal contact force (N) at the shooting's times, and the TE's largest change
    from the first cycle's (um)."""
    from fuzzygear.model.dynamics import _hub_angles, generalised, integrate

    p, om = model.mesh_pair, st.speed
    rs = replace(s, speed=om, initial_speed=om, speed_ramp=(0.0, 0.0), torque_ramp=(0.0, 0.0),
                 method="Radau", rtol=1e-8)
    period = 2 * np.pi / p.pinion.teeth / om
    t = np.arange(cm.steps) / cm.steps * period
    y, first = st.y0, None
    for _ in range(cycles):
        sol, sys_, drv, _ = integrate(model, rs, period, p.pinion_angle_at_start, y,
                                      c_range=(0.0, 1.0))
        Y = sol.sol(t)
        te = (p.pinion.base_radius * drv.theta(t) + p.gear.base_radius * _hub_angles(sys_, Y))
        first = te if first is None else first
        y = cm.relabel(sol.y[:, -1])
    n, nk = sys_.n, sys_.nk
    Q, K, C = np.zeros(n), np.zeros((n, n)), np.zeros((n, n))
    F, kinds, dl = np.zeros(2 * nk), np.zeros(2 * nk), np.zeros(2 * nk)
    force = np.empty(t.size)
    for j in range(t.size):
        Q[:] = 0.0
        generalised(sys_, drv, np.ascontiguousarray(Y[:, j]), t[j], False, Q, K, C, F, kinds,
                    dl)
        force[j] = F.sum()
    return te * 1e3, force, np.max(np.abs(te - first)) * 1e3


def accuracy(model, s, speeds, cycles, steps=None):
    """Each stable state of the periodic sweep at ``speeds`` against Radau integrating on from
    it: DTE peak-to-peak, RMS and force factor; the worst difference, %."""
    from fuzzygear.model import resolution
    from fuzzygear.model.continuation import periodic_sweep
    from fuzzygear.model.damping import resolved
    from fuzzygear.model.periodic import STEPS, CycleMap

    steps = steps or STEPS
    res = periodic_sweep(model, speeds, s, steps)
    model = resolved(model, s)
    cm = CycleMap(model, s, steps)
    worst = 0.0
    for i in range(res.speeds.size):
        st, om = res.states[i], res.speeds[i]
        if not res.stable[i]:
            what = "unstable" if res.converged[i] else "no periodic state found"
            print(f"  {om:6.1f} rad/s branch {res.branch[i]}: {what}")
            continue
        t0 = time.perf_counter()
        # Radau sampled at the state's own steps (``resolution`` may have refined it)
        own = resolution.with_steps(cm, st.te.size - 1)
        te, force, drift = _radau_cycle(model, s, own, st, cycles)
        pp, rms = np.ptp(te), np.sqrt(np.mean((te - te.mean()) ** 2))
        ff = force.max() / st.static_force
        errs = pp / st.dte_pp - 1, rms / st.dte_rms - 1, ff / st.force_factor - 1
        worst = max(worst, *map(abs, errs))
        print(f"  {om:6.1f} rad/s branch {res.branch[i]} ({own.steps} steps): shooting DTE "
              f"{st.dte_pp:.4f} um, "
              f"RMS {st.dte_rms:.4f}, force factor {st.force_factor:.4f}; Radau {pp:.4f} "
              f"({100 * errs[0]:+.3f} %), {rms:.4f} ({100 * errs[1]:+.3f} %), {ff:.4f} "
              f"({100 * errs[2]:+.3f} %); drift {drift:.1e} um over {cycles} cycles "
              f"({time.perf_counter() - t0:.0f} s)")
    print(f"  worst DTE, RMS or force factor difference: {100 * worst:.3f} % (target 0.5 %)")
    return worst


# the issue's two other pairs: stiffnesses from the geometry (the 25/47 pair, its relief taken
# off) and a tip relief (the reference pair's twin with 6 um), each with and without the
# bodies' torsional compliance
PAIRS = (("z25_47_relief", {"geometry.tip_relief": 0.0}), ("ref_relief", {}))


def pairs(cycles, steps=None):
    from fuzzygear.case import build_model, dynamic_settings, load_case
    from fuzzygear.model.sweep import default_speeds

    for name, values in PAIRS:
        for compliance in (True, False):
            case = load_case(ROOT / "validation" / "cases" / f"{name}.toml").with_values(
                {**values, "model.body.compliance": compliance})
            model, s = build_model(case), dynamic_settings(case)
            speeds = default_speeds(model, s, count=5)
            print(f"{name} {values or ''} body compliance {compliance}: speeds "
                  f"{np.round(speeds, 1).tolist()} rad/s (around its linear mesh resonance)")
            accuracy(model, s, speeds, cycles, steps)


def main():
    from fuzzygear.case import build_model, dynamic_settings, load_case

    cycles = int(sys.argv[sys.argv.index("--cycles") + 1]) if "--cycles" in sys.argv else 10
    if "--pairs" in sys.argv:
        pairs(cycles, int(sys.argv[sys.argv.index("--steps") + 1]) if "--steps" in sys.argv
              else None)
        return
    case = load_case(PAPER)
    model, s = build_model(case), dynamic_settings(case)
    steady_timing(model, s)
    for args, target in ((("--speeds", "50:400:8"), 2.0), (("--speeds", "300:400:64"), 10.0)):
        wall, rows, out = cli(*args)
        folds = [ln for ln in out.splitlines() if ln.startswith("folds")]
        print(f"sweep {' '.join(args)} --method periodic: {wall:.2f} s ({wall / target:.2f} x "
              f"the {target:g} s target), {rows} steady states; {folds[0] if folds else ''}")
    fuzzy_run(model, s)
    wall, rows, _ = cli("--speeds", "50:400:8", "--method", "settle")
    print(f"sweep --speeds 50:400:8 --method settle (the sweep before): {wall:.2f} s, "
          f"{rows} speeds")
    if "--skip-accuracy" not in sys.argv:
        print(f"accuracy against Radau at 1e-8, {cycles} cycles on from each stable state:")
        accuracy(model, s, [200.0, 300.0, 350.0, 360.0, 400.0], cycles)


if __name__ == "__main__":
    main()
