"""The loaded tooth contact analysis (LTCA): the static transmission error of a spur pair from
each gear's finite-element influence coefficients, computed once and cached, and a
complementarity problem at each mesh position (mm, N, rad; STE in um).

Between MUBOCO-PR (milliseconds, lumped stiffnesses) and the CalculiX reference (half a minute
a position): the elasticity of both whole gears, hub to flank, from a linear FE model solved
once for unit loads (``influence``), and the contact at each position solved exactly on it
(``candidates``, ``compliance``, ``lcp``), in milliseconds a curve. ``ltca_ste`` is the entry.
"""

from .statics import ltca_ste
from .system import LtcaModel, LtcaSettings

__all__ = ["LtcaModel", "LtcaSettings", "ltca_ste"]
