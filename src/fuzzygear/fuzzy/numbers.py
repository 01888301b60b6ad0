"""Fuzzy numbers: convex, normal fuzzy sets of the reals given by their alpha-cuts.

Every fuzzy number here provides ``alpha_cut(mu) -> (a, b)`` for mu in [0, 1], nested (a cut of a
higher level lies inside one of a lower level); the rest (membership, support, core, centroid)
follows from it. Units are whatever the parameter carries.
"""

from dataclasses import dataclass, field

import numpy as np


def _check_mu(mu):
    mu = float(mu)
    if not 0.0 <= mu <= 1.0:
        raise ValueError(f"membership level must lie in [0, 1], got {mu}")
    return mu


class FuzzyNumber:
    """Base class: subclasses implement ``alpha_cut``."""

    def alpha_cut(self, mu):  # pragma: no cover - abstract
        raise NotImplementedError

    @property
    def support(self):
        """The alpha-cut at mu = 0 (the closure of the support)."""
        return self.alpha_cut(0.0)

    @property
    def core(self):
        """The alpha-cut at mu = 1."""
        return self.alpha_cut(1.0)

    @property
    def modal(self) -> float:
        """Modal value: the centre of the core."""
        a, b = self.core
        return 0.5 * (a + b)

    @property
    def width(self) -> float:
        a, b = self.support
        return b - a

    def membership(self, x, n=2001):
        """Membership mu(x), from the alpha-cuts on a fine grid of levels."""
        x = np.asarray(x, float)
        mus = np.linspace(0.0, 1.0, n)
        cuts = np.array([self.alpha_cut(m) for m in mus])
        inside = (x[..., None] >= cuts[:, 0] - 1e-15) & (x[..., None] <= cuts[:, 1] + 1e-15)
        best = np.where(inside, mus, -1.0).max(axis=-1)
        return np.maximum(best, 0.0)

    def centroid(self, n=2001) -> float:
        """Centre of gravity of the membership function (by its alpha-cuts)."""
        a, b = self.support
        if b == a:
            return float(a)
        mus = np.linspace(0.0, 1.0, n)
        cuts = np.array([self.alpha_cut(m) for m in mus])
        w = cuts[:, 1] - cuts[:, 0]  # area = int width dmu, first moment = int width mid dmu
        area = np.trapezoid(w, mus)
        if area == 0:
            return self.modal
        return float(np.trapezoid(w * 0.5 * (cuts[:, 0] + cuts[:, 1]), mus) / area)


@dataclass(frozen=True)
class TriangularFuzzyNumber(FuzzyNumber):
    """Triangular fuzzy number (lower, modal, upper); lower <= modal <= upper."""

    lower: float
    modal_value: float
    upper: float

    def __init__(self, lower, modal, upper):
        lower, modal, upper = float(lower), float(modal), float(upper)
        if not all(np.isfinite([lower, modal, upper])):
            raise ValueError("triangular fuzzy number: values must be finite")
        if not lower <= modal <= upper:
            raise ValueError(
                f"triangular fuzzy number needs lower <= modal <= upper, got "
                f"({lower:g}, {modal:g}, {upper:g})"
            )
        object.__setattr__(self, "lower", lower)
        object.__setattr__(self, "modal_value", modal)
        object.__setattr__(self, "upper", upper)

    def alpha_cut(self, mu):
        mu = _check_mu(mu)
        l, m, u = self.lower, self.modal_value, self.upper
        return (l + mu * (m - l), u - mu * (u - m))

    def __repr__(self):
        return f"TriangularFuzzyNumber({self.lower:g}, {self.modal_value:g}, {self.upper:g})"


@dataclass(frozen=True)
class TrapezoidalFuzzyNumber(FuzzyNumber):
    """Trapezoidal fuzzy number with support [a, d] and core [b, c]; a <= b <= c <= d."""

    a: float
    b: float
    c: float
    d: float

    def __post_init__(self):
        if not self.a <= self.b <= self.c <= self.d:
            raise ValueError(
                f"trapezoidal fuzzy number needs a <= b <= c <= d, got "
                f"({self.a:g}, {self.b:g}, {self.c:g}, {self.d:g})"
            )

    def alpha_cut(self, mu):
        mu = _check_mu(mu)
        return (self.a + mu * (self.b - self.a), self.d - mu * (self.d - self.c))


@dataclass(frozen=True)
class GaussianFuzzyNumber(FuzzyNumber):
    """Truncated Gaussian: ``mu(x) = exp(-(x - mean)^2 / (2 sigma^2))`` on
    ``|x - mean| <= k sigma``."""

    mean: float
    sigma: float
    k: float = 3.0

    def __post_init__(self):
        if self.sigma < 0 or self.k <= 0:
            raise ValueError("Gaussian fuzzy number needs sigma >= 0 and k > 0")

    def alpha_cut(self, mu):
        mu = _check_mu(mu)
        half = self.k * self.sigma
        if mu > 0:
            half = min(half, self.sigma * np.sqrt(-2.0 * np.log(mu)))
        return (self.mean - half, self.mean + half)


@dataclass(frozen=True)
class PiecewiseLinearFuzzyNumber(FuzzyNumber):
    """Fuzzy number given by its alpha-cuts at levels ``mu`` (ascending, from 0 to 1), linear
    in between. The cuts must be nested."""

    mu: np.ndarray = field(repr=False)
    lower: np.ndarray = field(repr=False)
    upper: np.ndarray = field(repr=False)

    def __post_init__(self):
        mu, lo, up = (np.asarray(v, float) for v in (self.mu, self.lower, self.upper))
        if mu.ndim != 1 or mu.size < 2 or lo.shape != mu.shape or up.shape != mu.shape:
            raise ValueError("piecewise-linear fuzzy number: mu, lower, upper of one length >= 2")
        if mu[0] != 0.0 or mu[-1] != 1.0 or np.any(np.diff(mu) <= 0):
            raise ValueError("piecewise-linear fuzzy number: mu must rise from 0 to 1")
        tol = 1e-12 * max(1.0, float(np.max(np.abs(np.r_[lo, up]))))
        if np.any(lo > up + tol) or np.any(np.diff(lo) < -tol) or np.any(np.diff(up) > tol):
            raise ValueError("piecewise-linear fuzzy number: alpha-cuts must be nested")
        object.__setattr__(self, "mu", mu)
        object.__setattr__(self, "lower", lo)
        object.__setattr__(self, "upper", up)

    def alpha_cut(self, mu):
        mu = _check_mu(mu)
        return (float(np.interp(mu, self.mu, self.lower)),
                float(np.interp(mu, self.mu, self.upper)))
