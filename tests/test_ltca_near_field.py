"""The near field's edge law (``ltca.nearfield.edge``) against the discretised half-plane
problem it stands for, solved here on its own: a rigid parabola h(s) = s^2 / (2 R) pressed on an
elastic half-plane of modulus E* by a load w per unit width, the pressure allowed only on
s <= x a (a the uncut Hertzian half-width), uniform on cells of width a / n and collocated at
their centres, the approach d the multiplier of the load balance (an active set).

Units: a = w = pi E* = 1, so R = 1/4 (a^2 = 4 w R / (pi E*)) and an approach is in w / (pi E*);
a line load P displaces the surface by -(2 P / (pi E*)) ln|s| + C, a cell of uniform pressure
by the closed integral of ln|y|, y ln|y| - y. The datum C is the same in the cut and uncut
solves at the same load, so their difference is the edge's extra approach.
"""

import numpy as np
import pytest

from fuzzygear.ltca.nearfield import edge, profile_term


def _log_integral(y):
    """y ln|y| - y, 0 at y = 0."""
    safe = np.where(y == 0.0, 1.0, np.abs(y))
    return np.where(y == 0.0, 0.0, y * np.log(safe) - y)


def half_plane_approach(x, cells_per_a, extra=None):
    """The approach of the cut problem (the pressure on s <= x, a = 1) on cells of 1 /
    ``cells_per_a``, at the profile's vertex for x >= 0 and at the edge, less the profile's
    height there, for x < 0 (a tip corner's gap is its distance from the other flank);
    ``extra(s)``: a separation added to the parabola (a flank modification)."""
    h = 1.0 / cells_per_a
    right = min(x, 1.5)  # from one half-width on the edge cuts nothing
    n = int(round((right - min(x, 0.0) + 1.6) / h))  # the zone reaches 1.16 a before the edge
    e = right - h * np.arange(n, -1, -1)
    s = 0.5 * (e[1:] + e[:-1])
    K = -2.0 * (_log_integral(s[:, None] - e[None, :-1]) - _log_integral(s[:, None] - e[None, 1:]))
    profile = 2.0 * s * s + (0.0 if extra is None else extra(s))  # s^2 / (2 R) + extra
    active = (s > min(x, 0.0) - 1.0) & (s < 1.0)
    for _ in range(100):
        idx = np.flatnonzero(active)
        m = idx.size
        A = np.zeros((m + 1, m + 1))
        A[:m, :m], A[:m, m], A[m, :m] = K[np.ix_(idx, idx)], -1.0, h
        sol = np.linalg.solve(A, np.append(-profile[idx], 1.0))
        p = np.zeros(n)
        p[idx] = sol[:m]
        d = sol[m]
        gap = profile - d + K @ p
        drop, add = active & (p < 0.0), ~active & (gap < -1e-12)
        if not (drop.any() or add.any()):
            assert s[p > 0].min() > e[0] + 0.05  # the zone is inside the cells
            return d - 2.0 * min(x, 0.0) ** 2
        active = (active & ~drop) | add
    raise AssertionError("the active set did not settle")


def test_the_uncut_solve_is_hertz():
    """The uncut solve's approach is Hertz's 2D one at this datum: at the centre
    (2 / (pi E*)) int p ln(1 / |t|) dt = (w / (pi E*)) (2 ln(2 / a) + 1), to O(h^2)."""
    exact = 2.0 * np.log(2.0) + 1.0
    assert half_plane_approach(5.0, 250) == pytest.approx(exact, abs=1e-5)


# x: the edge's distance from the zone's centre in half-widths; past the end of the path below 0
POINTS = (0.75, 0.5, 0.25, 0.0, -0.5, -1.0, -3.0)


@pytest.mark.parametrize("x", POINTS)
def test_the_edge_law_is_the_converged_half_plane_solve(x):
    """The extra approach d_cut - d_uncut at a / 250 and a / 500 converges at first order in
    the cell (the pressure is singular at the edge), its Richardson extrapolation is within
    0.002 % of the one from a / 500 and a / 1000 at the centre (x = 0, checked below), so
    0.05 % holds the law to the converged solve with room; the table the law replaces was 1.6 %
    (x = 0) to 2.8 % (x = -3) above it."""
    uncut = 2.0 * np.log(2.0) + 1.0
    coarse, fine = (half_plane_approach(x, n) - uncut for n in (250, 500))
    converged = 2.0 * fine - coarse
    assert 0 < coarse - fine < 0.005  # from above, by under 0.5 % of the uncut approach
    assert float(edge(x)) == pytest.approx(converged, rel=5e-4)


