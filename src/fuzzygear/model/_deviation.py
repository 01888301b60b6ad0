"""Numba side of the flank modifications and deviations (``geometry.flank``): the plus material
at a contact, added to the exact involute penetration (mm, rad), read from the flat vector of
``flank_vector``.
"""

import math

from numba import njit

from .layout import DS1, E1, E2, EPS2, NHEAD, NS, PH1, PH2, S01, Z1, Z2


@njit(cache=True, inline="always", _nrt=False)
def _profile(mods, gear, s):
    n = int(mods[NS])
    s0, ds = mods[S01 + 2 * gear], mods[DS1 + 2 * gear]
    u = (s - s0) / ds
    i = int(math.floor(u))
    if i < 0:
        i, u = 0, 0.0
    elif i > n - 2:
        i, u = n - 2, float(n - 1)
    base = NHEAD + gear * n
    return mods[base + i] + (u - i) * (mods[base + i + 1] - mods[base + i])


@njit(cache=True, _nrt=False)
def plus_material(mods, geo, slot, kmin, ncyc, th1, th2, info):
    """Plus material (mm) of both flanks at a slot's contact: the profiles at the contact's
    roll lengths (``info[5]``, ``info[6]``), the teeth's pitch positions (drive flank +, back
    flank -) and both centres' eccentricities projected on the force direction on the driven
    gear (``info[3]``, ``info[4]``). ``ncyc``: the mesh cycle (tooth k of the window is the
    driver's tooth ncyc - k, its mate jg the driven tooth jg + ncyc); ``th1``, ``th2``: the
    window's body angles, rad."""
    n = int(mods[NS])
    z1, z2 = int(geo[Z1]), int(geo[Z2])
    k = kmin + slot // 2
    back = slot % 2 == 1
    jg = 1 - k if back else -k
    # teeth numbered in the order they mesh: tooth n of each gear enters contact in cycle n
    i1 = (ncyc - k) % z1
    i2 = (jg + ncyc) % z2
    pitch = mods[NHEAD + 2 * n + i1] + mods[NHEAD + 2 * n + z1 + i2]
    out = _profile(mods, 0, info[5]) + _profile(mods, 1, info[6])
    out += -pitch if back else pitch
    if mods[E1] != 0.0 or mods[E2] != 0.0:
        # the phase runs from tooth 0 towards tooth 1, against each gear's rotation
        a1 = th1 + 2.0 * math.pi * ncyc / z1 - mods[PH1]
        a2 = th2 - 2.0 * math.pi * ncyc / z2 + math.pi + geo[EPS2] + mods[PH2]
        fx, fy = info[3], info[4]
        out += mods[E1] * (math.cos(a1) * fx + math.sin(a1) * fy)
        out -= mods[E2] * (math.cos(a2) * fx + math.sin(a2) * fy)
    return out
