"""MUBOCO-PR against stored finite-element curves on a matrix of gear pairs (STE in um).

A validation folder holds ``validation.toml`` (the cases, their families, which case of each
family is the one identified on), ``cases/NAME.toml`` (the config that made each FE curve) and
``fem/NAME.csv`` (its ``fuzzygear fem`` result). The model side is recomputed here, at the FE's
cycle ratios, with a chosen parameter set:

* ``analytic``: stiffnesses from the geometry (``model.tooth.k_phi = "analytic"``,
  ``model.contact.k_con = "analytic"``) and body compliance from the hub radius: nothing
  calibrated;
* ``paper``: the reference paper's modal values (k_phi = 1.15e7 N mm/rad, k_con = 3.48e6 N/mm)
  and rigid bodies, what a new pair silently inherited before;
* ``identified``: k_phi identified on the family's ``identify`` case (from ``analytic``); the
  family's other cases get their own analytic k_phi times the same factor (identified over
  analytic), without re-identifying: a calibration of the formulation, not of one curve.
"""

import tomllib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..case import build_model, load_case, validate
from ..errors import InputError
from ..output.files import read_ste_csv
from .identify import identify, model_ste_um, with_values

PARAMETER_SETS = ("analytic", "paper", "identified")
PAPER_VALUES = {"k_phi": 1.15e7, "k_con": 3.48e6}  # paper Table 2, modal


@dataclass(frozen=True)
class CaseResult:
    """One case: FE and model mean and peak-to-peak STE over the FE's positions, um."""

    name: str
    family: str
    fem_mean: float
    fem_p2p: float
    model_mean: float
    model_p2p: float
    rms: float
    k_phi: float
    k_con: float

    @property
    def mean_error(self):
        """(model - FE) / FE of the mean."""
        return self.model_mean / self.fem_mean - 1.0

    @property
    def p2p_error(self):
        return self.model_p2p / self.fem_p2p - 1.0


def read_index(folder) -> dict:
    """{name: {"family": str, "identify": bool, "note": str}} of ``validation.toml``."""
    folder = Path(folder)
    path = folder / "validation.toml"
    try:
        cases = tomllib.loads(path.read_text())["cases"]
    except FileNotFoundError:
        raise InputError(str(path), "no such file: a validation folder needs validation.toml "
                                    "with a [cases] table") from None
    except (tomllib.TOMLDecodeError, KeyError) as exc:
        raise InputError(str(path), f"not a validation index ({exc})") from None
    return {n: {"family": c.get("family", n), "identify": bool(c.get("identify", False)),
                "note": c.get("note", "")} for n, c in cases.items()}


def analytic_case(case):
    """The case with stiffnesses from the geometry and body compliance on."""
    data = case.model_dump()
    data["model"]["tooth"]["k_phi"] = "analytic"
    data["model"]["contact"]["k_con"] = "analytic"
    data["model"]["body"]["compliance"] = True
    return validate(type(case), data)


def _model(case, parameters):
    if parameters == "paper":
        data = case.model_dump()
        data["model"]["body"]["compliance"] = False
        data["model"]["tooth"]["k_phi"] = PAPER_VALUES["k_phi"]
        data["model"]["contact"]["k_con"] = PAPER_VALUES["k_con"]
        return build_model(validate(type(case), data))
    return build_model(analytic_case(case))


def run_validation(folder, parameters="analytic") -> list[CaseResult]:
    """Every case of the validation folder with the parameter set ``parameters``."""
    if parameters not in PARAMETER_SETS:
        raise InputError("--parameters", f"must be one of {', '.join(PARAMETER_SETS)}")
    folder = Path(folder)
    index = read_index(folder)
    data = {}
    for name in index:
        case = load_case(folder / "cases" / f"{name}.toml")
        fem_path = folder / "fem" / f"{name}.csv"
        if not fem_path.is_file():
            raise InputError(str(fem_path), "no such FE curve: run `fuzzygear fem` on the case "
                                            "and copy its fem_ste.csv here")
        fe = read_ste_csv(fem_path)
        if fe.torques and fe.torques != {float(case.load.torque)}:
            raise InputError(str(fem_path), "computed at another torque than its case file's")
        data[name] = (case, fe, _model(case, parameters))
    if parameters == "identified":
        data = _carry_identified(index, data)
    out = []
    for name, (_case, fe, model) in data.items():
        s = model_ste_um(model, fe.cycle_ratio)
        out.append(CaseResult(
            name, index[name]["family"], float(np.mean(fe.ste_um)), float(np.ptp(fe.ste_um)),
            float(np.mean(s)), float(np.ptp(s)), float(np.sqrt(np.mean((s - fe.ste_um) ** 2))),
            model.tooth.k_phi, model.contact.k_con))
    return out


def _carry_identified(index, data):
    """k_phi identified on each family's ``identify`` case; every case of the family gets its
    analytic k_phi times the identified factor."""
    factor = {}
    for name, info in index.items():
        if info["identify"]:
            _case, fe, model = data[name]
            res = identify(model, fe.cycle_ratio, fe.ste_um, ("k_phi",))
            factor[info["family"]] = res.identified["model.tooth.k_phi"] / model.tooth.k_phi
    out = {}
    for name, (case, fe, model) in data.items():
        f = factor.get(index[name]["family"])
        if f is not None:
            model = with_values(model, {"model.tooth.k_phi": f * model.tooth.k_phi})
        out[name] = (case, fe, model)
    return out


def format_table(results) -> str:
    """Plain-text table of the results (um and %)."""
    head = (f"{'case':16s} {'family':10s} {'FE mean':>8s} {'FE p2p':>7s} {'model mean':>10s} "
            f"{'p2p':>6s} {'mean err':>8s} {'p2p err':>8s} {'RMS':>6s} {'k_phi':>9s}")
    lines = [head, "-" * len(head)]
    for r in results:
        lines.append(f"{r.name:16s} {r.family:10s} {r.fem_mean:8.3f} {r.fem_p2p:7.3f} "
                     f"{r.model_mean:10.3f} {r.model_p2p:6.3f} {100 * r.mean_error:+7.1f}% "
                     f"{100 * r.p2p_error:+7.1f}% {r.rms:6.3f} {r.k_phi:9.3e}")
    worst_m = max(abs(r.mean_error) for r in results)
    worst_p = max(abs(r.p2p_error) for r in results)
    lines.append(f"worst: mean {100 * worst_m:.1f} %, peak-to-peak {100 * worst_p:.1f} % "
                 "(STE in um over the FE's positions)")
    return "\n".join(lines)


def format_markdown(results, notes=None) -> str:
    """The table as Markdown (docs/guide/validation.md's), with each case's note from the index."""
    notes = notes or {}
    lines = ["| case | FE mean | FE p2p | model mean | model p2p | mean error | p2p error |",
             "| --- | --- | --- | --- | --- | --- | --- |"]
    for r in results:
        name = f"`{r.name}` ({notes[r.name]})" if notes.get(r.name) else f"`{r.name}`"
        lines.append(f"| {name} | {r.fem_mean:.3f} | {r.fem_p2p:.3f} | {r.model_mean:.3f} | "
                     f"{r.model_p2p:.3f} | {100 * r.mean_error:+.1f} % | "
                     f"{100 * r.p2p_error:+.1f} % |")
    return "\n".join(lines)

