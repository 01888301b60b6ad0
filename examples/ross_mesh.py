"""ROSS's time response of the reference pair's geared rotors with fuzzygear's mesh stiffness.

The mesh law of examples/paper.toml by the LTCA (three torques about the case's 100 N m),
its local stiffness at 100 N m over the mesh period put into a ROSS ``MultiRotor`` of two
plain shafts (``fuzzygear.analysis.rotor.ross_multirotor``), and ROSS's Newmark time
response at 20 rad/s (mesh frequency 159 Hz, far below the mesh mode's 2.9 kHz) under the
case's torque ramped in over 4 ms, then held for one mesh period (6.3 ms). Run:

    python examples/ross_mesh.py [OUT_FOLDER]   # OUT_FOLDER: ross_mesh.png is drawn there

It prints the mesh deflection along the line of action that ROSS computes over that mesh
period and the mesh force it carries, k(theta) delta, against the case's F = T / rb2:
quasi-static, so equal within the dynamic part; the deflection follows 1 / k(theta).
"""

import sys
from pathlib import Path

import numpy as np

from fuzzygear.analysis.meshlaw import mesh_law
from fuzzygear.analysis.rotor import line_of_action, mesh_torques, ross_multirotor
from fuzzygear.case import load_case

HERE = Path(__file__).parent
SPEED = 20.0  # rad/s, the driving gear
RAMP, HOLD, DT = 0.004, 2 * np.pi / 50 / SPEED, 2e-5  # s: load ramp, one mesh period, step

case = load_case(HERE / "paper.toml")
torque = case.load.torque  # N mm on the driven gear
law = mesh_law(case, [0.5 * torque, torque, 1.5 * torque], positions=32)
rotor = ross_multirotor(case, law)
force = torque / law.base_radius  # N along the line of action

t = np.arange(0.0, RAMP + HOLD, DT)
s = np.clip(t / RAMP, 0.0, 1.0)
ramp = s * s * (3 - 2 * s)  # a cubic step: no jolt to set the undamped mesh mode ringing
F = np.outer(ramp, mesh_torques(rotor, force))
response = rotor.run_time_response(SPEED, F, t, method="newmark")

w = line_of_action(rotor)
delta = response.yout @ w  # m, ROSS's mesh deflection along the line of action
theta = SPEED * t
k = rotor.mesh.interpolate_stiffness(theta)  # N/m, the stiffness ROSS used at each step
held = t >= RAMP
d_um = 1e6 * delta[held]
carried = k[held] * delta[held] / force
print(f"ROSS MultiRotor: {rotor.ndof} dof, {t.size} Newmark steps of {DT:g} s at {SPEED:g} rad/s")
print(f"mesh stiffness over the period: {k.min() / 1e6:.2f} to {k.max() / 1e6:.2f} N/um")
print(f"mesh deflection held: mean {d_um.mean():.4f} um, peak-to-peak {np.ptp(d_um):.4f} um")
print(f"F / k(theta) held: mean {1e6 * np.mean(force / k[held]):.4f} um, peak-to-peak "
      f"{1e6 * np.ptp(force / k[held]):.4f} um")
print(f"mesh force k(theta) delta / F held: {carried.min():.4f} to {carried.max():.4f}")

if len(sys.argv) > 1:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 3.5))
    ax.plot(1e3 * t, 1e6 * delta, label="ROSS, Newmark")
    ax.plot(1e3 * t[held], 1e6 * force / k[held], "--", label="F / k(θ)")
    ax.set(xlabel="time (ms)", ylabel="mesh deflection (µm)")
    ax.legend()
    fig.tight_layout()
    fig.savefig(Path(sys.argv[1]) / "ross_mesh.png", dpi=120)
