"""The mesh law's band from a fuzzy study (``fuzzygear mesh STUDY --fuzzy``,
``analysis.meshlaw_fuzzy``) on the small pair of test_ltca.py (16 positions, 5 torques, the
reduced scheme at one level: three runs): its intervals are the solver's own numbers at the
support's ends computed here without the study, the crisp level is the crisp command's, a rerun
resumes from the run log; and the mesh command's bad input, one line naming the key, exit 2."""

import csv
from dataclasses import replace

import numpy as np
import pytest
from typer.testing import CliRunner

from fuzzygear.cli import app

from .test_ltca import SMALL, isolated_cache  # noqa: F401 (the fixture)

pytest.importorskip("skfem")

TORQUES = np.linspace(1e4, 5e4, 5)  # N mm: SMALL's load, 3e4, among them
E_ENDS = (196000.0, 216000.0)  # MPa, the fuzzy modulus' support
FUZZY_E = """
[fuzzy]
levels = 1
scheme = "reduced"

[fuzzy.parameters."material.E"]
values = [196000.0, 206000.0, 216000.0]
"""


def invoke(*args):
    return CliRunner().invoke(app, [str(a) for a in args])


@pytest.fixture(scope="module")
def study(tmp_path_factory, isolated_cache):  # noqa: F811
    path = tmp_path_factory.mktemp("study") / "small_study.toml"
    path.write_text(SMALL + FUZZY_E)
    return path


@pytest.fixture(scope="module")
def banded(study, tmp_path_factory):
    out = tmp_path_factory.mktemp("band") / "out"
    r = invoke("mesh", study, "--fuzzy", "--torques", "1e4:5e4:5", "--positions", 16,
               "--workers", 1, "--quiet", "--out", out)
    assert r.exit_code == 0, r.output
    rows = list(csv.DictReader((out / "fuzzy_mesh.csv").open()))
    return out, r, rows


def _by_hand(study, e):
    """(mean stiffness, local stiffness (16,), the LTCA's own TE (16,)) at the case's torque
    with E = ``e``: the law of ``mesh_law`` and the curve of ``ltca_ste``, no study."""
    from fuzzygear.analysis.meshlaw import case_stiffness, mesh_law
    from fuzzygear.case import load_case, ltca_model
    from fuzzygear.ltca import ltca_ste

    case = load_case(study).with_values({"material.E": e})
    k = case_stiffness(mesh_law(case, TORQUES, 16))
    te = ltca_ste(replace(ltca_model(case), torque=3e4), 16).ste_um
    return k.mean(), k, te


def _column(rows, name, mu):
    return np.array([float(r[name]) for r in rows if float(r["mu"]) == mu])


def test_the_band_is_the_solver_s_numbers_at_the_support_s_ends(study, banded):
    """Level 0 of the reduced scheme with one parameter: each interval is the range of the
    three runs (the support's ends and the crisp modulus), here computed without the study, to
    the CSV's 10 digits; the crisp TE is the LTCA's own curve at the case's torque (the table
    holds it: the law passes through its points); a stiffer material, a stiffer mesh, by about
    its ratio (the Hertzian part is not linear in 1/E)."""
    _, _, rows = banded
    runs = [_by_hand(study, e) for e in (E_ENDS[0], 206000.0, E_ENDS[1])]
    for q, (name, j) in {"mean": ("mean_stiffness", 0), "local": ("stiffness", 1),
                         "te": ("te", 2)}.items():
        vals = np.array([np.broadcast_to(r[j], (16,)) for r in runs])
        unit = "um" if name == "te" else "N_per_um"
        lo, up = (_column(rows, f"{name}_{s}_{unit}", 0.0) for s in ("lower", "upper"))
        assert lo == pytest.approx(vals.min(axis=0), rel=1e-9), q
        assert up == pytest.approx(vals.max(axis=0), rel=1e-9), q
        assert _column(rows, f"{name}_lower_{unit}", 1.0) == pytest.approx(vals[1], rel=1e-9)
    soft, stiff = runs[0][0], runs[2][0]
    assert 1.0 < stiff / soft < 1.03 * E_ENDS[1] / E_ENDS[0]
    assert np.all(runs[0][2] > runs[2][2])  # the softer pair's TE is the larger everywhere


