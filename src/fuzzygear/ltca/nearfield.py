"""The near field of a line contact: the compliance its own Hertzian zone adds to the
influence coefficients, which hold a load spread over a patch (mm, N, MPa).

The coefficients are the mean normal displacement under an elliptical patch of
half-width a0 (``LtcaSettings.patch``), where the contact is one of its Hertzian half-width a.
On a half-plane of plane-strain modulus E' = E / (1 - nu^2), an elliptical pressure of
resultant w per unit face width displaces the surface at its centre by 2 w / (pi E') ln(a0 / a)
more under a half-width a than under a0, and its centre by w / (2 pi E') more than its mean
(Johnson, Contact Mechanics, 1985, sections 2.8 and 5.6; the surface inside a Hertzian contact is
the parabola d - x^2 / (2 R), its mean d - a^2 / (8 R)). With
a = sqrt(8 w R (1 - nu^2) / (pi E)) for two bodies of one material and R the relative radius of
curvature (a flank's is its roll length), each flank side of a contact adds the secant compliance
(1 - nu^2) / (pi E b) (2 ln(a0 / a) + 1/2). Near a tip corner the contact's zone is cut by the
tooth's edge: with the pressure confined to one side of it, the same load needs a larger
approach (``edge``; ln 3 = 1.099 w / (pi E*) with the edge at the contact's centre, which is
how a contact passes from the flank to the corner: a tip-corner contact takes that law with its
tip's roll length). With the coefficients read up to the corner on patches that wrap round it
(``influence.flank_rolls``), the reference pair's positions where a pair touches at a tip are
0.4-0.5 % below the stored FE curves, whose flank splines fall up to 0.12 um inside the involute
within 0.2 mm of a tip; ``ref_relief4``'s, against the FE with four times the flank points,
within 0.04 % (docs/guide/ltca.md).
"""

import numpy as np

_LN2 = np.log(2.0)


def edge(x):
    """The extra approach of a half-plane line contact whose zone is cut by an edge at ``x``
    Hertzian half-widths from its centre, in units of w / (pi E*) (1/E* = 2 (1 - nu^2) / E:
    the pair's): ln 3 = 1.0986 with the edge at the centre, none from one half-width on; for
    x < 0 (the edge before the centre: a tip corner carrying the contact past the end of the
    path) the approach at the edge, the profile's height there taken off (a corner's gap is its
    distance from the other flank, ``candidates``), growing as the corner runs further off,
    held beyond x = -3 (the zone is then narrower than a / 3 at a corner: a wedge's contact,
    not a half-plane's; the law continued to ref_t150's corners at x = -29 and -64 moves its
    peak-to-peak from +0.8 % to +1.6 % of the FE's).

    Closed form: with the pressure on [-c, x a], free (zero) at -c and singular at the edge,
    the half-plane's singular integral equation gives p = (2 / pi) sqrt((1 + t) / (1 - t))
    (c - l t) over t in [-1, 1] (units a = w = pi E* = 1, l = (x + c) / 2), its resultant
    l (2 c - l) = 1, so c = (2 sqrt(x^2 + 3) - x) / 3, and the displacement at -c the approach
    -2 ln l - 4 l (c (1 - ln 2) - l (3/4 - ln2 / 2)) + 2 c^2, less the uncut 2 ln 2 + 1
    (Johnson, Contact Mechanics, 1985, sections 2.8 and 5.6). ``tests/test_ltca_near_field.py``
    solves the discretised problem at a / 250 to a / 1000 and extrapolates it to this within
    0.01 %."""
    x = np.clip(np.asarray(x, float), -3.0, 1.0)
    c = (2.0 * np.sqrt(x * x + 3.0) - x) / 3.0
    ell = 0.5 * (x + c)
    approach = (-2.0 * np.log(ell) - 4.0 * ell * (c * (1.0 - _LN2) - ell * (0.75 - 0.5 * _LN2))
                + 2.0 * c * c - 2.0 * np.minimum(x, 0.0) ** 2)
    return np.maximum(approach - (2.0 * _LN2 + 1.0), 0.0)


def half_width(force, roll1, roll2, E, nu, b):
    """The Hertzian half-width a = sqrt(8 w R (1 - nu^2) / (pi E)) of a line contact of two
    bodies of one material, w = force / b, R the flanks' relative radius of curvature, mm."""
    radius = roll1 * roll2 / (roll1 + roll2)
    return np.sqrt(8.0 * np.maximum(force, 1e-6) / b * radius * (1.0 - nu**2) / (np.pi * E))


CHEBYSHEV = np.cos((2.0 * np.arange(1, 33) - 1.0) * np.pi / 64.0)  # Gauss-Chebyshev nodes


