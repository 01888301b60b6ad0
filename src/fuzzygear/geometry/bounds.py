"""Physical bounds of the flank deviations, checked before anything is solved (mm, rad).

Profile (``check_profile``). A deviation delta along the flank's normal at radius r moves the
flank round the gear by delta / cos(alpha_r), alpha_r the pressure angle at r. Deviations on
both flanks of a tooth may together take at most half of its circular thickness s(r):

    abs(delta(r)) <= s(r) cos(alpha_r) / 4   at every point of the active profile.

The tooth keeps at least half its section wherever it is relieved: beyond that a "relief"
cuts the tooth away (a 5 mm tip relief on a module-3 tooth, 2.3 mm thick at its tip), and
MUBOCO-PR's tooth, a joint spring of the whole tooth, has no meaning. Each key is checked where
it is largest (a tip relief at the tip, a root relief at the start of the active profile,
crowning and slope at both ends, a form deviation everywhere), then their sum.

Runout (``runout_limit``). The eccentricities e1 and e2 of the gears' centres move them
nearer and farther by up to e1 + e2 as the gears turn (the contact sees each as the projection
of its centre's offset on the contact normal, ``geometry.flank``). At the operating centre
distance a less that, the pair must still run: the backlash stays open (back flanks apart:
else the teeth interfere and jam) and each tip clears the other's root circle; at a plus it
the contact ratio stays at least 1 (else the teeth lose contact between one pair and the
next). The largest e1 + e2 that keeps all three is the bound.
"""

import numpy as np

from ..errors import InputError
from .involute import inv_inverse

TOOTH_SHARE = 0.25  # of the circular tooth thickness s cos(alpha) a deviation may take
_SAMPLES = 200  # points of the active profile the sum of the deviations is checked at


def allowed_deviation(gear, s):
    """The largest deviation (mm) along the normal at roll lengths ``s`` (mm):
    s(r) cos(alpha_r) / 4 at r = sqrt(rb^2 + s^2)."""
    r = np.hypot(gear.base_radius, np.asarray(s, float))
    return TOOTH_SHARE * gear.thickness(r) * gear.base_radius / r


def check_profile(gear, key, spec, given):
    """Refuse (``InputError`` naming the key and its bound) a profile modification or
    deviation of ``spec`` (``FlankSpec``; ``given``: the keys as the config gave them) that
    takes more of the tooth than ``allowed_deviation``. ``key``: ``geometry.pinion`` or
    ``geometry.gear``."""
    sa, se = spec.s_active
    ends = {"start of the active profile": sa, "tip": se}
    checks = (
        ("tip_relief", spec.tip_relief, {"tip": se}),
        ("root_relief", spec.root_relief, {"start of the active profile": sa}),
        ("profile_crowning", spec.crowning, ends),
        ("profile_slope_modification", 0.5 * abs(spec.slope), ends),
        ("profile_form_amplitude", spec.form_amplitude, None),
    )
    s = np.linspace(sa, se, _SAMPLES)
    limit = allowed_deviation(gear, s)
    for name, amount, where in checks:
        if name == "profile_slope_modification" and not given.profile_slope_modification:
            name = "profile_slope_deviation"
        at = s if where is None else np.array(list(where.values()))
        bound = allowed_deviation(gear, at)
        if amount > bound.min():
            i = int(np.argmin(bound))
            place = "on the active profile" if where is None else f"at the {list(where)[i]}"
            raise InputError(f"{key}.{name}", _too_much(gear, name, amount, bound[i], at[i],
                                                        place))
    worst = np.abs(spec.profile(s)) / limit
    if worst.max() > 1.0:
        i = int(np.argmax(worst))
        raise InputError(key, "its profile modifications and deviations together are "
                         f"{abs(spec.profile(s[i])):.4g} mm at d = {_d(gear, s[i]):.4g} mm, "
                         f"more than the tooth can take there ({limit[i]:.4g} mm, a quarter "
                         "of its thickness along the normal)")


def _too_much(gear, name, amount, bound, s, place):
    # a slope's amount is half the key's value at each end of the profile
    half = 2.0 if name.startswith("profile_slope") else 1.0
    each = " (half of it at each end)" if half == 2.0 else ""
    return (f"{half * amount:g} mm{each} is more than the tooth can take {place} (d = "
            f"{_d(gear, s):.4g} mm): at most {half * bound:.4g} mm, as both flanks may take a "
            f"quarter each of its thickness along the normal there, {bound / TOOTH_SHARE:.4g} "
            "mm")


def runout_limit(pair):
    """(largest e1 + e2 in mm, what it keeps): the sum of the gears' eccentricities that keeps
    the backlash open and the tips clear of the roots at a - e, and the contact ratio at
    least 1 at a + e (see the module docstring)."""
    p, g, a = pair.pinion, pair.gear, pair.centre_distance
    rb = pair.rb_sum
    # backlash j(a') = 0: inv(alpha') from the two teeth's base thicknesses (``GearPair``)
    ratio = g.teeth / p.teeth
    closed = (p.half_base_angle + g.half_base_angle * ratio - np.pi / p.teeth) / (1.0 + ratio)
    jam = a - rb / np.cos(inv_inverse(closed)) if closed > 0 else a - rb
    clear = a - max(p.tip_radius + g.root_radius, g.tip_radius + p.root_radius)
    # contact ratio 1: the path of contact, L - a' sin(alpha'), equals a base pitch
    reach = (np.sqrt(p.tip_radius**2 - p.base_radius**2)
             + np.sqrt(g.tip_radius**2 - g.base_radius**2) - pair.base_pitch)
    lose = np.hypot(reach, rb) - a
    limits = {"the back flanks meet (the backlash closes)": jam,
              "a tip reaches the other gear's root circle": clear,
              "the teeth lose contact (contact ratio below 1)": lose}
    what = min(limits, key=limits.get)
    return max(float(limits[what]), 0.0), what


def check_runout(pair, e1, e2):
    """Refuse runouts ``e1`` (pinion) and ``e2`` (gear), mm, whose sum exceeds
    ``runout_limit``, naming the larger one's key."""
    if not e1 and not e2:
        return
    bound, what = runout_limit(pair)
    if e1 + e2 > bound:
        side, other, e, eo = (("pinion", "gear", e1, e2) if e1 >= e2
                              else ("gear", "pinion", e2, e1))
        raise InputError(f"geometry.{side}.runout", f"{e:g} mm (with the {other}'s {eo:g} mm) "
                         f"moves the centres up to {e1 + e2:g} mm nearer and farther as the "
                         f"gears turn, and beyond {bound:.4g} mm {what}: at most "
                         f"{max(bound - eo, 0):.4g} mm here (backlash {pair.backlash:.4g} mm "
                         f"at a = {pair.centre_distance:g} mm)")


def _d(gear, s):
    return 2.0 * float(np.hypot(gear.base_radius, s))

