"""The hub rotation that carries the torque, found by bracketing (rad, N mm).

The FE turns the driven hub by prescribed rotations (load steps) and reads the moment each one
carries. The rotation that carries the target moment is interpolated between two steps whose
moments straddle it, never extrapolated: steps are added until two do. The moment grows with
the rotation and is convex in it (contacts close and stiffen as the load rises; it is zero until
the flanks touch), so the secant from zero through the smallest step undershoots the target and
the secant through the two largest steps overshoots it: one added step brackets a convex curve.
A bracket wider than ``WIDE`` of the rotation it gives is narrowed by Brent's method: linear
interpolation across a bracket of 0.6 of the rotation was 0.08 % off the rotation from a bracket
of 0.03, across one of 1.8 0.47 % (measured on the reference pair at cycle ratio 0). A contact
that closes between the bracket's ends (a tip corner meeting its mate as the load rises) puts a
kink in the moment: such a bracket is narrowed to ``TIGHT``.
"""

from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

WIDE = 0.4  # largest bracket, as a fraction of the rotation, with no contact closing inside
TIGHT = 0.01  # largest bracket with a contact closing inside it
MAX_ROUNDS = 4  # CalculiX runs that may be spent finding a bracket: the first steps, 3 more
NARROWINGS = 4  # and runs that may narrow it once found (Brent's iterations)


@dataclass(frozen=True)
class Bracket:
    """Two adjacent steps whose moments straddle the target: rotations ``betas`` (rad) and
    moments (N mm), ``lo`` and ``hi`` their indices among the sorted steps, ``beta`` the
    rotation interpolated between them and ``weight`` its position from lo (0) to hi (1)."""

    lo: int
    hi: int
    beta: float
    weight: float
    width: float  # (beta_hi - beta_lo) / beta


def find(betas, moments, target) -> Bracket | None:
    """The bracket of ``target`` among steps sorted by rotation (the first pair of adjacent
    steps whose moments straddle it), or None where none does."""
    b, m = np.asarray(betas, float), np.asarray(moments, float)
    for i in range(len(b) - 1):
        if (m[i] - target) * (m[i + 1] - target) <= 0 and m[i] != m[i + 1]:
            w = (target - m[i]) / (m[i + 1] - m[i])
            beta = b[i] + w * (b[i + 1] - b[i])
            return Bracket(i, i + 1, float(beta), float(w), float(abs(b[i + 1] - b[i]) / abs(beta)))
    return None


def next_rotation(betas, moments, target) -> float:
    """The rotation of the step to add where no two steps bracket the target: below every step
    where all carry more than the target, beyond every step where all carry less. Works for
    either sign of the load (rotations and moments share it)."""
    s = 1.0 if target >= 0 else -1.0
    b, m, t = s * np.asarray(betas, float), s * np.asarray(moments, float), s * target
    if np.all(m > t):  # the secant from zero through the smallest step, a little short
        i = int(np.argmin(b))
        return s * 0.9 * b[i] * t / m[i]
    i, j = np.argsort(b)[-2:]
    slope = (m[j] - m[i]) / (b[j] - b[i])
    # no slope yet: the flanks have not touched (a relief, a gap); triple the rotation
    step = 1.1 * (t - m[j]) / slope if slope > 0 else 2.0 * b[j]
    return s * (b[j] + max(step, 0.05 * b[j]))


def settled(br: Bracket | None, steps) -> bool:
    """Whether the bracket is good enough to interpolate in: narrower than ``TIGHT``, or
    narrower than ``WIDE`` with the same pairs in contact at both its ends (the moment is then
    smooth between them; a contact that closes inside the bracket puts a kink in it, and a
    chord across a kink misses the rotation), or one whose end carries the target exactly."""
    if br is None:
        return False
    same = steps[br.lo].get("contacts") == steps[br.hi].get("contacts")
    return br.width <= TIGHT or br.weight in (0.0, 1.0) or (br.width <= WIDE and same)


class _Settled(Exception):
    pass


def search(run, betas, target):
    """Run load steps until two bracket ``target``: ``run(betas, round)`` runs the rotations
    ``betas`` (rad) and returns one dict a step with at least its ``"beta"`` and ``"moment"``
    (N mm), and optionally ``"contacts"`` (which pairs carry load). Up to ``MAX_ROUNDS`` runs
    look for a bracket (``next_rotation``); one that is not ``settled`` is then narrowed by
    Brent's method (``scipy.optimize.brentq``), one run a step, at most ``NARROWINGS`` of them.
    Returns (bracket, the steps sorted by rotation, rounds run); the bracket is None where no
    run bracketed the target."""
    steps = []

    def add(new):
        nonlocal steps
        steps = sorted(steps + list(run(new, len(rounds) + 1)), key=lambda st: st["beta"])
        rounds.append(new)
        return find([st["beta"] for st in steps], [st["moment"] for st in steps], target)

    rounds = []
    br = add(list(betas))
    while br is None and len(rounds) < MAX_ROUNDS:
        br = add([next_rotation([st["beta"] for st in steps], [st["moment"] for st in steps],
                                target)])
    if br is not None and not settled(br, steps):
        known = {st["beta"]: st["moment"] for st in steps}

        def excess(beta):  # what a rotation carries beyond the target; each new one a run
            if beta not in known:
                if settled(add([beta]), steps):
                    raise _Settled
                known.update((st["beta"], st["moment"]) for st in steps)
            return known[beta] - target

        lo, hi = steps[br.lo]["beta"], steps[br.hi]["beta"]
        try:
            brentq(excess, lo, hi, xtol=1e-9 * abs(br.beta), rtol=TIGHT, maxiter=NARROWINGS,
                   full_output=True, disp=False)
        except _Settled:
            pass
        br = find([st["beta"] for st in steps], [st["moment"] for st in steps], target)
    return br, steps, len(rounds)
