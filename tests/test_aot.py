"""The quasi-static kernel compiled ahead of time (``fuzzygear.model.aot``)."""

import os
import shutil
import subprocess
import sys
from dataclasses import replace

import numpy as np
import pytest

from fuzzygear.model import aot, statics

from .conftest import ROOT

NOT_BUILT = ("the ahead-of-time kernel is not installed: `pip install -e .` compiles it (again "
             "after any change to the files of aot.KERNEL_FILES)")


def _outputs(model, cycles=1):
    r = statics.static_ste(model, 24, cycles=cycles)
    return r.ste_um, r.force, r.back_force, r.kind, r.iterations


@pytest.mark.skipif(os.environ.get("FUZZYGEAR_JIT") == "1", reason="FUZZYGEAR_JIT=1 forces numba")
def test_the_installed_kernel_is_compiled_ahead_of_time():
    assert aot.static_kernel()[1], NOT_BUILT


def test_ahead_of_time_and_numba_kernels_agree_bit_for_bit(model_of, monkeypatch):
    """One source, two compilers: every output of every position equal, on the paper's case, a
    reversed torque with flank deviations over two mesh cycles, a power-law contact on stiff
    teeth and a joint moved off the root circle."""
    from fuzzygear.model._static_kernel import solve_curve

    ahead, built = aot.static_kernel()
    if not built:
        pytest.skip(NOT_BUILT)
    base = model_of()
    deviated = model_of(geometry__runout=0.01, geometry__pitch_deviation_random=0.005,
                        geometry__pitch_seed=1, geometry__tip_relief=0.01)
    cases = [(base, 1), (replace(deviated, torque=-8e4), 2),
             (replace(base, tooth=replace(base.tooth, k_phi=1e9),
                      contact=replace(base.contact, k_con=3e7, m1=1.5)), 1),
             (replace(base, tooth=replace(base.tooth, joint_radius_offset=0.5,
                                          joint_angle=0.02)), 1)]
    for model, cycles in cases:
        got = _outputs(model, cycles)
        monkeypatch.setattr(statics, "static_kernel", lambda: (solve_curve, False))
        want = _outputs(model, cycles)
        monkeypatch.undo()
        for g, w in zip(got, want, strict=True):
            assert np.array_equal(g, w)
    assert ahead is not solve_curve


def test_an_edited_kernel_source_is_not_the_installed_module(tmp_path):
    """The module's name is the source's hash: a copy has the same name, one changed byte in
    any of the kernel's files another, so a stale build is never imported."""
    for name in aot.KERNEL_FILES:
        shutil.copy(aot.HERE / name, tmp_path / name)
    assert aot.module_name(tmp_path) == aot.module_name()
    for name in aot.KERNEL_FILES:
        text = (aot.HERE / name).read_text()
        (tmp_path / name).write_text(text + "\n")
        assert aot.module_name(tmp_path) != aot.module_name()
        (tmp_path / name).write_text(text)


def test_an_ste_curve_needs_no_numba():
    """A fresh interpreter builds the paper's model and solves its curve without importing
    numba (0.35 s) or scipy (which numba's first call imports, 0.3 s)."""
    if not aot.static_kernel()[1]:
        pytest.skip(NOT_BUILT)
    code = ("import sys\nfrom fuzzygear.config import load_case, solve_ste\n"
            "solve_ste(load_case('examples/paper.toml'), None)\n"
            "print(sorted(m for m in ('numba', 'scipy') if m in sys.modules))")
    env = {k: v for k, v in os.environ.items() if k != "FUZZYGEAR_JIT"}
    p = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True,
                       env=env)
    assert p.returncode == 0, p.stderr
    assert p.stdout.strip() == "[]"
