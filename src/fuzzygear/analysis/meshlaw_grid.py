"""The positions of the mesh law's table (``analysis.meshlaw``): the equally spaced ones and,
the same for every torque, where a torque's contacts change and where its STE is too curved
for the law's straight lines between positions. Units: cycle ratio (1), STE in um.
"""

from dataclasses import replace

import numpy as np

SPLIT = 16  # a cell where the contacts change is solved at 16ths of it
CURVE_TOL = 2e-4  # of the elastic deflection: a cell whose middle the line misses by more is cut
MIN_GAP = 1e-7  # of the cycle: positions closer than this to the one before are one


def tabulate(solves, runs, jbn):
    """Each torque's solve (``runs`` at the equally spaced positions) at the table's positions:
    those and two kinds of others, the same for every torque. Where a torque's contacts
    change inside a cell (a pair comes in or leaves, a contact reaches a tip corner: the
    STE has a kink there, its slope changing by up to 54 um a cycle on the reference pair),
    the kink, located within a sixteenth of the cell (``_changes``). Then every torque
    is solved at those and at the middle of every cell, and a middle is kept where the line
    between the cell's ends misses a torque's elastic deflection there by more than
    ``CURVE_TOL`` (the curve after a tip corner's contact; the miss falls as the square of
    the cell). The law, linear in c between positions, follows both (one cell across a kink
    erred by 1 % of the STE at 64 or 128 positions; that curve by 0.26 % at 64)."""
    c = runs[0].cycle_ratio
    extra = [_changes(solve, _signature(run), c) for solve, run in zip(solves, runs,
                                                                        strict=True)]
    g = np.unique(np.mod(np.concatenate([c, *extra]), 1.0))
    g = g[np.r_[True, np.diff(g) > MIN_GAP] | np.isin(g, c)]
    ends = np.r_[g, 1.0]
    both = np.sort(np.r_[g, 0.5 * (ends[1:] + ends[:-1])])  # g at even rows, middles odd
    runs = [solve(both) for solve in solves]
    kept = np.zeros(g.size, bool)
    for run in runs:
        e = np.where(run.ste_um < 0, run.ste_um + jbn, run.ste_um)  # the elastic deflection
        e0, mid, e1 = e[0::2], e[1::2], np.roll(e[0::2], -1)
        kept |= np.abs(mid - 0.5 * (e0 + e1)) > CURVE_TOL * np.abs(mid)
    rows = np.ones(both.size, bool)
    rows[1::2] = kept
    return [_rows(run, rows) for run in runs]


def _rows(s, rows):
    """The SteResult ``s`` at its positions ``rows`` (a mask)."""
    per_row = ("cycle_ratio", "te", "theta1", "theta2", "force", "back_force", "kind",
               "penetration", "iterations", "state")
    return replace(s, **{f: getattr(s, f)[rows] for f in per_row
                         if getattr(s, f) is not None})


def _changes(solve, k, c):
    """Where the contacts ``k`` (P, 3, ``_signature``) change between two neighbouring
    positions ``c`` (periodic): each such cell solved at 17 points 1/16 of it apart and one
    more beyond each end (one call of ``solve`` for all cells: a call costs as much as 100
    positions), and in the sixteenth where the contacts change, the kink: where the line
    through the two points before it meets the line through the two after it (the STE is
    smooth on either side; a line extrapolated over 1/1024 of the cycle misses it by
    2.5e-4 um on the reference pair). Both ends of that sixteenth where two changes are
    that close. Cycle ratios, up to 1."""
    cells = np.flatnonzero(np.any(k != np.roll(k, -1, axis=0), axis=1))
    if not cells.size:
        return np.empty(0)
    w = 1.0 / (SPLIT * c.size)
    sub = c[cells, None] + w * np.arange(-1, SPLIT + 2)  # (n, SPLIT + 3): the ends at 1, -2
    run = solve(sub.ravel())
    sig = _signature(run).reshape(*sub.shape, 3)
    te = run.ste_um.reshape(sub.shape)
    out = []
    for i in range(cells.size):
        same = np.all(sig[i] == sig[i, 1], axis=1)
        if same[1:].all():
            continue  # at the cell's end itself (c = 1, solved as 1 here and as 0 there)
        j = int(np.argmin(same[1:])) + 1  # the first point past the change
        a, b = sub[i, j - 1], sub[i, j]
        if not (same[j - 2] and np.all(sig[i, j + 1] == sig[i, j])):
            out += [a, b]  # another change next to it: the sixteenth's ends
            continue
        left = (te[i, j - 1] - te[i, j - 2]) / w
        right = (te[i, j + 1] - te[i, j]) / w
        at = (te[i, j] - te[i, j - 1] - right * w) / (left - right) if left != right else 0.5 * w
        out.append(a + min(max(at, 0.0), w))
    return np.array(out)


def _signature(s):
    """How many pairs touch at each position, how (the sum of their contacts' kinds) and how
    many on their back flanks, (P, 3): unlike ``_contacts`` the same for any window of
    pairs a solve takes."""
    on = s.force > 0
    return np.column_stack([on.sum(1), np.where(on, s.kind, 0).sum(1),
                            (s.back_force > 0).sum(1)])
