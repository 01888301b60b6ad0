"""The command line: outputs, and one-line refusals with exit code 2."""

import csv
import subprocess
import sys

import numpy as np
import pytest

from .conftest import PAPER


def run(*args):
    return subprocess.run([sys.executable, "-m", "fuzzygear.cli", *map(str, args)],
                          capture_output=True, text=True, timeout=300)


def test_ste_writes_csv_png_and_summary(tmp_path):
    p = run("ste", PAPER, "--out", tmp_path)
    assert p.returncode == 0, p.stderr
    rows = list(csv.DictReader((tmp_path / "ste.csv").open()))
    assert len(rows) == 64
    assert {"cycle_ratio", "ste_um", "pairs_in_contact"} <= set(rows[0])
    ste = np.array([float(r["ste_um"]) for r in rows])
    assert (tmp_path / "ste.png").stat().st_size > 10_000
    assert f"{ste.mean():.4f}" in p.stdout and f"{np.ptp(ste):.4f}" in p.stdout


def test_params_prints_hertz_value():
    p = run("params", PAPER)
    assert p.returncode == 0, p.stderr
    khz = np.pi * 206000 * 20 / (4 * (1 - 0.3**2))
    assert f"{khz:.4e}" in p.stdout


BAD = [
    ("module = 3.0", "module = -3.0", "geometry.module"),
    ("k_phi = 1.15e7 ", "k_phi = 1.15e7\nk_phii = 1.0", "model.tooth.k_phii: unknown key"),
    ("tip_diameter = 156.0", "tip_diameter = 140.0", "base circle"),
    ("tip_diameter = 156.0", "tip_diameter = 151.5", "contact ratio"),
    ("centre_distance = 150.0", "centre_distance = 149.9", "jam"),
    ("positions = 64", "positions = 1", "solver.positions"),
    ('driver = "pinion"', 'driver = "both"', "load.driver"),
]


@pytest.mark.parametrize("old,new,message", BAD)
def test_bad_config_one_line_exit_2(tmp_path, old, new, message):
    text = PAPER.read_text()
    assert old in text
    cfg = tmp_path / "bad.toml"
    cfg.write_text(text.replace(old, new, 1))
    p = run("ste", cfg, "--out", tmp_path / "o")
    assert p.returncode == 2
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and message in lines[0], p.stderr
    assert "Traceback" not in p.stderr


def test_dynamic_solver_writes_time_histories(tmp_path):
    p = run("ste", PAPER, "--out", tmp_path, "--solver", "dynamic")
    assert p.returncode == 0, p.stderr
    rows = list(csv.DictReader((tmp_path / "dynamic.csv").open()))
    assert {"time_s", "theta1_rad", "omega1_rad_s", "ste_um"} <= set(rows[0])
    assert float(rows[-1]["omega1_rad_s"]) == pytest.approx(0.1)
    # the load torque on its cubic ramp: 0 at the start, the config's 1e5 N mm at the end
    torque = [float(r["load_torque_Nmm"]) for r in rows]
    assert torque[0] == 0 and torque[-1] == pytest.approx(1e5) and min(np.diff(torque)) >= 0
    assert (tmp_path / "dynamic.png").stat().st_size > 10_000
    static = run("ste", PAPER, "--out", tmp_path / "s")
    a = np.array([float(r["ste_um"]) for r in csv.DictReader((tmp_path / "ste.csv").open())])
    b = np.array([float(r["ste_um"])
                  for r in csv.DictReader((tmp_path / "s" / "ste.csv").open())])
    assert static.returncode == 0 and np.allclose(a, b, rtol=1e-3)


def test_sweep_command(tmp_path):
    p = run("sweep", PAPER, "--speeds", "300,420", "--settle", "3", "--max-settle", "7",
            "--read", "1", "--out", tmp_path, "--method", "settle")
    assert p.returncode == 0, p.stderr
    rows = list(csv.DictReader((tmp_path / "sweep.csv").open()))
    assert len(rows) == 2 and float(rows[1]["dte_rms_um"]) > float(rows[0]["dte_rms_um"])
    # the largest DTE at the range's end: the peak may lie beyond, and the user is told
    assert "warning: the largest DTE is at the highest speed" in p.stderr
    # at least --settle cycles settled, at most --max-settle
    assert all(3 <= int(r["settled_cycles"]) <= 7 for r in rows)
    assert run("sweep", PAPER, "--speeds", "fast", "--out", tmp_path).returncode == 2
    bad = run("sweep", PAPER, "--settle", "5", "--max-settle", "3", "--out", tmp_path)
    assert bad.returncode == 2 and bad.stderr.count("\n") == 1 and "--max-settle" in bad.stderr
    bad = run("sweep", PAPER, "--method", "shooting", "--out", tmp_path)
    assert bad.returncode == 2 and bad.stderr.count("\n") == 1 and "--method" in bad.stderr


