"""The finite-element reference (gmsh + CalculiX): one coarse position and its mirror image.

The full curve and the mesh-convergence study are documented commands (docs/guide/fem.md), not
CI steps.
"""

import re
import shutil

import numpy as np
import pytest

from fuzzygear.errors import InputError

gmsh = pytest.importorskip("gmsh")
pytestmark = pytest.mark.skipif(shutil.which("ccx") is None, reason="CalculiX ccx not installed")

# 0.19 % below the finest mesh's STE at 21 s a position (the convergence table of docs/guide/fem.md)
COARSE = {"fem.contact_size": 0.1, "fem.zone_size": 1.0, "fem.far_size": 4.0,
          "fem.body_size": 8.0}


@pytest.fixture(scope="module")
def fe_case(paper_case):
    return paper_case.with_values(COARSE)


@pytest.fixture(scope="module")
def two_positions(fe_case, tmp_path_factory):
    from fuzzygear.case import build_model, fem_settings
    from fuzzygear.fem.reference import solve_position

    model = build_model(fe_case)
    settings, material = fem_settings(fe_case)
    pair = model.pair
    c = 0.3
    te_guess = 5.3e-3  # FE STE of the two-pair zone, for the mirror image's shift
    c_mirror = (pair.contact_ratio - c + te_guess / pair.base_pitch) % 1.0
    out = tmp_path_factory.mktemp("fem")
    return model, [solve_position(model, material, settings, x, out / f"p{i}")
                   for i, x in enumerate((c, c_mirror))]


def test_hub_reaction_lies_on_the_line_of_action(two_positions):
    model, (res, _) = two_positions
    aw = model.pair.operating_pressure_angle
    u = np.array([np.sin(aw), np.cos(aw)])
    for f in res["hub_reaction_N"]:
        f = np.asarray(f)
        angle = np.degrees(np.arccos(abs(f @ u) / np.linalg.norm(f)))
        assert angle < 2.0
        # and it carries the normal load W = T / rb2 at the target torque's scale
    w = model.torque / model.pair.gear.base_radius
    scale = res["target_moment"] / res["moments"][-1]
    assert np.linalg.norm(res["hub_reaction_N"][-1]) * scale == pytest.approx(w, rel=0.02)


def test_linear_in_torque_and_more_compliant_than_rigid_bodies(two_positions):
    model, (res, _) = two_positions
    k = np.array(res["moments"]) / np.array(res["betas"])
    assert k[1] == pytest.approx(k[0], rel=0.01)  # torque proportional to the rotation
    from fuzzygear.model import static_ste

    pr = static_ste(model, cycle=[res["cycle_ratio"]]).ste_um[0]
    # elastic bodies on a 20 mm bore add compliance the pseudo-rigid model does not have
    assert res["ste_um"] > pr


def test_mirror_image_positions_agree(two_positions):
    _, (a, b) = two_positions
    assert b["ste_um"] == pytest.approx(a["ste_um"], rel=0.005)
    assert a["pairs_in_contact"] == b["pairs_in_contact"] == 2  # both in the two-pair zone
    # the pair entering the mesh at one position is the pair leaving it at the other
    fa = [f for f in a["pair_force_N"] if f > 0]
    fb = [f for f in b["pair_force_N"] if f > 0]
    assert fb[::-1] == pytest.approx(fa, rel=0.01)


def test_load_steps_that_all_overshoot_still_bracket(two_positions, fe_case, tmp_path):
    """fem.step_factors whose rotations all carry more than the torque: steps are added until
    two straddle it, and the STE is the one the default steps give."""
    from fuzzygear.case import fem_settings, validate
    from fuzzygear.fem.reference import solve_position

    model, (good, _) = two_positions
    data = fe_case.model_dump()
    data["fem"]["step_factors"] = [4.0, 5.0]
    settings, material = fem_settings(validate(type(fe_case), data))
    res = solve_position(model, material, settings, good["cycle_ratio"], tmp_path / "p")
    lo, hi = res["bracket"]["moments"]
    assert lo <= res["target_moment"] <= hi and res["bracket"]["rounds"] > 1
    assert min(res["moments"]) < res["target_moment"]  # a step below the torque was added
    assert all(f >= 0 for f in res["pair_force_N"])
    assert res["ste_um"] == pytest.approx(good["ste_um"], rel=1e-3)


