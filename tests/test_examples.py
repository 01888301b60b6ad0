"""The scripts in examples/ run and say what they claim."""

import re
import shutil
import subprocess
import sys

import numpy as np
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


def test_top_level_api_is_lazy_and_documented():
    # `import fuzzygear` loads no model, config or study code; each name loads on first use and
    # is the very object its module defines, with a docstring
    code = ("import sys, fuzzygear; heavy = [m for m in sys.modules if m.startswith("
            "('fuzzygear.case', 'fuzzygear.solve', 'fuzzygear.model', 'fuzzygear.study', "
            "'numpy'))]; "
            "print(heavy); from fuzzygear import static_ste, load_case, run_study; "
            "from fuzzygear.model import static_ste as s2; print(static_ste is s2)")
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert p.stdout.split() == ["[]", "True"], p.stderr
    import fuzzygear

    for name in fuzzygear.__all__:
        if name != "__version__":
            assert getattr(fuzzygear, name).__doc__, name
    with pytest.raises(AttributeError):
        fuzzygear.no_such_name  # noqa: B018


def python_blocks(path):
    """The ```python blocks of a Markdown page, in order."""
    return re.findall(r"^```python\n(.*?)^```", path.read_text(), re.S | re.M)


def run_block(code, name):
    """Run a page's Python block as a reader would, from the repository's root."""
    import os

    cwd = os.getcwd()
    os.chdir(ROOT)
    try:
        exec(compile(code, name, "exec"), {})
    finally:
        os.chdir(cwd)


API_PAGE = ROOT / "docs" / "guide" / "python.md"
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md"))]
BLOCKS = [(page, i) for page in PAGES if "_build" not in page.parts and page != API_PAGE
          for i, _ in enumerate(python_blocks(page))]


def test_docs_python_api_block_runs(capsys):
    # the Python API page's block: the top-level names on the reference case
    run_block(python_blocks(API_PAGE)[0], "docs/guide/python.md")
    out = capsys.readouterr().out
    assert "'peak_to_peak'" in out and "model.tooth.k_phi" in out


@pytest.mark.parametrize("page, index", BLOCKS,
                         ids=[f"{p.relative_to(ROOT)}:{i}" for p, i in BLOCKS])
def test_every_other_python_block_of_the_readme_and_docs_runs(page, index):
    run_block(python_blocks(page)[index], str(page.relative_to(ROOT)))


def test_flank_modifications_example(tmp_path):
    out = run_example("flank_modifications.py", tmp_path)
    factor = float(re.search(r"\(([\d.]+) x lower\)", out).group(1))
    best = float(re.search(r"is at ([\d.]+) x the design torque", out).group(1))
    assert factor > 3 and 0.8 <= best <= 1.3
    once, runout = map(float, re.search(r"once per revolution ([\d.]+) um \(the runout: "
                                        r"([\d.]+) um\)", out).groups())
    assert 0.8 * runout < once < 1.5 * runout
    for name in ("harris.png", "revolution_ste.png", "revolution_spectrum.png"):
        assert (tmp_path / name).stat().st_size > 10_000


def test_ross_mesh_example(tmp_path):
    """ROSS's Newmark response of the reference pair's geared rotors on the LTCA's stiffness:
    at 20 rad/s the mesh mode is far above the mesh frequency, so its deflection averages the
    quasi-static F / k(theta) over the mesh period (0.08 % measured; its undamped ringing
    comes and goes), and the deflection grows where the stiffness drops."""
    pytest.importorskip("ross")
    pytest.importorskip("skfem")
    out = run_example("ross_mesh.py", tmp_path)
    ross, quasi = (tuple(map(float, re.search(rf"{name} held: mean (\S+) um, peak-to-peak "
                                              r"(\S+) um", out).groups()))
                   for name in ("mesh deflection", r"F / k\(theta\)"))
    assert ross[0] == pytest.approx(quasi[0], rel=0.01)
    assert ross[1] > quasi[1] > 0.2 * quasi[0]  # the dynamic part on top of 1 / k's
    assert (tmp_path / "ross_mesh.png").stat().st_size > 10_000


def test_opentorsion_mesh_example():
    """openTorsion's first torsional frequency of the reference pair is the two-inertia
    closed form at each torque, and grows with the torque (the mesh stiffens)."""
    pytest.importorskip("opentorsion")
    pytest.importorskip("skfem")
    out = run_example("opentorsion_mesh.py")
    rows = [list(map(float, line.split())) for line in out.splitlines()
            if re.match(r"\s+\d+\.\d\s", line)]
    assert len(rows) == 3
    for _, k, kt, f, closed in rows:
        assert f == pytest.approx(closed, rel=1e-9)
        assert kt == pytest.approx(k * 1e6 * (3 * 50 * np.cos(np.radians(20)) / 2e3) ** 2,
                                   rel=2e-5)
    assert rows[0][3] < rows[1][3] < rows[2][3]
