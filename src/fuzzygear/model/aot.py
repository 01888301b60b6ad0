"""The model's kernels compiled ahead of time, when the package is installed.

Compiled by numba on first use, the quasi-static kernel (``_static_kernel.solve_curve``) costs
13 to 16 s once, and every process then pays about 1 s to load it: numba's import (0.35 s) and
its first call, which imports and registers numba's implementations and scipy.linalg.
``pip install`` compiles the same sources once with ``numba.pycc`` into an extension module of
this package, with the dynamic model's generalised forces (``_dynamic_kernel.forces``); it
loads in a millisecond and without numba, and gives the same numbers bit for bit.

The module's name carries a hash of the kernels' source files (``KERNEL_FILES``) and of their
signatures: a kernel edited since the installation finds no module of its name, and numba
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
from functools import cache
from pathlib import Path

HERE = Path(__file__).resolve().parent
KERNEL_FILES = ("layout.py", "contact.py", "_deviation.py", "_static_kernel.py",
                "_dynamic_kernel.py")
_A1, _A2, _A3 = "f8[::1]", "f8[:, ::1]", "f8[:, :, ::1]"
_I1, _I2, _B2 = "i8[::1]", "i8[:, ::1]", "b1[:, ::1]"
# each kernel's module and signature, with its arguments as its callers hand them: every array
# C-contiguous but the dynamic state's q and v (slices of the integrator's state), and
# ``forces``'s optional i1 always given
KERNELS = {
    "solve_curve": ("_static_kernel", f"void({_A1}, {_A1}, {_A1}, {_A1}, {_A1}, f8, i8, i8, "
                    f"f8, f8, i8, {_A1}, {_A1}, i8, {_A2}, {_A3}, {_I1}, {_A2}, {_A2}, {_A3}, "
                    f"{_I2}, {_B2}, {_A2}, {_A2}, {_A2}, {_A1}, {_A2}, {_A1}, {_I1})"),
    "forces": ("_dynamic_kernel", f"f8(f8[:], f8[:], f8, f8, {_A1}, {_A1}, i8, i8, b1, {_A1}, "
               f"{_A2}, {_A2}, {_A1}, {_A1}, {_A1}, {_A1}, i8)"),
}


def module_name(folder: Path = HERE) -> str:
    """The extension module's name for the kernels' source in ``folder``."""
    h = hashlib.sha256(repr(sorted(KERNELS.items())).encode())
    for name in KERNEL_FILES:
        h.update((folder / name).read_bytes())
    return "_kernels_aot_" + h.hexdigest()[:16]


@cache
def kernel(name: str):
    """``(function, ahead_of_time)`` for the kernel ``name`` of ``KERNELS``: the installed
    ahead-of-time one if it matches the source, else numba's (compiled on first call, or
    loaded from numba's cache)."""
    if os.environ.get("FUZZYGEAR_JIT") != "1":
        try:
            mod = importlib.import_module(f"{__package__}.{module_name()}")
        except Exception:  # noqa: BLE001 - not built, or unloadable here: numba compiles it
            pass
        else:
            return getattr(mod, name), True
    mod = importlib.import_module(f"{__package__}.{KERNELS[name][0]}")
    return getattr(mod, name), False


def build(folder: Path, target: Path) -> Path:
    """Compile the kernels' source in ``folder`` (this package's ``model`` folder) into the
    extension module ``target`` (named by ``module_name``), with numba.pycc; 15 to 25 s.

    Needs numpy and numba only: the kernels' files are imported as a package of their own,
    without fuzzygear's other imports (pydantic and the rest are not in a build environment).
    """
    # the kernel's functions are compiled here under another package's name: keep numba's
    # cache of them out of the source tree, where fuzzygear's own would look
    os.environ.setdefault("NUMBA_CACHE_DIR", tempfile.mkdtemp(prefix="fuzzygear-aot-"))
    from numba.pycc import CC

    pkg = "_fuzzygear_kernel_source"
    sys.modules[pkg] = module = types.ModuleType(pkg)
    module.__path__ = [str(folder)]
    for old in target.parent.glob("_kernels_aot_*"):  # an earlier source's, never imported
        if old.name != target.name:
            old.unlink()
    cc = CC(module_name(folder))
    cc.output_dir, cc.output_file = str(target.parent), target.name
    for name, (source, signature) in KERNELS.items():
        jitted = getattr(importlib.import_module(f"{pkg}.{source}"), name)
        cc.export(name, signature)(jitted.py_func)
    cc.compile()
    return target