@pytest.mark.parametrize("command", ["study", "ste", "sweep", "fem", "validate", "mesh"])
def test_help_reads_right(command):
    p = run(command, "--help")
    assert p.returncode == 0, p.stderr
    assert "<bool>" not in p.stdout and "{config}" not in p.stdout
    if command == "study":
        assert "(case + [fuzzy])" in p.stdout


def test_piped_output_does_not_wrap(tmp_path):
    # stdout is a pipe here: a row of the params table is one line, not cells four lines tall
    p = run("params", PAPER)
    lines = p.stdout.splitlines()
    row = [ln for ln in lines if ln.startswith("tooth compliance at mid-path")]
    assert len(row) == 1 and "potential energy, Sainsot 2004" in row[0]
    p = run("ste", PAPER, "--out", tmp_path)
    assert any(ln.startswith("STE over one mesh cycle")
               and ln.endswith("N mm; MUBOCO-PR, quasi-static)")
               for ln in p.stdout.splitlines())


def test_docs_config_reference_is_the_schema():
    # every schema key has a unit and a meaning (keys.key_rows raises otherwise), and the docs'
    # config reference is the generated table: its page holds the markers and no pasted table,
    # and the build (docs/conf.py, as each page is read) puts the schema's table between them
    import runpy
    from pathlib import Path

    from fuzzygear.case.keys import markdown

    docs = Path(__file__).parents[1] / "docs"
    conf = runpy.run_path(str(docs / "conf.py"))
    page = (docs / "guide" / "config.md").read_text()
    start, end = conf["KEYS_START"], conf["KEYS_END"]
    assert page.count(start) == page.count(end) == 1
    assert page.split(start)[1].split(end)[0].strip() == ""  # generated, never pasted
    block = conf["insert_keys"](page).split(start + "\n")[1].split("\n" + end)[0]
    assert block == markdown()
    for key in ("`dynamics.speed`", "`fem.penalty`", "`fuzzy.levels`", "`study.membership_at`"):
        assert key in block


def test_harris_command_and_its_refusals(tmp_path):
    p = run("harris", PAPER, "--torques", "5e4:1.5e5:3", "--relief", "0,0.003", "--out",
            tmp_path)
    assert p.returncode == 0, p.stderr
    rows = list(csv.DictReader((tmp_path / "harris.csv").open()))
    assert len(rows) == 6 and (tmp_path / "harris.png").stat().st_size > 10_000
    pp = {(float(r["tip_relief_mm"]), float(r["torque_Nmm"])): float(r["ste_pp_um"])
          for r in rows}
    assert pp[(0.003, 1e5)] < pp[(0.0, 1e5)] / 3
    for args, key in ((("--torques", "-1,2", "--relief", "0"), "--torques"),
                      (("--torques", "1e5", "--relief", "-0.001"), "--relief")):
        bad = run("harris", PAPER, *args, "--out", tmp_path / "x")
        assert bad.returncode == 2 and key in bad.stderr and len(bad.stderr.splitlines()) == 1


def test_ste_over_a_revolution_writes_rotation_teeth_and_spectrum(tmp_path):
    text = PAPER.read_text().replace("positions = 64", 'positions = 16\ncycles = 3', 1)
    cfg = tmp_path / "rev.toml"
    cfg.write_text(text)
    p = run("ste", cfg, "--out", tmp_path)
    assert p.returncode == 0, p.stderr
    rows = list(csv.DictReader((tmp_path / "ste.csv").open()))
    assert len(rows) == 48 and "over 3 mesh cycles" in p.stdout
    rot = [float(r["driver_rotation_deg"]) for r in rows]
    assert rot[16] == pytest.approx(360 / 50)  # one mesh cycle is one pitch of the driver
    # the teeth in contact: pair 0 of cycle 1 is tooth 1 of both gears
    assert "1/1" in rows[16]["teeth_in_contact"].split()
    assert (tmp_path / "ste_spectrum.png").stat().st_size > 10_000