def test_the_band_s_files_and_lines(study, banded, tmp_path):
    """The netCDF holds the CSV's numbers with units, the figure is drawn, the printed crisp
    mean is the crisp command's (``mesh --no-coast`` on the same table), and a rerun
    evaluates nothing."""
    import xarray as xr

    out, r, rows = banded
    with xr.open_dataset(out / "fuzzy_mesh.nc") as ds:
        assert ds["stiffness_lower"].dims == ("mu", "cycle_ratio")
        assert ds["stiffness_lower"].attrs["units"] == "N/um"
        assert ds["te_upper"].attrs["units"] == "um"
        assert ds["torque"].attrs["units"] == "N mm"
        assert ds["te_upper"].values[0] == pytest.approx(
            _column(rows, "te_upper_um", 0.0), rel=1e-9)
        assert ds.attrs["case_torque_Nmm"] == 3e4 and ds.attrs["evaluations"] == 3
    assert (out / "fuzzy_mesh.png").stat().st_size > 10_000
    assert (out / "runlog.sqlite").is_file()
    assert "3 evaluations run now, 0 reused" in r.stdout
    crisp = invoke("mesh", study, "--torques", "1e4:5e4:5", "--positions", 16, "--no-coast",
                   "--out", tmp_path / "crisp")
    assert crisp.exit_code == 0, crisp.output
    mean = crisp.stdout.split("mean ")[1].split(" N/µm")[0]
    assert f"crisp {mean} N/µm" in r.stdout, (crisp.stdout, r.stdout)
    again = invoke("mesh", study, "--fuzzy", "--torques", "1e4:5e4:5", "--positions", 16,
                   "--workers", 1, "--quiet", "--out", out)
    assert again.exit_code == 0, again.output
    assert "0 evaluations run now, 3 reused" in again.stdout


def test_a_table_of_another_law_is_not_taken_from_the_run_log(study, banded, tmp_path):
    """The run log of one table is not another's (the fingerprint holds the torques): refused
    in one line naming --out; --new starts the new study there."""
    import shutil

    out = tmp_path / "copy"
    shutil.copytree(banded[0], out)
    args = ("mesh", study, "--fuzzy", "--torques", "1e4:5e4:3", "--positions", 16,
            "--workers", 1, "--quiet", "--out", out)
    _one_line(invoke(*args), f"--out: {out} holds the run log of a different study")
    r = invoke(*args, "--new")
    assert r.exit_code == 0 and "3 evaluations run now, 0 reused" in r.stdout, r.output


def _one_line(r, words):
    assert r.exit_code == 2, r.output
    lines = r.output.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"error: {words}"), r.output


@pytest.fixture(scope="module")
def folder(tmp_path_factory, isolated_cache):  # noqa: F811
    return tmp_path_factory.mktemp("bad")


def _write(folder, name, text):
    path = folder / name
    path.write_text(text)
    return path


def test_a_fuzzy_load_the_table_does_not_hold_is_refused(folder):
    """Each run's load must lie in the table: a fuzzy load.torque whose support reaches past
    the torques is refused before any run, naming --torques and the key."""
    text = SMALL + """
[fuzzy]
levels = 1
scheme = "reduced"
[fuzzy.parameters."load.torque"]
values = [2.0e4, 3.0e4, 6.0e4]
"""
    out = folder / "o1"
    r = invoke("mesh", _write(folder, "load.toml", text), "--fuzzy", "--torques", "1e4:5e4:5",
               "--workers", 1, "--out", out)
    _one_line(r, "--torques: the table must contain the case's load (60000 N mm")
    assert "fuzzy.parameters.load.torque" in r.output
    assert not out.exists()


@pytest.mark.parametrize("args, words", [
    (("--fuzzy", "--coast"), "--coast: a fuzzy mesh law's band is at the case's torque"),
    (("--workers", 2), "--workers: only with --fuzzy"),
])
def test_options_that_do_not_go_together_are_refused(study, folder, args, words):
    r = invoke("mesh", study, "--torques", "1e4:5e4:5", *args, "--out", folder / "o2")
    _one_line(r, words)


