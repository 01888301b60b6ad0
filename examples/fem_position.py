"""One finite-element position of the reference case (gmsh + CalculiX), next to MUBOCO-PR.

    python examples/fem_position.py [CYCLE_RATIO] [OUT_DIR]

A coarse mesh (contact 0.3 mm; about 2 % below the converged STE, 10-20 s) so that it runs
quickly: the `[fem]` defaults of paper.toml are the converged mesh. Prints the FE STE (um), each
tooth pair's contact force (N) and where it acts, and the MUBOCO-PR values at the same position.
Needs CalculiX (`ccx`, Debian package calculix-ccx) and gmsh (`pip install gmsh`).
"""

import sys
from pathlib import Path

from fuzzygear.case import build_model, fem_settings, load_case
from fuzzygear.fem.reference import solve_position
from fuzzygear.model import static_ste

HERE = Path(__file__).parent
COARSE = {"fem.contact_size": 0.3, "fem.zone_size": 1.5, "fem.far_size": 4.0,
          "fem.body_size": 8.0}


def main(c, out):
    case = load_case(HERE / "paper.toml").with_values(COARSE)
    model = build_model(case)
    settings, material = fem_settings(case)
    fe = solve_position(model, material, settings, c, out)  # reused if already in out
    pr = static_ste(model, cycle=[c])
    print(f"cycle ratio {c:g}: FE STE {fe['ste_um']:.4f} um ({fe['nodes']} nodes), "
          f"MUBOCO-PR {pr.ste_um[0]:.4f} um")
    mb = dict(zip(pr.teeth.tolist(), pr.force[0], strict=True))
    for k, f, at in zip(fe["pairs"], fe["pair_force_N"], fe["pair_point_mm"], strict=True):
        if f > 0:
            print(f"pair {k}: FE {f:.1f} N at ({at[0]:.3f}, {at[1]:.3f}) mm, "
                  f"MUBOCO-PR {mb.get(k, 0.0):.1f} N")


if __name__ == "__main__":
    c = float(sys.argv[1]) if len(sys.argv) > 1 else 0.4
    main(c, Path(sys.argv[2]) if len(sys.argv) > 2 else Path(f"out/fem_position_{c:g}"))
