"""``fuzzygear compare``: MUBOCO-PR against a ``fuzzygear fem`` curve: the differences
(compare.json) and the figure (compare.png).
"""

from pathlib import Path
from typing import Annotated

import typer

from .common import console, guard, read_fem


def compare(
    config: Annotated[Path, typer.Argument(help="case TOML file")],
    fem_dir: Annotated[Path, typer.Option("--fem", help="folder of a `fuzzygear fem` run")],
):
    """MUBOCO-PR against the FE reference: plot and mean, peak-to-peak, RMS differences."""
    guard(_compare, config, fem_dir)


def _compare(config, fem_dir):
    import json

    from ..analysis.identify import differences, share_differences
    from ..case import build_model, load_case
    from ..model import static_ste
    from ..output import figures
    from ..output.atomic import write_text

    case = load_case(config)
    fe = read_fem(fem_dir, case.load.torque)
    c, fem_um, fem_shares = fe.cycle_ratio, fe.ste_um, fe.shares
    res = static_ste(build_model(case), cycle=c)
    mod_shares = {int(k): res.load_sharing[:, i] for i, k in enumerate(res.teeth)}
    d = differences(res.ste_um, fem_um)
    # a fem_ste.csv without pair forces (written by hand, or by an older version) has no shares
    d["load_share_rms"] = share_differences(mod_shares, fem_shares) if fem_shares else None
    figures.save(figures.figure_compare(c, res.ste_um, fem_um, mod_shares, fem_shares),
                 Path(fem_dir) / "compare.png")
    write_text(Path(fem_dir) / "compare.json", json.dumps(d, indent=1))
    shares = (f"load share RMS {d['load_share_rms']:.4f}" if fem_shares
              else "no FE load shares in the file")
    console.print(f"MUBOCO-PR - FEM: mean {d['mean']:+.4f} µm, peak-to-peak "
                  f"{d['peak_to_peak']:+.4f} µm, RMS {d['rms']:.4f} µm; {shares}")
    console.print(f"wrote {Path(fem_dir) / 'compare.png'} and {Path(fem_dir) / 'compare.json'}")
