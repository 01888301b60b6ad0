"""The model's kernels compiled ahead of time (``fuzzygear.model.aot``)."""

import ast
import os
import shutil
import subprocess
import sys
from dataclasses import replace

import numpy as np
import pytest

from fuzzygear.model import aot, statics

from .conftest import ROOT

NOT_BUILT = ("the ahead-of-time kernels are not installed: `pip install -e .` compiles them "
             "(again after any change to the files of aot.KERNEL_FILES)")


def _outputs(model, cycles=1):
    r = statics.static_ste(model, 24, cycles=cycles)
    return r.ste_um, r.force, r.back_force, r.kind, r.iterations


@pytest.mark.skipif(os.environ.get("FUZZYGEAR_JIT") == "1", reason="FUZZYGEAR_JIT=1 forces numba")
def test_the_installed_kernels_are_compiled_ahead_of_time():
    assert all(aot.kernel(name)[1] for name in aot.KERNELS), NOT_BUILT


def test_ahead_of_time_and_numba_kernels_agree_bit_for_bit(model_of, monkeypatch):
    """One source, two compilers: every output of every position equal, on the paper's case, a
    reversed torque with flank deviations over two mesh cycles, a power-law contact on stiff
    teeth and a joint moved off the root circle."""
    from fuzzygear.model._static_kernel import solve_curve

    ahead, built = aot.kernel("solve_curve")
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
        monkeypatch.setattr(statics, "kernel", lambda name: (solve_curve, False))
        want = _outputs(model, cycles)
        monkeypatch.undo()
        for g, w in zip(got, want, strict=True):
            assert np.array_equal(g, w)
    assert ahead is not solve_curve


def test_ahead_of_time_and_numba_dynamic_forces_agree_bit_for_bit(model_of):
    """The dynamic model's generalised forces, their Jacobians, the contact forces and the
    energy, at a loaded state of the paper's pair with flank deviations and damping (the
    state's velocities turn the damping on), with the driver's rim fixed and as an unknown."""
    from fuzzygear.model._dynamic_kernel import forces as jitted
    from fuzzygear.model.dynamics import DynamicSettings, build_system

    ahead, built = aot.kernel("forces")
    if not built:
        pytest.skip(NOT_BUILT)
    model = model_of(geometry__runout=0.01, geometry__tip_relief=0.01)
    sys_ = build_system(model, DynamicSettings(), 0.0, 1.0)
    still = statics.static_ste(model, cycle=[0.3])
    th1 = float(still.theta1[0])
    n = 2 * sys_.nk + 4  # the teeth, theta2 and two unknowns past them (a rim and a hub)
    rng = np.random.default_rng(1)
    q = np.zeros(n)
    q[0] = still.theta2[0]
    q[1:n - 2] = rng.normal(0.0, 1e-5, n - 3)
    v = rng.normal(0.0, 1e-2, n)
    for i1 in (-1, n - 2):
        th, om = (q[i1], v[i1]) if i1 >= 0 else (th1, 0.5)
        got, want = [], []
        for fn, out in ((ahead, got), (jitted, want)):
            Q, K, C = np.zeros(n), np.zeros((n, n)), np.zeros((n, n))
            F, kinds, dl = (np.zeros(2 * sys_.nk) for _ in range(3))
            pe = fn(q, v, th, om, sys_.geo, sys_.law, sys_.kmin, sys_.nk, True, Q, K, C, F,
                    kinds, dl, sys_.mods, i1)
            out.extend([pe, Q, K, C, F, kinds, dl])
        assert got[4].max() > 0.0  # loaded: the comparison covers the contact forces
        for g, w in zip(got, want, strict=True):
            assert np.array_equal(g, w)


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
    if not aot.kernel("solve_curve")[1]:
        pytest.skip(NOT_BUILT)
    code = ("import sys\nfrom fuzzygear.case import load_case\n"
            "from fuzzygear.solve import solve_ste\n"
            "solve_ste(load_case('examples/paper.toml'), None)\n"
            "print(sorted(m for m in ('numba', 'scipy') if m in sys.modules))")
    env = {k: v for k, v in os.environ.items() if k != "FUZZYGEAR_JIT"}
    p = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True,
                       env=env)
    assert p.returncode == 0, p.stderr
    assert p.stdout.strip() == "[]"


def test_fuzzygear_jit_forces_numba_with_the_same_numbers(model_of):
    """``FUZZYGEAR_JIT=1``: a fresh interpreter takes numba's kernel (and so imports numba)
    and gives the paper's curve bit for bit as this one's kernel does."""
    code = ("import sys\nfrom fuzzygear.case import load_case\n"
            "from fuzzygear.solve import solve_ste\n"
            "from fuzzygear.model.aot import kernel\n"
            "r = solve_ste(load_case('examples/paper.toml'), None)\n"
            "print(kernel('solve_curve')[1], 'numba' in sys.modules)\n"
            "print(r.ste_um.tolist())")
    p = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True,
                       env={**os.environ, "FUZZYGEAR_JIT": "1"})
    assert p.returncode == 0, p.stderr
    flags, values = p.stdout.strip().splitlines()
    assert flags == "False True"
    assert ast.literal_eval(values) == statics.static_ste(model_of()).ste_um.tolist()

