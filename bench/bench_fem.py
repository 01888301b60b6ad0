"""Benchmark: wall time of one finite-element position (gmsh + CalculiX, one core) at mesh
sizes given on the command line, and its STE; run several to see the convergence.

    python bench/bench_fem.py CONTACT ZONE FAR BODY [CYCLE_RATIO]
    e.g. python bench/bench_fem.py 0.04 0.5 4.0 8.0 0.4   (the [fem] defaults)
"""

import sys
import tempfile
import time
from pathlib import Path

from fuzzygear.case import build_model, fem_settings, load_case

PAPER = Path(__file__).resolve().parents[1] / "examples" / "paper.toml"


def main():
    contact, zone, far, body = (float(v) for v in sys.argv[1:5])
    c = float(sys.argv[5]) if len(sys.argv) > 5 else 0.4
    case = load_case(PAPER).with_values({"fem.contact_size": contact, "fem.zone_size": zone,
                                         "fem.far_size": far, "fem.body_size": body})
    settings, material = fem_settings(case)
    from fuzzygear.fem.reference import solve_position

    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        r = solve_position(build_model(case), material, settings, c, Path(tmp) / "p")
        wall = time.perf_counter() - t0
    print(f"sizes contact {contact} / zone {zone} / far {far} / body {body} mm: "
          f"{r['nodes']} nodes, "
          f"{wall:.1f} s per position (target 60 s: {wall / 60:.2f} of it), "
          f"STE {r['ste_um']:.4f} um at cycle ratio {c}")


if __name__ == "__main__":
    main()
