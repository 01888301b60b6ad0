"""The package's build: pyproject.toml has its metadata; this adds the model's kernels
compiled ahead of time (``fuzzygear/model/aot.py``), so that no run compiles them. Where the
compilation fails, the package installs without them and numba compiles each on first use.
"""

import importlib.util
import warnings
from pathlib import Path

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

MODEL = Path(__file__).resolve().parent / "src" / "fuzzygear" / "model"
_spec = importlib.util.spec_from_file_location("_fuzzygear_aot", MODEL / "aot.py")
aot = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(aot)


class BuildKernel(build_ext):
    def build_extension(self, ext):
        try:
            aot.build(MODEL, Path(self.get_ext_fullpath(ext.name)).resolve())
        except Exception as exc:  # any failure: the JIT remains, slower to start
            warnings.warn(f"the kernels were not compiled ahead of time ({exc}); numba "
                          "compiles them on first use", stacklevel=1)


setup(ext_modules=[Extension(f"fuzzygear.model.{aot.module_name(MODEL)}", sources=[])],
      cmdclass={"build_ext": BuildKernel})
