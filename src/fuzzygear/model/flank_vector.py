"""The flank modifications and deviations (``geometry.flank``) as the kernels read them: one
flat vector (layout in ``layout``; mm, rad).

A header, each gear's profile sampled uniformly in roll length, each gear's teeth's pitch
positions along the normal. A vector whose first entry is 0 stands for perfect gears, which
the kernels skip. The kernels' side, the plus material at a contact, is ``_deviation``.
"""

from functools import lru_cache

import numpy as np

from .layout import DS1, E1, E2, NHEAD, NS, NZ1, ON, PH1, S01

SAMPLES = 401
PERFECT = np.zeros(NHEAD)


@lru_cache(maxsize=64)
def flank_vector(flanks, gears) -> np.ndarray:
    """The flat vector of two ``FlankSpec`` (driver, driven) of ``gears`` (driver, driven):
    each profile sampled at ``SAMPLES`` roll lengths from the gear's form circle to its tip.
    Cached (the kernels only read it): a study's runs and a Harris map's torques change the
    load or the laws, not the flanks, and sampling them cost 0.12 ms a curve."""
    if flanks is None or all(f.perfect for f in flanks):
        return PERFECT
    head = np.zeros(NHEAD)
    head[ON], head[NS] = 1.0, SAMPLES
    rows, offs = [], []
    for i, (f, g) in enumerate(zip(flanks, gears, strict=True)):
        s0 = max(g.form_roll_length, 0.0)
        s1 = g.base_radius * g.tip_roll
        head[S01 + 2 * i], head[DS1 + 2 * i] = s0, (s1 - s0) / (SAMPLES - 1)
        head[E1 + 2 * i], head[PH1 + 2 * i] = f.runout, f.runout_phase
        head[NZ1 + i] = g.teeth
        rows.append(f.profile(np.linspace(s0, s1, SAMPLES)))
        offs.append(np.asarray(f.pitch) if len(f.pitch) else np.zeros(g.teeth))
    return np.concatenate([head, *rows, *offs])


def max_plus_material(mods) -> float:
    """An upper bound of the plus material of any pair (mm): both profiles' and both pitch
    positions' largest values and both eccentricities."""
    if mods[ON] == 0.0:
        return 0.0
    n, z1 = int(mods[NS]), int(mods[NZ1])
    prof = mods[NHEAD:NHEAD + 2 * n].reshape(2, n).max(axis=1)
    pitch = mods[NHEAD + 2 * n:]
    return float(prof.sum() + np.abs(pitch[:z1]).max() + np.abs(pitch[z1:]).max()
                 + abs(mods[E1]) + abs(mods[E2]))
