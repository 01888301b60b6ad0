"""The Python API: the reference case's static transmission error and load sharing.

    python examples/ste_api.py [OUT_DIR]

Loads ``paper.toml`` (mm, N, s, rad), builds the MUBOCO-PR model, solves 64 quasi-static
positions over one mesh cycle, prints the STE summary (um) and writes two figures.
"""

import sys
from pathlib import Path

from fuzzygear.case import build_model, load_case
from fuzzygear.model import static_ste
from fuzzygear.output import figures

HERE = Path(__file__).parent


def main(out):
    out.mkdir(parents=True, exist_ok=True)
    case = load_case(HERE / "paper.toml")
    model = build_model(case)
    pair = model.pair
    print(f"contact ratio {pair.contact_ratio:.4f}, base pitch {pair.base_pitch:.3f} mm")
    res = static_ste(model, positions=64)
    s = res.summary()
    print(f"STE mean {s['mean']:.3f} um, peak-to-peak {s['peak_to_peak']:.3f} um "
          f"(min {s['min']:.3f}, max {s['max']:.3f})")
    # the k_phi of the paper's support: softer joints raise the whole curve
    soft = static_ste(build_model(case.with_values({"model.tooth.k_phi": 0.8e7})), positions=64)
    print(f"with k_phi = 0.8e7 N mm/rad: mean {soft.summary()['mean']:.3f} um")
    figures.save(figures.plot_ste(res), out / "ste.png")
    figures.save(figures.plot_load_sharing(res), out / "load_sharing.png")
    print(f"wrote {out / 'ste.png'} and {out / 'load_sharing.png'}")


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path("out/ste_api"))
