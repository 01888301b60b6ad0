"""A probabilistic twin of a fuzzy analysis: Monte Carlo quantiles and Sobol indices from the
same fuzzy inputs (any model; the engine knows nothing of gears).

Possibility to probability: each fuzzy number becomes the density proportional to its
membership function, p(x) = mu(x) / integral(mu): a triangular fuzzy number gives the
triangular density with the same lower, modal and upper values, a trapezoidal one the
trapezoidal density; a Gaussian one its truncated normal. The parameters are independent.

Sampling and indices: Saltelli's scheme with SALib (``SALib.sample.sobol``: a scrambled Sobol'
sequence on the unit cube, N (D + 2) runs for D parameters, first and total order), each
coordinate mapped through its parameter's inverse distribution function; first-order S1 and
total-order ST Sobol' indices with bootstrap confidence intervals (``SALib.analyze.sobol``,
95 %) for every output element; and the outputs' quantiles over the base sample.

References: Saltelli et al., Comput. Phys. Commun. 181 (2010) 259-270; Herman & Usher, SALib,
J. Open Source Softw. 2 (2017) 97.
"""

from dataclasses import dataclass

import numpy as np

QUANTILES = (0.05, 0.5, 0.95)


def inverse_cdf(number, u, grid=4001, levels=2001):
    """x with P(X <= x) = u for the membership-proportional density of ``number``.

    The distribution function comes from the alpha-cuts [a(alpha), b(alpha)]: the integral of
    mu up to x is the integral over alpha of the part of the cut below x,
    max(0, min(b, x) - a)."""
    alphas = np.linspace(0.0, 1.0, levels)
    cuts = np.array([number.alpha_cut(float(a)) for a in alphas])
    lo, hi = number.support
    x = np.linspace(lo, hi, grid)
    below = np.clip(np.minimum(cuts[None, :, 1], x[:, None]) - cuts[None, :, 0], 0.0, None)
    cdf = np.trapezoid(below, alphas, axis=1)
    cdf /= cdf[-1]
    keep = np.r_[True, np.diff(cdf) > 0]  # flat stretches (zero density) cannot be inverted
    return np.interp(u, cdf[keep], x[keep])


def sobol_design(numbers: dict, n: int, seed: int = 0) -> np.ndarray:
    """The Saltelli design (n (D + 2), D) in the parameters' own values, columns in the order
    of ``numbers``. ``n``: base samples (a power of 2 keeps the Sobol' sequence balanced)."""
    from SALib.sample import sobol

    names = list(numbers)
    problem = {"num_vars": len(names), "names": names, "bounds": [[0.0, 1.0]] * len(names)}
    u = sobol.sample(problem, int(n), calc_second_order=False, scramble=True, seed=seed)
    return np.column_stack([inverse_cdf(numbers[k], u[:, i]) for i, k in enumerate(names)])


@dataclass(frozen=True)
class SobolResult:
    """Per output element: ``S1``, ``ST`` and their confidence half-widths (dicts by parameter,
    arrays of the output's shape), and the outputs' ``quantiles`` ``(len(QUANTILES), *shape)``."""

    names: tuple
    n: int
    S1: dict
    ST: dict
    S1_conf: dict
    ST_conf: dict
    quantiles: np.ndarray


def sobol_analysis(names, outputs, n: int, seed: int = 0) -> SobolResult:
    """Sobol' indices and quantiles from the outputs ``(n (D + 2), *shape)`` of ``sobol_design``'s
    points, in its order."""
    from SALib.analyze import sobol

    names = tuple(names)
    d = len(names)
    outputs = np.asarray(outputs, float)
    shape = outputs.shape[1:]
    flat = outputs.reshape(outputs.shape[0], -1)
    problem = {"num_vars": d, "names": list(names), "bounds": [[0.0, 1.0]] * d}
    keys = ("S1", "ST", "S1_conf", "ST_conf")
    out = {k: np.zeros((d, flat.shape[1])) for k in keys}
    for c in range(flat.shape[1]):
        y = flat[:, c]
        if np.ptp(y) == 0:  # no variance: every index is 0
            continue
        si = sobol.analyze(problem, y, calc_second_order=False, print_to_console=False,
                           seed=seed)
        for k in keys:
            out[k][:, c] = si[k]
    # the base sample: every (D + 2)-th row (Saltelli's matrix A)
    base = flat[::d + 2]
    q = np.quantile(base, QUANTILES, axis=0).reshape(len(QUANTILES), *shape)
    per = {k: {nm: out[k][i].reshape(shape) for i, nm in enumerate(names)} for k in keys}
    return SobolResult(names, int(n), per["S1"], per["ST"], per["S1_conf"], per["ST_conf"], q)
