"""A one-page, self-contained HTML report of a fuzzy study (figures inlined)."""

import base64
import html
import time
from pathlib import Path

import numpy as np

from .atomic import write_text
from .config import build_model
from .fuzzy import PiecewiseLinearFuzzyNumber
from .plots import membership_at


def _img(path):
    data = base64.b64encode(Path(path).read_bytes()).decode()
    return f'<img src="data:image/png;base64,{data}" style="max-width:100%">'


def _table(header, rows):
    h = "".join(f"<th>{html.escape(str(x))}</th>" for x in header)
    body = "".join("<tr>" + "".join(f"<td>{html.escape(str(x))}</td>" for x in r) + "</tr>"
                   for r in rows)
    return f"<table><tr>{h}</tr>{body}</table>"


def _at(values, cycle_ratio, at):
    c = np.append(cycle_ratio, 1.0)
    return float(np.interp(at % 1.0, c, np.append(values, values[0])))


def _fem_section(res, c, fem, positions):
    """The FE reference against the fuzzy STE: its value at each report position (periodic
    interpolation of the FE curve), the fuzzy support and core, and the membership of the FE
    value in the fuzzy STE (0: outside the support)."""
    rows = []
    for at in positions:
        lo, up = membership_at(res, c, at)
        fe = _at(fem[1], fem[0], at)
        mu = float(PiecewiseLinearFuzzyNumber(res.mu, lo, up).membership(fe))
        rows.append([f"{at:g}", f"{fe:.4f}", f"[{lo[0]:.4f}, {up[0]:.4f}]",
                     f"[{lo[-1]:.4f}, {up[-1]:.4f}]", f"{mu:.3f}"])
    caveat = (" Some levels are incomplete (failed evaluations): their bounds are those of the "
              "runs that finished." if res.incomplete.any() else "")
    return ("<h2>FE reference</h2><p>The FE STE (black in Fig 5) against the fuzzy STE: the "
            f"membership of the FE value, 0 where it lies outside the support.{caveat}</p>"
            + _table(["cycle ratio", "FE STE (um)", "support (um)", "core (um)",
                      "membership of the FE value"], rows))


def write_report(outcome, cfg, path, config_text=""):
    res, c = outcome.result, outcome.cycle_ratio
    pair = build_model(cfg.case).pair
    nums = cfg.fuzzy_numbers()
    parts = [f"<h1>fuzzygear study report</h1><p>{time.strftime('%Y-%m-%d %H:%M')} &middot; "
             f"study fingerprint {cfg.fingerprint()} &middot; units mm, N, s, rad; STE in um</p>"]
    parts.append("<h2>Inputs</h2>")
    g = cfg.geometry
    parts.append(_table(["module (mm)", "teeth", "contact ratio", "torque (N mm)",
                         "positions / cycle"],
                        [[g.module, f"{pair.pinion.teeth}/{pair.gear.teeth}",
                          f"{pair.contact_ratio:.4f}", f"{cfg.load.torque:g}",
                          cfg.solver.positions]]))
    parts.append(_table(["fuzzy parameter (config path)", "shape", "support", "modal"],
                        [[p, cfg.fuzzy.parameters[p].shape,
                          f"[{n.support[0]:.5g}, {n.support[1]:.5g}]", f"{n.modal:.5g}"]
                         for p, n in nums.items()]))
    f = cfg.fuzzy
    parts.append(f"<p>Transformation method: scheme <b>{f.scheme}</b>, {f.levels} levels "
                 f"(mu = j/{f.levels}, j = 0..{f.levels}; the top level is the crisp modal "
                 f"point), {f.points} points per interval (grid).</p>")
    parts.append("<h2>Evaluations and timings</h2>")
    st = res.ok.sum()
    parts.append(_table(
        ["combinations", "distinct evaluations", "evaluated now", "reused from run log",
         "retried", "failed", "study wall time (s)", "model time, all runs (s)", "where"],
        [[res.plan.n_combinations, res.n_evaluations, outcome.evaluated_now, outcome.reused,
          outcome.retried, res.n_evaluations - st, f"{outcome.wall_s:.2f}",
          f"{outcome.model_wall_s:.2f}", outcome.where]]))
    if outcome.phases:
        parts.append(_table(["phase", "wall time (s)"],
                            [[k, f"{v:.2f}"] for k, v in outcome.phases.items()]))
    parts.append("<h2>Figures</h2>")
    for key, cap in (("runs", "STE of every run, grey by membership level (Fig 5)"),
                     ("fuzzy", "Membership function and fuzzy STE along the cycle (Fig 6)"),
                     ("influence_levels", "Influence ratios per level (Fig 7)"),
                     ("influence", "Final influence ratios (Fig 8)")):
        if key in outcome.files:
            parts.append(f"<h3>{cap}</h3>{_img(outcome.files[key])}")
    parts.append("<h2>Fuzzy STE at chosen positions (um)</h2>")
    for at in cfg.study.report_positions:
        lo, up = membership_at(res, c, at)
        parts.append(f"<h3>cycle ratio {at:g}</h3>")
        parts.append(_table(["mu", "lower", "upper"],
                            [[f"{m:.3f}", f"{a:.4f}", f"{b:.4f}"]
                             for m, a, b in zip(res.mu, lo, up, strict=True)]))
    if outcome.fem is not None:
        parts.append(_fem_section(res, c, outcome.fem, cfg.study.report_positions))
    parts.append("<h2>Influence</h2><p><b>paper</b>: Eqs 7-9 of the reference paper; their "
                 "derivatives carry the parameters' units, so the ratios depend on the units. "
                 "<b>Hanss</b>: degrees of influence, normalised by the parameters' interval "
                 "widths.</p>")
    inf = {m: res.influence(m) for m in ("paper", "hanss")}
    rows = []
    for at in [*cfg.study.report_positions, "mean"]:
        for m in ("paper", "hanss"):
            vals = [float(np.nanmean(inf[m].rho[n])) if at == "mean"
                    else _at(inf[m].rho[n], c, at) for n in res.names]
            rows.append([at, m, *(f"{v:.4f}" for v in vals)])
    parts.append(_table(["cycle ratio", "method", *res.names], rows))
    parts.append("<h2>Notes</h2>")
    if res.failures:
        parts.append(f"<p>{len(res.failures)} evaluations failed (each retried once); levels "
                     f"incomplete: {[float(m) for m in res.mu[res.incomplete]]}</p>")
        parts.append(_table(["parameters", "error"],
                            [[p, e] for p, e in res.failures[:20]]))
    else:
        parts.append("<p>Every evaluation succeeded.</p>")
    if config_text:
        parts.append(f"<h2>Config</h2><pre>{html.escape(config_text)}</pre>")
    style = ("body{font-family:sans-serif;max-width:1000px;margin:auto}table{border-collapse:"
             "collapse;margin:6px 0}td,th{border:1px solid #bbb;padding:2px 6px;font-size:13px}")
    write_text(path, f"<!doctype html><html><head><meta charset='utf-8'><title>fuzzygear "
                          f"study</title><style>{style}</style></head><body>{''.join(parts)}"
                          "</body></html>")
    return path