def profile_term(dp, span, a, where=None):
    """The approach (mm) a profile's departure from a straight line across the contact's zone
    needs, to first order in it: the mean of ``dp`` (..., k), the separation the profile adds at
    k points equally spaced across [-span, span] about the zone's centre, weighted by the
    zone's pressure increment per unit load, 1 / (pi sqrt(a^2 - x^2)) over the zone of
    half-width ``a`` (a flat punch's: a contact's approach is the derivative of its
    complementary energy by the load, and that energy's derivative by the gap at a point is the
    pressure there, so the approach's is the pressure's derivative by the load; Johnson,
    Contact Mechanics, 1985, ch. 5): a kink at the centre, adding k x on one side (a relief's
    start), needs k a / pi, a curvature q x^2 the Hertzian q a^2 / 2. Read by 32-point
    Gauss-Chebyshev quadrature, ``dp`` interpolated linearly (held beyond the span). Only
    ``where`` (a mask; default everywhere) is computed, 0 elsewhere."""
    k = dp.shape[-1]
    out = np.zeros(np.broadcast_shapes(dp.shape[:-1], a.shape))
    on = np.broadcast_to(np.any(dp != 0.0, axis=-1), out.shape)  # a flank contact's
    if where is not None:
        on = on & where
    if not on.any():
        return out
    d = np.broadcast_to(dp, (*out.shape, k))[on]
    u = np.clip(np.broadcast_to(a, out.shape)[on][:, None] * CHEBYSHEV
                / np.broadcast_to(span, out.shape)[on][:, None], -1.0, 1.0)
    at = np.nan_to_num(0.5 * (u + 1.0) * (k - 1))
    lo = np.clip(at.astype(int), 0, k - 2)  # at >= 0: truncation is the floor
    frac = at - lo
    rows = np.arange(d.shape[0])[:, None]
    vals = d[rows, lo] * (1.0 - frac) + d[rows, lo + 1] * frac
    out[on] = vals.mean(axis=-1)
    return out


class Profile:
    """``profile_term`` of fixed (dp, span) at any half-widths: the rows with a modification
    and their samples taken out once (the contact solve asks for it some twenty times, and
    its cost is numpy's per call, not the arithmetic)."""

    def __init__(self, dp, span):
        self.shape, self.k = dp.shape[:-1], dp.shape[-1]
        self.on = np.any(dp != 0.0, axis=-1)
        self.d, self.span = dp[self.on], span[self.on]

    def __call__(self, a, where=None):
        """The term at half-widths ``a`` (..., *shape): leading axes are half-widths asked at
        once; only ``where`` (a mask of ``shape``) computed, 0 elsewhere."""
        out = np.zeros(np.broadcast_shapes(np.shape(a), self.shape))
        a = np.broadcast_to(a, out.shape)
        sel = self.on if where is None else self.on & where
        d, span = (self.d, self.span) if where is None else (self.d[where[self.on]],
                                                             self.span[where[self.on]])
        if not d.shape[0]:
            return out
        u = np.clip(a[..., sel][..., None] * CHEBYSHEV / span[:, None], -1.0, 1.0)
        at = (u + 1.0) * (0.5 * (self.k - 1))
        lo = np.minimum(at.astype(int), self.k - 2)  # at >= 0: truncation is the floor
        rows = np.arange(d.shape[0])[:, None]
        left = d[rows, lo]
        out[..., sel] = (left + (d[rows, lo + 1] - left) * (at - lo)).mean(axis=-1)
        return out


def near_field(edges, roll1, roll2, force, E, nu, b, patch, profile=None, where=None):
    """The secant compliance (mm/N) each contact adds at ``force`` (N): the module docstring's
    Hertzian law on both sides at the roll lengths ``roll1``, ``roll2`` (mm; a tip corner's is
    its tip's), the edge's where the contact's zone reaches a tip corner (``edge`` of each
    flank's ``edges`` (..., 2), the arc length from the zone's centre to its corner, over the
    half-width), and, given ``profile`` = (dp, span), what the flanks' modifications across the
    zone add (``profile_term``), there only ``where`` (a mask: the contacts whose compliance is
    used; the profile term is most of the cost)."""
    es = E / (1.0 - nu**2)
    a = half_width(force, roll1, roll2, E, nu, b)
    hertz = 2.0 * (2.0 * np.log(patch / a) + 0.5)
    cut = edge(edges / a[..., None]).sum(axis=-1)  # both flanks' edges
    out = (hertz + 2.0 * cut) / (np.pi * es * b)
    if profile is not None:
        term = profile(a, where) if isinstance(profile, Profile) else profile_term(
            *profile, a, where)
        out = out + term / np.maximum(force, 1e-6)
    return out
