"""What a fuzzy speed sweep writes (``study.sweep.FuzzySweep``): beside ``fuzzy_sweep.csv`` and
``fuzzy_sweep.nc`` (``branches``), ``fuzzy_sweep_scalars.csv`` (the jump speeds, the resonance
speed and the peak DTE as fuzzy numbers), ``fuzzy_sweep_influence.csv`` (each parameter's
influence on each pass's DTE, RMS and force factor at each speed, and on the scalars),
``fuzzy_sweep.png`` and ``report.html``. Speeds in rad/s, DTE in um.
"""

import csv
import html
import time

import numpy as np

from .atomic import atomic_open, write_text
from .branches import MEASURES, PASSES, SCALAR_UNITS, SCALARS, figure_fuzzy_sweep, write_fuzzy_sweep
from .report import _STYLE, _img, _table, _unit

SCALAR_COLUMNS = ["output", "unit", "mu", "lower", "upper", "within_low", "within_high"]
INFLUENCE_COLUMNS = ["output", "pass", "speed_rad_s", "method", "parameter", "rho", "status"]
METHOD_LABELS = {"paper_unit_free": "paper, unit-free", "hanss": "Hanss", "paper": "paper, raw"}
SCALAR_LABELS = {"jump_up_speed": "run-up's jump speed", "jump_down_speed":
                 "run-down's jump speed", "resonance_speed": "resonance speed",
                 "peak_dte_pp": "peak DTE peak-to-peak"}


def write_sweep_outputs(res, folder, cfg, outcome, z1, config_text=""):
    """Every file of a fuzzy sweep into ``folder``: the CSVs, the netCDF, the figure and the
    report (which inlines the figure); {key: path}."""
    from . import figures

    files = {"csv": write_fuzzy_sweep(res, folder),
             "scalars": write_scalars_csv(res, folder / "fuzzy_sweep_scalars.csv"),
             "influence": write_influence_csv(res, folder / "fuzzy_sweep_influence.csv"),
             "dataset": folder / "fuzzy_sweep.nc", "figure": folder / "fuzzy_sweep.png"}
    figures.save(figure_fuzzy_sweep(res, z1), files["figure"])
    files["report"] = write_sweep_report(res, cfg, outcome, folder / "report.html",
                                         files["figure"], config_text)
    return files


def within(res, i, lo, up):
    """The grid speeds (rad/s) that bound what scalar ``i``'s interval [lo, up] stands for:
    a jump speed is a bracket's midpoint, so the jumps of the level's runs lie between the
    lower end's first speed and the upper end's second; the resonance speed is a grid speed,
    and the peak of a one-peaked response lies between its neighbours. (NaN, NaN) for the
    peak DTE and where the interval is not computed."""
    w, name = res.speeds, SCALARS[i]
    if name == "peak_dte_pp" or not (np.isfinite(lo) and np.isfinite(up)):
        return np.nan, np.nan
    if name == "resonance_speed":
        k0, k1 = (int(np.argmin(np.abs(w - v))) for v in (lo, up))
        return w[max(k0 - 1, 0)], w[min(k1 + 1, w.size - 1)]
    mid = 0.5 * (w[:-1] + w[1:])
    k0, k1 = (int(np.argmin(np.abs(mid - v))) for v in (lo, up))
    return w[k0], w[k1 + 1]


def _cell(v, fmt=".8g"):
    return f"{v:{fmt}}" if np.isfinite(v) else ""


def write_scalars_csv(res, path):
    """``fuzzy_sweep_scalars.csv``: a row a scalar and membership level, its interval and the
    grid speeds it stands for (``within``); empty where not computed."""
    with atomic_open(path, "w", newline="") as fh:
        wr = csv.writer(fh)
        wr.writerow(SCALAR_COLUMNS)
        for i, name in enumerate(SCALARS):
            for j, mu in enumerate(res.mu):
                lo, up = res.scalar_lower[j, i], res.scalar_upper[j, i]
                wr.writerow([name, SCALAR_UNITS[name], f"{mu:.6g}", _cell(lo), _cell(up),
                             *(_cell(v) for v in within(res, i, lo, up))])
    return path


