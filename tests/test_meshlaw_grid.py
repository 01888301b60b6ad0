"""The mesh law's positions (``analysis.meshlaw_grid``) on the reference pair
(``validation/cases/ref.toml``, 10 torques from 20,000 to 200,000 N mm): the law at the case's
load against the LTCA's own solves between the table's positions, at the middle of every cell
and just either side of each change of the contacts (located here by bisection, not by the
table), within 0.1 % of the STE at 64 positions; the error falls as the positions double and
as the torques do."""

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
TORQUES = np.linspace(2e4, 2e5, 10)


@pytest.fixture(scope="module")
def ref():
    from fuzzygear.case import load_case, ltca_model
    from fuzzygear.ltca import ltca_ste

    case = load_case(ROOT / "validation" / "cases" / "ref.toml")
    model = replace(ltca_model(case), torque=case.load.torque)
    return case, lambda c: ltca_ste(model, cycle=np.asarray(c, float))


def _changes(solve):
    """The cycle ratios where the LTCA's contacts change at the case's load, by bisection to
    1e-9 from 256 positions (its own, not the table's)."""
    def sig(s):
        on = s.force > 0
        return np.column_stack([on.sum(1), np.where(on, s.kind, 0).sum(1)])

    c = np.arange(256) / 256
    k = sig(solve(c))
    cells = np.flatnonzero(np.any(k[:-1] != k[1:], axis=1))
    lo, hi = c[cells], c[cells + 1]
    while np.max(hi - lo) > 1e-9:
        mid = 0.5 * (lo + hi)
        same = np.all(sig(solve(mid)) == k[cells], axis=1)
        lo, hi = np.where(same, mid, lo), np.where(same, hi, mid)
    return 0.5 * (lo + hi)


def _error(case, solve, law, probes):
    """max |delta_law - STE_LTCA| / STE_LTCA (%) at the case's load at ``probes``."""
    d = law.deflection(probes, case.load.torque / law.base_radius)
    s = solve(probes).ste_um
    return float(np.max(100 * np.abs(d - s) / s))


def test_the_law_between_its_positions_is_the_ltca_within_0_1_percent(ref):
    from fuzzygear.analysis.meshlaw import mesh_law

    case, solve = ref
    change = _changes(solve)
    assert change.size >= 3  # pairs come in and leave, a tip corner's contact
    near = np.concatenate([change + e for e in (-1e-6, 1e-6, -1e-3, 1e-3)])
    err = {}
    for n in (32, 64, 128):
        law = mesh_law(case, TORQUES, n)
        g = np.r_[law.cycle_ratio, 1.0]
        quarters = (g[:-1, None] + np.diff(g)[:, None] * np.array([0.25, 0.5, 0.75])).ravel()
        err[n] = (_error(case, solve, law, quarters), _error(case, solve, law, near))
    # measured: 32 positions 0.23 %, 64 0.065 % (0.013 % by the changes), 128 0.017 %; on the
    # equally spaced grid alone 1.0 % at 64 and 128
    assert max(err[64]) < 0.1, err
    for a, b in ((32, 64), (64, 128)):  # the positions doubled: the error falls
        assert max(err[b]) < 0.6 * max(err[a]), err


def test_the_error_falls_with_the_torques(ref):
    """At 64 positions, 4 torques and 10 over the same range, at a load between their torques
    (1.1e5 N mm): the finer table is closer to the LTCA at the middles of its cells."""
    from fuzzygear.analysis.meshlaw import mesh_law

    case, _ = ref
    case = case.with_values({"load.torque": 1.1e5})
    from fuzzygear.case import ltca_model
    from fuzzygear.ltca import ltca_ste

    model = ltca_model(case)

    def solve(c):
        return ltca_ste(model, cycle=np.asarray(c, float))

    err = []
    for t in (np.linspace(2e4, 2e5, 4), TORQUES):
        law = mesh_law(case, t, 64)
        g = np.r_[law.cycle_ratio, 1.0]
        err.append(_error(case, solve, law, 0.5 * (g[1:] + g[:-1])))
    assert err[1] < 0.5 * err[0] and err[1] < 0.1, err
