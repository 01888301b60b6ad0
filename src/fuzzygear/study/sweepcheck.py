"""A fuzzy sweep's steps a mesh cycle checked on its crisp run (mm, N, s, rad; DTE um).

A fuzzy sweep's runs stay at the sweep's steps (``model.resolution`` refining each of
hundreds of runs would multiply their cost); its crisp run, every fuzzy parameter at its
modal value, is run once more and each of its stable states refined as the periodic sweep's
are. How far they move says how far the bands' numbers may be from resolved ones at the
crisp values, and which steps resolve them.
"""

from ..case.build import build_model, dynamic_settings
from ..model import resolution
from ..model.continuation import run_up_and_down
from ..model.damping import resolved
from ..model.periodic import CycleMap


def crisp_resolution(cfg, speeds, steps):
    """(the largest relative change of a stable state's DTE peak-to-peak, RMS or force
    factor from ``steps`` to the steps that resolve it, those steps at most; NaN and
    ``steps`` where no state of the crisp run is stable) of ``cfg``'s crisp run at ``speeds``
    (rad/s)."""
    case = cfg.case.with_values({p: float(n.modal) for p, n in cfg.fuzzy_numbers().items()})
    s = dynamic_settings(case)
    cm = CycleMap(resolved(build_model(case), s), s, steps)
    up, down = run_up_and_down(None, speeds, cycle_map=cm)
    states = [x for x in (*up, *down) if x.converged and x.stable]
    if not states:
        return float("nan"), int(steps)
    fine, need, _ = resolution.resolve(cm, states)
    changes = [resolution.change(a, b) for a, b in zip(states, fine, strict=True)
               if b.converged]
    return (max(changes) if changes else float("nan")), int(need.max())


__all__ = ["crisp_resolution"]