def write_influence_csv(res, path):
    """``fuzzy_sweep_influence.csv``: a row an output (each pass's measure at each speed, then
    the scalars), method and parameter; ``rho`` empty where ``status`` says it is undefined
    (no parameter moves the output) or not computed (a run gave the output as NaN)."""
    with atomic_open(path, "w", newline="") as fh:
        wr = csv.writer(fh)
        wr.writerow(INFLUENCE_COLUMNS)
        for method, sh in res.influence.items():
            for m, measure in enumerate(MEASURES):
                for p, name in enumerate(PASSES):
                    for k, w in enumerate(res.speeds):
                        for n in res.names:
                            wr.writerow([measure, name, f"{w:.8g}", method, n,
                                         _cell(sh.rho[n][p, m, k]), sh.status((p, m, k))])
        for method, sh in res.scalar_influence.items():
            for i, s in enumerate(SCALARS):
                for n in res.names:
                    wr.writerow([s, "", "", method, n, _cell(sh.rho[n][i]), sh.status(i)])
    return path


def _interval(lo, up, fmt=".4g", unit=""):
    if not (np.isfinite(lo) and np.isfinite(up)):
        return "not computed"
    return f"[{lo:{fmt}}, {up:{fmt}}]{unit}"


def _scalar_cell(res, i, j):
    lo, up = res.scalar_lower[j, i], res.scalar_upper[j, i]
    text = _interval(lo, up, ".5g")
    a, b = within(res, i, lo, up)
    return text + (f" (within {a:.5g} to {b:.5g})" if np.isfinite(a) else "")


def _rho(sh, index):
    v = next(iter(sh.rho.values()))[index]
    return None if np.isfinite(v) else sh.status(index)


def _share_row(res, sh, index, head):
    word = _rho(sh, index)
    return [*head, *(word or f"{sh.rho[n][index]:.3f}" for n in res.names)]


_DEFINITIONS = (
    "<p>Each run's scalars follow from its run-up's and run-down's DTE peak-to-peak at the "
    "sweep's speeds, and are retransformed over the same runs. Where the two passes are in two "
    "states (DTE more than 2 % apart), the run-up jumps at the top of that band and the "
    "run-down at its bottom: the jump speed is the midpoint of the two grid speeds between "
    "which the pass jumps (\"within\": the grid speeds the level's jumps lie between), never a "
    "number between them found otherwise. The resonance speed is the grid speed of the largest "
    "DTE of either pass, the peak DTE that DTE. <b>not computed</b>: a run of the level (or "
    "above) has no such number: no jump the grid resolves, a jump or peak at or beyond the "
    "range's end, or no stable state where it would lie.</p>")


def _scalars_section(res):
    rows = [[f"{mu:.3f}", *(_scalar_cell(res, i, j) for i in range(len(SCALARS)))]
            for j, mu in enumerate(res.mu)]
    heads = [f"{SCALAR_LABELS[s]} ({SCALAR_UNITS[s].replace('um', 'µm')})" for s in SCALARS]
    return _DEFINITIONS + _table(["mu", *heads], rows)


def _dte_section(res):
    rows = []
    for k, w in enumerate(res.speeds):
        cells = []
        for p in range(len(PASSES)):
            cells += [_interval(res.lower[0, p, 0, k], res.upper[0, p, 0, k]),
                      _interval(res.lower[-1, p, 0, k], res.upper[-1, p, 0, k])]
        rows.append([f"{w:.5g}", *cells])
    return ("<p>The DTE peak-to-peak (µm) of each pass: its support (mu = 0) and the crisp "
            "state (mu = 1); not computed where a run found no stable state.</p>"
            + _table(["speed (rad/s)", "run-up support", "run-up crisp", "run-down support",
                      "run-down crisp"], rows))


