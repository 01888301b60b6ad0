"""openTorsion's natural frequencies of the reference pair with fuzzygear's mesh stiffness.

The mesh law of examples/paper.toml by the LTCA (three torques about the case's 100 N m), its
mean local stiffness at each torque along the line of action, referred to the driving gear
(k_t = k rb1^2) in an openTorsion ``ElasticGear`` pair
(``fuzzygear.analysis.rotor.opentorsion_pair``), and openTorsion's modal analysis of it: the
pair's first torsional natural frequency against the two-inertia closed form
f = sqrt(k_t (1 / J1 + R^2 / J2)) / (2 pi), R = rb2 / rb1. Run:

    python examples/opentorsion_mesh.py
"""

from pathlib import Path

import numpy as np

from fuzzygear.analysis.meshlaw import mesh_law
from fuzzygear.analysis.rotor import opentorsion_pair
from fuzzygear.case import load_case

case = load_case(Path(__file__).parent / "paper.toml")
torque = case.load.torque  # N mm on the driven gear
law = mesh_law(case, [0.5 * torque, torque, 1.5 * torque], positions=32)
print("torque (N m)  k mean (N/um)  k_t (N m/rad)  openTorsion (Hz)  closed form (Hz)")
for t in law.torque:
    pair = opentorsion_pair(case, law, t)
    (j1, j2), r = pair.inertias, pair.ratio
    closed = np.sqrt(pair.torsional_stiffness * (1 / j1 + r**2 / j2)) / (2 * np.pi)
    print(f"{t / 1e3:12.1f}  {pair.mesh_stiffness / 1e6:13.3f}  {pair.torsional_stiffness:13.6g}"
          f"  {pair.frequency:16.3f}  {closed:16.3f}")
pair = opentorsion_pair(case, law)
# each mode once: openTorsion lists its two conjugate eigenvalues; the first is the rigid turning
wn = np.sort(pair.assembly.modal_analysis()[0])[::2] / (2 * np.pi)
print(f"openTorsion's undamped frequencies at {torque / 1e3:g} N m (Hz): "
      + ", ".join(f"{f:.3f}" for f in wn))
print(f"gear inertias J1 = {pair.inertias[0]:.6g}, J2 = {pair.inertias[1]:.6g} kg m^2")
