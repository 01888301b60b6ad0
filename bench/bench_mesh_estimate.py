"""Benchmark: the FE mesh's node count estimated before gmsh starts (``fem.estimate``) against
gmsh's count, and the time of each (issue 26).

The estimate's two constants were fitted to the reference pair's meshes of README's
convergence table and a few others; the meshes here include pairs and sizes it was not fitted
to (the 37/41 pair, the validation cases ref_hub45, hcr_z40 and m3_z30_shift). Then an absurd
size (``fem.body_size = 0.001``), which is refused in milliseconds:

    python bench/bench_mesh_estimate.py
"""

import time
from pathlib import Path

import numpy as np
from bench_revolution import HUNTING as HUNTING_STE

from fuzzygear.case import build_model, fem_settings, load_case
from fuzzygear.fem.estimate import estimate_nodes
from fuzzygear.fem.mesh import MeshSizes, gear_pair_mesh
from fuzzygear.fem.reference import position_layout

ROOT = Path(__file__).resolve().parents[1]
CASES = ROOT / "validation" / "cases"
# the hunting-tooth pair of bench_revolution, on hubs (the FE holds the gears there)
HUNTING = HUNTING_STE.format(cycles=1).replace("backlash = 0.07", "backlash = 0.07\n"
                                              "bore_radius = 20.0")
MESHES = [  # (case, (contact, contact radius, zone, zone radius, far, body), cycle ratio)
    (ROOT / "examples" / "paper.toml", (0.3, 0.25, 1.5, 12, 4, 8), 0.4),
    (ROOT / "examples" / "paper.toml", (0.04, 0.25, 0.5, 12, 4, 8), 0.4),
    (ROOT / "examples" / "paper.toml", (0.03, 0.25, 0.3, 12, 2, 4), 0.0),
    ("hunting", (0.04, 0.25, 0.5, 12, 4, 8), 0.0),
    (CASES / "ref_hub45.toml", (0.05, 0.25, 0.8, 10, 3, 6), 0.2),
    (CASES / "hcr_z40.toml", (0.1, 0.25, 1.0, 12, 4, 8), 0.7),
    (CASES / "m3_z30_shift.toml", (0.04, 0.3, 0.4, 8, 2.5, 5), 0.0),
]


def layout(path, c, tmp):
    if path == "hunting":
        path = tmp / "hunting.toml"
        path.write_text(HUNTING)
    case = load_case(path)
    model = build_model(case)
    settings, _ = fem_settings(case)
    return path, position_layout(model, c), settings


def main():
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        for path, sizes, c in MESHES:
            name, (bodies, pts, teeth, pitch, _), settings = layout(path, c, Path(tmp))
            bores = np.broadcast_to(np.asarray(settings.bore_radius, float), (2,))
            ms = MeshSizes(*sizes)
            t0 = time.perf_counter()
            est = estimate_nodes(bodies, pts, ms, bores, pitch)
            t1 = time.perf_counter()
            mesh = gear_pair_mesh(bodies, pts, ms, settings.bore_radius, pitch, teeth)
            t2 = time.perf_counter()
            print(f"{Path(name).stem:>14} {sizes} c = {c}: gmsh {mesh.n_nodes:7d} nodes in "
                  f"{t2 - t1:5.1f} s, estimate {est:9.0f} in {1e3 * (t1 - t0):4.0f} ms "
                  f"({100 * (est / mesh.n_nodes - 1):+.1f} %)")
        _, (bodies, pts, _, pitch, _), settings = layout(MESHES[0][0], 0.0, Path(tmp))
        t0 = time.perf_counter()
        est = estimate_nodes(bodies, pts, MeshSizes(body=0.001), (20.0, 20.0), pitch, 250_000)
        print(f"fem.body_size = 0.001: estimate {est:.3g} nodes in "
              f"{1e3 * (time.perf_counter() - t0):.0f} ms (refused above fem.max_nodes)")


if __name__ == "__main__":
    main()