def test_the_extrapolation_is_converged_at_the_centre():
    """a / 250, a / 500, a / 1000 at x = 0: the differences halve (first order), and the
    Richardson values from the two pairs agree within 0.002 %: both are ln 3 = 1.0986."""
    uncut = 2.0 * np.log(2.0) + 1.0
    d = [half_plane_approach(0.0, n) - uncut for n in (250, 500, 1000)]
    assert (d[0] - d[1]) / (d[1] - d[2]) == pytest.approx(2.0, rel=0.03)
    r1, r2 = 2.0 * d[1] - d[0], 2.0 * d[2] - d[1]
    assert r1 == pytest.approx(r2, rel=2e-5)
    assert r2 == pytest.approx(np.log(3.0), rel=2e-5)
    assert float(edge(0.0)) == pytest.approx(np.log(3.0), rel=1e-12)


def test_the_law_ends_at_one_half_width_and_is_held_past_three():
    """Nothing from x = 1 on (the zone is whole), continuous there (the cut's effect goes as
    (1 - x)^2), growing as the edge passes the centre, held below x = -3."""
    assert float(edge(1.0)) == 0.0
    assert float(edge(5.0)) == 0.0
    assert 0.0 < float(edge(0.99)) < 2e-4
    xs = np.linspace(-3.0, 1.0, 81)
    assert np.all(np.diff(edge(xs)) < 0.0)
    assert float(edge(-10.0)) == float(edge(-3.0))


@pytest.mark.parametrize("name, extra, law", [
    ("kink", lambda s: 0.02 * np.maximum(s, 0.0), 0.02 / np.pi),  # a relief's start: k a / pi
    ("curvature", lambda s: 0.02 * s * s, 0.01),  # q x^2: Hertz's q a^2 / 2
])
def test_a_modification_across_the_zone_needs_the_profile_term(name, extra, law):
    """The approach a small modification of the separation adds, solved (a / 250, the uncut
    zone), is ``profile_term``'s mean of it under the flat punch's weight 1 / (pi sqrt(a^2 -
    x^2)) (the derivative of the pressure by the load), within 1.5 % at these sizes (the
    modification's second order); the Hertzian pressure's weight gave two thirds of the kink's
    and half the curvature's."""
    uncut = half_plane_approach(5.0, 250)
    solved = half_plane_approach(5.0, 250, extra) - uncut
    x = np.linspace(-1.5, 1.5, 241)
    term = float(profile_term(extra(x)[None, :], np.array([1.5]), np.array([1.0]))[0])
    assert term == pytest.approx(law, rel=2e-3)
    assert solved == pytest.approx(term, rel=0.015)


@pytest.mark.parametrize("x, slope", [(0.0, 2.0), (0.25, 1.6), (0.5, 0.8)])
def test_a_slope_across_a_cut_zone_moves_its_centre_from_the_edge(x, slope):
    """A profile's slope k across the zone, 2 s^2 + k s = 2 (s + k / 4)^2 - k^2 / 8, moves the
    zone's centre to s0 = -k / 4, the separation's least (``candidates._slope_closure``'s
    shift, k R): the edge's law is then that of its distance from s0, x - s0, less the closure
    k^2 / 8 (``statics`` reads the edges from the shifted centre). At x = 0, k = 2 (about a
    light pair at a 4 um relief's tip corner, whose zone's centre is 0.6 half-widths off it)
    the edge's distance from the line-of-action point would give ln 3 = 1.10 where the solve
    needs 0.27."""
    s0 = -slope / 4.0
    uncut = 2.0 * np.log(2.0) + 1.0
    coarse, fine = (half_plane_approach(x, n, lambda s: slope * s) - uncut + slope**2 / 8.0
                    for n in (250, 500))
    converged = 2.0 * fine - coarse
    assert converged == pytest.approx(float(edge(x - s0)), abs=2e-3)
    assert abs(converged - float(edge(x))) > 0.15  # the line-of-action point's edge: off


def test_the_solver_s_profile_term_is_profile_term():
    """``nearfield.Profile`` (the rows with a modification taken out once, for the contact
    solve) gives ``profile_term``'s values, to round-off where computed (its linear
    interpolation written as left + (right - left) t) and 0 outside the mask, also for
    half-widths stacked on a leading axis."""
    from fuzzygear.ltca.nearfield import Profile, profile_term

    rng = np.random.default_rng(3)
    dp = rng.normal(size=(5, 4, 41)) * 1e-3
    dp[1, 2] = 0.0  # a contact without modification
    span = rng.uniform(0.05, 0.2, size=(5, 4))
    a = rng.uniform(0.01, 0.3, size=(5, 4))
    where = rng.uniform(size=(5, 4)) > 0.4
    full = profile_term(dp, span, a)
    assert np.allclose(Profile(dp, span)(a), full, rtol=1e-12, atol=1e-18)
    masked = Profile(dp, span)(a, where)
    assert np.allclose(masked, np.where(where, full, 0.0), rtol=1e-12, atol=1e-18)
    assert np.all(masked[~where] == 0.0) and np.all(masked[1, 2] == 0.0)
    # half-widths asked at once on a leading axis (the solve's tangent): each as alone
    both = Profile(dp, span)(np.stack([a, 1.5 * a]), where)
    assert np.array_equal(both[0], masked)
    assert np.array_equal(both[1], Profile(dp, span)(1.5 * a, where))
