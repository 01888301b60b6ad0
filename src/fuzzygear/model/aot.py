"""The quasi-static kernel compiled ahead of time, when the package is installed.

Compiled by numba on first use, ``_static_kernel.solve_curve`` costs 13 to 16 s once, and every
process then pays about 1 s to load it: numba's import (0.35 s) and its first call, which
imports and registers numba's implementations and scipy.linalg. ``pip install`` compiles the
same source once with ``numba.pycc`` into an extension module of this package; it loads in a
millisecond and without numba, and gives the same numbers bit for bit.

The module's name carries a hash of the kernel's source files (``KERNEL_FILES``) and of its
signature: a kernel edited since the installation finds no module of its name, and numba
compiles the edited source instead, so a stale build is never run. ``FUZZYGEAR_JIT=1`` forces
numba's compiler. This file imports nothing but the standard library at its top, because
``setup.py`` loads it by path to build the module before fuzzygear is installed.
"""

import hashlib
import importlib
import os
import sys
import tempfile
import types
from functools import lru_cache
from pathlib import Path

HERE = Path(__file__).resolve().parent
KERNEL_FILES = ("layout.py", "contact.py", "_deviation.py", "_static_kernel.py")
_A1, _A2, _A3 = "f8[::1]", "f8[:, ::1]", "f8[:, :, ::1]"
_I1, _I2, _B2 = "i8[::1]", "i8[:, ::1]", "b1[:, ::1]"
# solve_curve's arguments, as ``statics`` hands them (every array C-contiguous)
SIGNATURE = (f"void({_A1}, {_A1}, {_A1}, {_A1}, {_A1}, f8, i8, i8, f8, f8, i8, {_A1}, {_A1}, "
             f"i8, {_A2}, {_A3}, {_I1}, {_A2}, {_A2}, {_A3}, {_I2}, {_B2}, {_A2}, {_A2}, {_A2}, "
             f"{_A1}, {_A2}, {_A1}, {_I1})")


def module_name(folder: Path = HERE) -> str:
    """The extension module's name for the kernel source in ``folder``."""
    h = hashlib.sha256(SIGNATURE.encode())
    for name in KERNEL_FILES:
        h.update((folder / name).read_bytes())
    return "_static_aot_" + h.hexdigest()[:16]


@lru_cache(maxsize=1)
def static_kernel():
    """``(solve_curve, ahead_of_time)``: the installed ahead-of-time kernel if it matches the
    source, else numba's (compiled on first call, or loaded from numba's cache)."""
    if os.environ.get("FUZZYGEAR_JIT") != "1":
        try:
            mod = importlib.import_module(f"{__package__}.{module_name()}")
        except ImportError:
            pass
        else:
            return mod.solve_curve, True
    from ._static_kernel import solve_curve

    return solve_curve, False


def build(folder: Path, target: Path) -> Path:
    """Compile the kernel source in ``folder`` (this package's ``model`` folder) into the
    extension module ``target`` (named by ``module_name``), with numba.pycc; 10 to 15 s.

    Needs numpy and numba only: the kernel's files are imported as a package of their own,
    without fuzzygear's other imports (pydantic and the rest are not in a build environment).
    """
    # the kernel's functions are compiled here under another package's name: keep numba's
    # cache of them out of the source tree, where fuzzygear's own would look
    os.environ.setdefault("NUMBA_CACHE_DIR", tempfile.mkdtemp(prefix="fuzzygear-aot-"))
    from numba.pycc import CC

    pkg = "_fuzzygear_kernel_source"
    sys.modules[pkg] = module = types.ModuleType(pkg)
    module.__path__ = [str(folder)]
    kernel = importlib.import_module(pkg + "._static_kernel")
    cc = CC(module_name(folder))
    cc.output_dir, cc.output_file = str(target.parent), target.name
    cc.export("solve_curve", SIGNATURE)(kernel.solve_curve.py_func)
    cc.compile()
    return target
