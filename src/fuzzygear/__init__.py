"""fuzzygear: MUBOCO-PR spur-gear transmission error with fuzzy uncertainty propagation.

Units everywhere (configs, internals, outputs): mm, N, s, rad; so torque in N mm, stiffness in
N/mm or N mm/rad, mass in tonnes, stress in MPa. Static transmission error is reported in
micrometres.
"""

import time

IMPORTED_AT = time.perf_counter()  # a worker's start-up is estimated from it (study.schedule)

from .errors import ConvergenceError, InputError  # noqa: E402

__version__ = "0.1.0"
__all__ = ["ConvergenceError", "InputError", "__version__"]
