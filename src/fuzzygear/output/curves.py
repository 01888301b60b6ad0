"""Curves along the mesh cycle: their period and their values between positions (no plotting
library, so that the summary and the report need none)."""

import numpy as np


def period(cycle_ratio) -> float:
    """The span of a curve over whole mesh cycles (equally spaced positions from c = 0): 1 for
    one cycle, N for N cycles."""
    c = np.asarray(cycle_ratio, float)
    if c.size < 2 or c[0] != 0 or not np.allclose(np.diff(c), c[1] - c[0]):
        return 1.0  # a few positions of one cycle (an FE study's)
    return float(np.ceil(c[-1] + 0.5 * (c[1] - c[0]) - 1e-9))


def value_at(values, cycle_ratio, at):
    """``values`` (..., positions) at cycle ratio ``at``: linear between positions, periodic
    over the curve's cycles (``period``)."""
    end = period(cycle_ratio)
    c = np.append(cycle_ratio, end)
    v = np.asarray(values, float)
    rows = np.concatenate([v, v[..., :1]], axis=-1).reshape(-1, v.shape[-1] + 1)
    return np.array([np.interp(at % end, c, r) for r in rows]).reshape(v.shape[:-1])


def membership_at(res, cycle_ratio, at):
    """Lower and upper STE per level at cycle ratio ``at`` (linear between positions)."""
    return value_at(res.lower, cycle_ratio, at), value_at(res.upper, cycle_ratio, at)


def runs_by_level(res, max_runs=400):
    """The runs Fig 5 draws (``figures.plot_runs``): ``(levels, total)``, ``levels`` a list of
    (mu, curves (k, positions)) by the highest membership level each evaluated run belongs to,
    ``total`` the number of evaluated runs. A level with more than ``max_runs`` runs gives that
    many: every run that attains the level's lowest or highest value at some position, and an
    even spread of the others."""
    best = res.plan.highest_level()
    levels, total = [], 0
    for j, mu in enumerate(res.mu):
        rows = np.flatnonzero((best == j) & res.ok)
        total += rows.size
        if rows.size:
            levels.append((float(mu), res.outputs[_some_runs(res.outputs, rows, max_runs)]))
    return levels, total


def _some_runs(outputs, rows, n):
    if rows.size <= n:
        return rows
    y = outputs[rows]
    ends = np.union1d(np.argmin(y, axis=0), np.argmax(y, axis=0))
    spread = np.linspace(0, rows.size - 1, max(n - ends.size, 0)).astype(int)
    return rows[np.union1d(ends, spread)]


def extremes(x, y, columns=2000):
    """(x, y) of a long curve cut to at most ``2 * columns`` points: the lowest and the highest
    point of each of ``columns`` runs of equal length, in the order they come, so that drawn
    ``columns`` pixels wide it shows every peak (a plain thinning would drop them). A curve of
    up to ``2 * columns`` points is returned whole. For drawing only: never for a file."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    if y.size <= 2 * columns:
        return x, y
    width = -(-y.size // columns)  # points a run, the last run padded with its last point
    pad = columns * width - y.size
    runs = np.concatenate([y, np.full(pad, y[-1])]).reshape(columns, width)
    start = np.arange(columns) * width
    lo, hi = start + runs.argmin(axis=1), start + runs.argmax(axis=1)
    keep = np.minimum(np.sort(np.column_stack([lo, hi]), axis=1).ravel(), y.size - 1)
    return x[keep], y[keep]
