"""The scripts in examples/ run and say what they claim."""

import re
import shutil
import subprocess
import sys

import pytest

from .conftest import ROOT

EXAMPLES = ROOT / "examples"


def run_example(name, *args):
    p = subprocess.run([sys.executable, str(EXAMPLES / name), *map(str, args)],
                       capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    return p.stdout


def test_fuzzy_engine_example_support_is_the_closed_form():
    out = run_example("fuzzy_any_model.py")
    support = re.search(r"0\.00\s+(\S+)\s+(\S+)", out).groups()
    closed = re.search(r"closed form at the support: \[(\S+), (\S+)\]", out).groups()
    assert support == closed


def test_ste_api_example(tmp_path):
    out = run_example("ste_api.py", tmp_path)
    mean = float(re.search(r"STE mean (\S+) um", out).group(1))
    soft = float(re.search(r"k_phi = 0.8e7 N mm/rad: mean (\S+) um", out).group(1))
    assert soft > mean > 0
    assert (tmp_path / "ste.png").exists() and (tmp_path / "load_sharing.png").exists()


@pytest.mark.skipif(shutil.which("ccx") is None, reason="CalculiX ccx not installed")
def test_fem_position_example(tmp_path):
    pytest.importorskip("gmsh")
    out = run_example("fem_position.py", 0.4, tmp_path)
    fe, pr = (float(v) for v in re.search(r"FE STE (\S+) um .* MUBOCO-PR (\S+) um", out).groups())
    assert fe > pr > 0  # the FE bodies and teeth are more compliant
    forces = [float(v) for v in re.findall(r"pair -?\d+: FE (\S+) N", out)]
    assert len(forces) == 2  # two pairs in contact at c = 0.4
