"""Flank modifications and tolerances on the reference pair (mm, N, s, rad; STE in um).

    python examples/flank_modifications.py [OUT_DIR]

1. Tip relief: the peak-to-peak STE with and without a relief on both gears of the
   single-pair deflection at the design torque, and the Harris map around that torque.
2. A full revolution (the hunting period, 50 mesh cycles) with ISO 1328-1 class 6 deviations
   at their tolerances: single pitch deviations within f_pT whose cumulative stays within
   F_pT, a profile slope deviation of f_HalphaT on the pinion, the gear's runout at F_rT / 2;
   the STE and its spectrum.
"""

import sys
from pathlib import Path

import numpy as np

from fuzzygear.analysis.harris import harris_map, plot_harris
from fuzzygear.case import build_model, load_case
from fuzzygear.geometry.tolerance import iso1328_tolerances, pitch_deviations_within
from fuzzygear.model import static_ste
from fuzzygear.model.spectrum import ste_spectrum
from fuzzygear.output import figures

HERE = Path(__file__).parent


def relief(case, out):
    base = static_ste(build_model(case))
    single = 1e-3 * base.ste_um.max()  # mm: the unrelieved single-pair deflection
    both = {"geometry.pinion.tip_relief": single, "geometry.gear.tip_relief": single}
    relieved = static_ste(build_model(case.with_values(both)))
    pp0, pp1 = np.ptp(base.ste_um), np.ptp(relieved.ste_um)
    print(f"tip relief {1e3 * single:.2f} um on both gears: peak-to-peak STE {pp0:.3f} -> "
          f"{pp1:.3f} um ({pp0 / pp1:.1f} x lower)")
    torque = case.load.torque
    hm = harris_map(case, torque * np.linspace(0.4, 1.6, 25), [0.0, 0.5 * single, single])
    print(f"Harris map: with {1e3 * single:.2f} um the smallest peak-to-peak is at "
          f"{hm.best_torque(2) / torque:.2f} x the design torque")
    figures.save(plot_harris(hm), out / "harris.png")


def tolerances(case, out):
    pair = build_model(case).pair
    tol = {side: iso1328_tolerances(6, case.geometry.module, getattr(pair, side).teeth)
           for side in ("pinion", "gear")}
    values = {"geometry.pinion.profile_slope_deviation": 1e-3 * tol["pinion"]["f_HalphaT"],
              "geometry.gear.runout": 0.5e-3 * tol["gear"]["F_rT"]}
    d = case.with_values(values).model_dump()
    for seed, side in enumerate(("pinion", "gear")):
        d["geometry"][side]["pitch_deviations"] = pitch_deviations_within(
            6, case.geometry.module, getattr(pair, side).teeth, seed)
    res = static_ste(build_model(type(case).model_validate(d)), 64, cycles=50)
    sp = ste_spectrum(res)
    z1 = pair.pinion.teeth
    print(f"class 6 ({', '.join(f'{k} {v:g} um' for k, v in tol['pinion'].items())}): STE "
          f"over a revolution {res.ste_um.min():.3f} to {res.ste_um.max():.3f} um; once per "
          f"revolution {sp.at(1.0):.3f} um (the runout: {1e3 * values['geometry.gear.runout']:.3f}"
          f" um), mesh order {sp.at(z1):.3f} um, 2 x mesh {sp.at(2 * z1):.3f} um")
    figures.save(figures.plot_ste_rotation(res), out / "revolution_ste.png")
    figures.save(figures.plot_spectrum(sp), out / "revolution_spectrum.png")


def main(out):
    out.mkdir(parents=True, exist_ok=True)
    case = load_case(HERE / "paper.toml")
    relief(case, out)
    tolerances(case, out)
    print(f"wrote {out / 'harris.png'}, {out / 'revolution_ste.png'} and "
          f"{out / 'revolution_spectrum.png'}")


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path("out/flank"))