def test_pair_forces_carry_the_load_on_the_line_of_action(two_positions):
    model, results = two_positions
    pair = model.pair
    aw = pair.operating_pressure_angle
    normal = np.array([np.cos(aw), -np.sin(aw)])  # of the line of action
    t1 = pair.pinion.base_radius * np.array([np.cos(-aw), np.sin(-aw)])  # its pinion tangency
    for res in results:
        assert sum(res["pair_force_N"]) == pytest.approx(
            model.torque / pair.gear.base_radius, rel=0.01)
        pts = np.array([p for p in res["pair_point_mm"] if p is not None])
        assert np.abs((pts - t1) @ normal).max() < 0.02  # mm off the line of action
        assert np.linalg.norm(pts[1] - pts[0]) == pytest.approx(pair.base_pitch, rel=0.005)


def test_missing_ccx_names_the_package(monkeypatch, tmp_path):
    from fuzzygear.fem.run import ccx_path

    monkeypatch.setenv("PATH", str(tmp_path))
    monkeypatch.delenv("FUZZYGEAR_CCX", raising=False)
    with pytest.raises(InputError, match="calculix-ccx"):
        ccx_path()


def test_hertz_line_contact_with_the_same_machinery(tmp_path):
    from fuzzygear.fem.hertz import hertz_check

    r = hertz_check(tmp_path, radius=10.0, half_width=0.5, size_contact=0.5 / 12)
    assert r.a_fe == pytest.approx(r.a_hertz, rel=0.02)
    assert r.p0_fe == pytest.approx(r.p0_hertz, rel=0.02)
    # CalculiX's nodal pressures carry the reaction force and follow the ellipse
    assert r.force_pressure == pytest.approx(r.force, rel=0.01)
    assert r.profile_rms < 0.05


def test_unequal_pair_position(paper_case, tmp_path):
    """z 31/50: the tooth numbering, placement and contact surfaces hold for unequal gears."""
    from fuzzygear.case import build_model, fem_settings
    from fuzzygear.fem.reference import solve_position
    from fuzzygear.model import static_ste

    case = paper_case.with_values({**COARSE, "geometry.pinion.teeth": 31,
                                   "geometry.centre_distance": 121.5,
                                   "geometry.pinion.tip_diameter": 99.0,
                                   "geometry.pinion.root_diameter": 84.0})
    model = build_model(case)
    settings, material = fem_settings(case)
    res = solve_position(model, material, settings, 0.3, tmp_path / "p")
    pair = model.pair
    assert res["pairs_in_contact"] == 2
    assert sum(res["pair_force_N"]) == pytest.approx(model.torque / pair.gear.base_radius,
                                                     rel=0.01)
    pts = np.array([p for p in res["pair_point_mm"] if p is not None])
    assert np.linalg.norm(pts[1] - pts[0]) == pytest.approx(pair.base_pitch, rel=0.005)
    assert res["ste_um"] > static_ste(model, cycle=[0.3]).ste_um[0]