def test_a_study_the_solver_cannot_vary_is_refused(folder):
    """A fuzzy key the LTCA does not read (k_phi is MUBOCO-PR's), a case file without
    [fuzzy]: one line naming the key, before any run."""
    text = SMALL.replace('k_phi = "analytic"', "k_phi = 1.0e7") + """
[fuzzy]
[fuzzy.parameters."model.tooth.k_phi"]
values = [0.9e7, 1.0e7, 1.1e7]
"""
    r = invoke("mesh", _write(folder, "kphi.toml", text), "--fuzzy", "--torques", "1e4:5e4:5",
               "--out", folder / "o3")
    _one_line(r, "fuzzy.parameters.model.tooth.k_phi: the loaded tooth contact analysis")
    r = invoke("mesh", _write(folder, "case.toml", SMALL), "--fuzzy", "--torques", "1e4:5e4:5",
               "--out", folder / "o4")
    _one_line(r, "fuzzy: missing")


def test_a_table_without_the_case_s_flank_is_refused(folder):
    """A reversed load (the back flanks carry it) and --no-coast: the table has no torque on
    the case's flank, refused naming --torques."""
    path = _write(folder, "coast.toml", SMALL.replace("torque = 3.0e4", "torque = -3.0e4"))
    r = invoke("mesh", path, "--torques", "1e4:5e4:5", "--no-coast", "--out", folder / "o5")
    _one_line(r, "--torques: 0 torques on the coast flank: give at least 3")


def test_a_bad_table_s_negative_stiffness_is_refused_through_the_command(folder, monkeypatch):
    """A solver whose TE falls with the load at one position (a bad table: a stiffness there
    not positive): the command refuses it in one line naming --torques, the flank and the
    cycle ratio, and writes nothing."""
    import fuzzygear.ltca as ltca

    real = ltca.ltca_ste

    def bent(model, positions=64, cycle=None):
        res = real(model, positions, cycle=cycle)
        at = res.cycle_ratio == 3 / 16  # position 3 of 16, wherever it is in the solve
        if abs(model.torque - 4e4) < 1 and at.any():  # below the 3e4 point's TE there
            te = res.te.copy()  # mm
            te[at] = real(replace(model, torque=2e4), positions, cycle=res.cycle_ratio[at]).te
            res = replace(res, te=te)
        return res

    monkeypatch.setattr(ltca, "ltca_ste", bent)
    out = folder / "o6"
    r = invoke("mesh", _write(folder, "small.toml", SMALL), "--torques", "1e4:5e4:5",
               "--positions", 16, "--no-coast", "--out", out)
    _one_line(r, "--torques: the drive flank's law at cycle ratio 0.1875 is not monotone: its "
                 "deflection does not grow with the load")
    assert not out.exists()


def test_the_band_by_muboco_pr(tmp_path):
    """--solver static: the study's keys are MUBOCO-PR's (k_phi, relative to its analytic
    value); the band's ends are its laws at the support's ends and its crisp TE the
    quasi-static solver's own curve at the case's torque; a stiffer joint, a stiffer mesh."""
    from fuzzygear.analysis.meshlaw import case_stiffness, mesh_law
    from fuzzygear.case import build_model, load_case
    from fuzzygear.model import static_ste

    path = tmp_path / "static.toml"
    path.write_text(SMALL + """
[fuzzy]
levels = 1
scheme = "reduced"
[fuzzy.parameters."model.tooth.k_phi"]
relative = [0.8, 1.0, 1.2]
""")
    out = tmp_path / "out"
    r = invoke("mesh", path, "--fuzzy", "--solver", "static", "--torques", "1e4:5e4:5",
               "--positions", 16, "--workers", 1, "--quiet", "--out", out)
    assert r.exit_code == 0, r.output
    rows = list(csv.DictReader((out / "fuzzy_mesh.csv").open()))
    case = load_case(path)
    k_phi = build_model(case).tooth.k_phi
    means = [case_stiffness(mesh_law(case.with_values({"model.tooth.k_phi": f * k_phi}),
                                     TORQUES, 16, "static")).mean() for f in (0.8, 1.2)]
    assert means[1] > means[0]
    lo, up = (_column(rows, f"mean_stiffness_{s}_N_per_um", 0.0)[0] for s in ("lower", "upper"))
    assert (lo, up) == pytest.approx(tuple(means), rel=1e-9)
    s = static_ste(build_model(case), 16)
    assert _column(rows, "te_lower_um", 1.0) == pytest.approx(s.ste_um, rel=1e-6)
