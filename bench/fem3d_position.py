"""Benchmark: one 3D finite-element mesh position of the reference pair (gmsh + CalculiX, one
core): node count, gmsh and CalculiX wall time, peak memory and the STE, against the 2D FE
reference (validation/fem/ref.csv) at the same cycle ratio.

    python bench/fem3d_position.py HELIX_DEG LAYERS CONTACT ZONE FAR BODY [CYCLE_RATIO] [WIDTH]
    e.g. python bench/fem3d_position.py 0 4 0.2 1.0 4.0 8.0 0.25
WIDTH (mm, default the case's 20) narrows the face. ccx runs under a 1200 s limit.
"""

import csv
import resource
import sys
import time
from pathlib import Path

import numpy as np

from fuzzygear.case import build_model, fem_settings, load_case

ROOT = Path(__file__).resolve().parents[1]
CASE = ROOT / "validation" / "cases" / "ref.toml"
REF = ROOT / "validation" / "fem" / "ref.csv"


def main():
    from fuzzygear.fem.deck3d import solve_position3d
    from fuzzygear.fem.mesh3d import pair_mesh3d

    helix, layers = float(sys.argv[1]), int(sys.argv[2])
    contact, zone, far, body = (float(v) for v in sys.argv[3:7])
    c = float(sys.argv[7]) if len(sys.argv) > 7 else 0.25
    values = {"fem.contact_size": contact, "fem.zone_size": zone, "fem.far_size": far,
              "fem.body_size": body}
    if len(sys.argv) > 8:
        values["geometry.face_width"] = float(sys.argv[8])
    case = load_case(CASE).with_values(values)
    settings, material = fem_settings(case)
    model = build_model(case)
    t0 = time.perf_counter()
    mesh, pairs, ks, mesh2d = pair_mesh3d(model, c, settings.sizes, settings.bore_radius,
                                          np.radians(helix), layers)
    t_mesh = time.perf_counter() - t0
    print(f"helix {helix} deg, {layers} layers, sizes {contact}/{zone}/{far}/{body} mm, "
          f"c = {c}: 2D {mesh2d.n_nodes} nodes, 3D {mesh.n_nodes} nodes, "
          f"{mesh.n_elements} elements, pairs {ks}; mesh {t_mesh:.1f} s", flush=True)
    folder = Path(f"/tmp/fem3d_{helix:g}_{layers}_{contact:g}_{c:g}")
    r = solve_position3d(model, material, mesh, pairs, c, folder,
                         step_factors=settings.step_factors, penalty=settings.penalty)
    peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024
    ref = {round(float(row["cycle_ratio"]), 4): float(row["ste_um"])
           for row in csv.DictReader(REF.open())}
    two_d = ref.get(round(c, 4))
    vs = f", 2D FE {two_d:.4f} um ({100 * (r['ste_um'] / two_d - 1):+.2f} %)" if two_d else ""
    runs = ", ".join(f"{t:.1f}" for t in r["ccx_s"])
    print(f"ccx {r['rounds']} runs, {sum(r['ccx_s']):.1f} s ({runs} s), peak memory "
          f"{peak:.0f} MB; STE {r['ste_um']:.4f} um{vs}; "
          f"moments {[round(m) for m in r['moments']]} N mm at {r['betas']} rad")


if __name__ == "__main__":
    main()