def test_failed_position_is_recorded_and_retried(tmp_path):
    """A position whose CalculiX run fails is left out of fem_ste.csv with its error, the other
    positions go on, and the same command run again computes only the failed one."""
    import csv
    import os
    import subprocess
    import sys

    from .conftest import PAPER

    text = PAPER.read_text()
    coarsest = {**COARSE, "fem.contact_size": 0.3, "fem.zone_size": 1.5}  # bookkeeping only
    for key, value in coarsest.items():
        name = key.split(".")[1]
        text = re.sub(rf"^{name} = \S+", f"{name} = {value}", text, flags=re.M)
    cfg = tmp_path / "case.toml"
    cfg.write_text(text)
    fake = tmp_path / "ccx"
    fake.write_text(f'#!/bin/sh\ncase "$PWD" in *pos_001*) echo "*ERROR in fake"; exit 3;; esac\n'
                    f'exec {shutil.which("ccx")} "$@"\n')
    fake.chmod(0o755)
    out = tmp_path / "fem"

    def fem(ccx):
        return subprocess.run([sys.executable, "-m", "fuzzygear.cli", "fem", str(cfg), "--out",
                               str(out), "--positions", "2"], capture_output=True, text=True,
                              env=dict(os.environ, FUZZYGEAR_CCX=ccx), timeout=600)

    p = fem(str(fake))
    assert p.returncode == 0, p.stderr
    assert "1 positions failed" in p.stdout
    assert "ccx failed" in (out / "pos_001_0.5000" / "error.txt").read_text()
    rows = list(csv.DictReader((out / "fem_ste.csv").open()))
    assert [float(r["cycle_ratio"]) for r in rows] == [0.0]
    first = (out / "pos_000_0.0000" / "result.json").stat().st_mtime_ns
    p = fem(shutil.which("ccx"))
    assert p.returncode == 0 and "positions failed" not in p.stdout, p.stdout
    assert len(list(csv.DictReader((out / "fem_ste.csv").open()))) == 2
    assert (out / "pos_000_0.0000" / "result.json").stat().st_mtime_ns == first  # reused
    assert not (out / "pos_001_0.5000" / "error.txt").exists()


def test_a_fuzzy_study_of_the_fe_model(tmp_path, fe_case):
    # solver.kind = "fem": the study evaluates the FE STE at fem.study_positions, with fuzzy
    # values the FE has (E, torque); the adaptive scheme needs 9 FE runs for one level
    import xarray as xr

    from fuzzygear.case import build_model, fem_settings
    from fuzzygear.fem.reference import solve_position

    from .conftest import PAPER
    from .test_study import cli

    text = PAPER.read_text()
    head, rest = text.split("[fuzzy]", 1)
    # the mesh of the docs' convergence table at 11 s a position (2.3 % below the finest)
    head = head.replace('kind = "static"', 'kind = "fem"', 1).replace(
        "contact_size = 0.04", "contact_size = 0.3").replace(
        "zone_size = 0.5 ", "zone_size = 1.5 ").replace(
        "positions = 16\n", "positions = 16\nstudy_positions = [0.3]\n")
    assert 'kind = "fem"' in head and "study_positions" in head
    study = ('[fuzzy]\nlevels = 1\nscheme = "adaptive"\n'
             '[fuzzy.parameters."material.E"]\nvalues = [196000.0, 206000.0, 216000.0]\n'
             '[fuzzy.parameters."load.torque"]\nvalues = [9.0e4, 1.0e5, 1.1e5]\n'
             '[study]\nmembership_at = [0.3]\nreport_positions = [0.3]\n')
    cfg = tmp_path / "fe_study.toml"
    cfg.write_text(head + study)
    out = tmp_path / "out"

    def run():
        return cli("study", cfg, "--out", out, "--workers", "2", "--quiet", timeout=1800)

    p = run()
    assert p.returncode == 0, p.stderr
    ds = xr.open_dataset(out / "study.nc")
    assert ds.sizes["run"] == 9 and ds.sizes["position"] == 1
    # the modal run is the FE at the modal values
    case = fe_case.with_values({"fem.contact_size": 0.3, "fem.zone_size": 1.5})
    model = build_model(case)
    settings, material = fem_settings(case)
    direct = solve_position(model, material, settings, 0.3, tmp_path / "direct")["ste_um"]
    assert float(ds.lower_um[-1, 0]) == pytest.approx(direct, rel=1e-9)
    # stiffer and lighter-loaded is lower: the support's ends are the corners (E high, T low)
    # and (E low, T high), and the STE is about proportional to T / E
    lo, up = float(ds.lower_um[0, 0]), float(ds.upper_um[0, 0])
    assert lo == pytest.approx(direct * (0.9 / (216 / 206)), rel=0.02)
    assert up == pytest.approx(direct * (1.1 / (196 / 206)), rel=0.02)
    assert run().returncode == 0  # resumed from the run log: nothing to run