def _influence_section(res):
    scal = [_share_row(res, sh, i, [SCALAR_LABELS[s], METHOD_LABELS[method]])
            for i, s in enumerate(SCALARS) for method, sh in res.scalar_influence.items()]
    dte = [_share_row(res, sh, (p, 0, k), [f"{w:.5g}", name, METHOD_LABELS[method]])
           for k, w in enumerate(res.speeds) for p, name in enumerate(PASSES)
           for method, sh in res.influence.items()]
    return ("<p>Each fuzzy parameter's share of the output's uncertainty, summing to 1 over "
            "the parameters (the static study's measures: <b>Hanss</b>'s degrees of "
            "influence, the reference paper's Eqs 7-9 per interval width (<b>unit-free</b>) "
            "and as published (<b>raw</b>: its derivatives carry the parameters' units). "
            "<b>undefined</b>: no parameter moves the output; <b>not computed</b>: a run could "
            "not compute the output. Every pass, measure and speed: "
            f"fuzzy_sweep_influence.csv.</p>{_mixed(res)}"
            + _table(["scalar", "measure", *res.names], scal)
            + "<p>On the DTE peak-to-peak at each speed:</p>"
            + _table(["speed (rad/s)", "pass", "measure", *res.names], dte))


def _mixed(res):
    """The static report's warning where the raw paper measure compares unlike units."""
    units = sorted({_unit(n) for n in res.names})
    if len(units) < 2 or "paper" not in res.influence:
        return ""
    return (f"<p><b>The raw paper measure here compares parameters of different units "
            f"({html.escape(', '.join(units))}): its ratios change with the units chosen; "
            "read the unit-free one.</b></p>")


def _inputs(res, cfg):
    f = cfg.fuzzy
    params = _table(["fuzzy parameter (config path)", "unit", "support", "modal"],
                    [[p, _unit(p), f"[{n.support[0]:.5g}, {n.support[1]:.5g}]",
                      f"{n.modal:.5g}"] for p, n in cfg.fuzzy_numbers().items()])
    return (params + f"<p>Transformation method: scheme <b>{html.escape(f.scheme)}</b>, "
            f"{f.levels} levels; {res.speeds.size} speeds from {res.speeds[0]:.5g} to "
            f"{res.speeds[-1]:.5g} rad/s, {res.steps} steps a mesh cycle; each run a run-up "
            "and a run-down of periodic steady states.</p>")


def _runs(outcome):
    r = outcome.result
    out = _table(["distinct evaluations", "evaluated now", "reused from run log", "retried",
                  "failed", "wall time (s)", "where"],
                 [[r.n_evaluations, outcome.evaluated_now, outcome.reused, outcome.retried,
                   int((~r.ok).sum()), f"{outcome.wall_s:.3g}", outcome.where]])
    if r.failures:
        out += _table(["parameters", "error"], [[p, e] for p, e in r.failures[:20]])
    return out


_SECTIONS = (("inputs", "Inputs"), ("scalars", "Jumps, resonance and peak as fuzzy numbers"),
             ("dte", "Fuzzy DTE at each speed"), ("influence", "Influence"),
             ("figure", "Figure"), ("runs", "Evaluations"), ("config", "Config"))


def write_sweep_report(res, cfg, outcome, path, figure, config_text=""):
    """``report.html`` of a fuzzy sweep: inputs, the scalars' intervals at each level, the DTE
    at each speed, the influence tables, the bands' figure (inlined), the evaluations."""
    sections = {"inputs": _inputs(res, cfg), "scalars": _scalars_section(res),
                "dte": _dte_section(res), "influence": _influence_section(res),
                "figure": f"<figure>{_img(figure)}<figcaption>The fuzzy DTE peak-to-peak "
                          "against the mesh frequency: each level's band, the run-up's "
                          "(blue) and the run-down's (red)</figcaption></figure>",
                "runs": _runs(outcome),
                "config": f"<pre>{html.escape(config_text)}</pre>" if config_text else ""}
    shown = [(k, t) for k, t in _SECTIONS if sections[k]]
    contents = "<ul>" + "".join(f"<li><a href='#{k}'>{t}</a></li>" for k, t in shown) + "</ul>"
    body = "".join(f"<h2 id='{k}'>{t}</h2>{sections[k]}" for k, t in shown)
    write_text(path, "<!doctype html><html><head><meta charset='utf-8'><title>fuzzygear fuzzy "
                     f"sweep</title><style>{_STYLE}</style></head><body><h1>fuzzygear fuzzy "
                     f"sweep report</h1><p>{time.strftime('%Y-%m-%d %H:%M')} &middot; run log "
                     f"fingerprint {res.fingerprint} &middot; units mm, N, s, rad; speeds "
                     f"rad/s, DTE µm</p>{contents}{body}</body></html>")
    return path
