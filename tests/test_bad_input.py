"""Every bad input is refused with one line naming the key or file, exit code 2, nothing left
behind: a corpus of broken configs, files and output folders."""

import pytest
from typer.testing import CliRunner

from fuzzygear.cli import app

from .conftest import PAPER

TEXT = PAPER.read_text()


def edit(old, new):
    assert old in TEXT, old
    return TEXT.replace(old, new, 1)


def add(section, line):
    return edit(f"[{section}]", f"[{section}]\n{line}")


# (config text, the key or words the one-line error must name)
CASES = {
    "negative module": (edit("module = 3.0", "module = -3.0"), "geometry.module"),
    "tip below base circle": (edit("tip_diameter = 156.0", "tip_diameter = 140.0"),
                              "tip_diameter"),
    "root above tip": (edit("root_diameter = 141.0", "root_diameter = 157.0"),
                       "root_diameter"),
    "contact ratio below 1": (edit("tip_diameter = 156.0", "tip_diameter = 151.0"),
                              "contact ratio"),
    "too few teeth": (edit("teeth = 50", "teeth = 5"), "geometry.teeth"),
    "unknown key": (add("geometry", "modul = 3.0"), "geometry.modul: unknown key"),
    "unknown section": (TEXT + "\n[solvr]\npositions = 3\n", "solvr: unknown key"),
    "nan profile shift": (add("geometry", "profile_shift = nan"), "geometry.profile_shift"),
    "inf T0": (edit("T0 = 0.0", "T0 = inf"), "model.tooth.T0"),
    "nan phi0": (edit("phi0 = 0.0", "phi0 = nan"), "model.tooth.phi0"),
    "inf joint angle": (add("model.tooth", "joint_angle = -inf"), "model.tooth.joint_angle"),
    "nan torque": (edit("torque = 1.0e5", "torque = nan"), "load.torque"),
    "nan xtol": (add("solver", "xtol = nan"), "solver.xtol"),
    "inf k_con": (edit("k_con = 3.48e6", "k_con = inf"), "model.contact.k_con"),
    "string for a number": (edit("module = 3.0", 'module = "3.0"'), "geometry.module"),
    "boolean for a length": (edit("face_width = 20.0", "face_width = true"),
                             "geometry.face_width"),
    "float for an integer": (edit("positions = 64", "positions = 64.0"), "solver.positions"),
    "float teeth per gear": (add("geometry.pinion", "teeth = 50.5")
                             if "[geometry.pinion]" in TEXT else
                             edit("[model.tooth]", "[geometry.pinion]\nteeth = 50.5\n\n"
                                                   "[model.tooth]"), "geometry.pinion.teeth"),
    "word for k_phi": (edit("k_phi = 1.15e7 ", 'k_phi = "stiff" '), "model.tooth.k_phi"),
    "negative k_phi": (edit("k_phi = 1.15e7 ", "k_phi = -1.0 "), "model.tooth.k_phi"),
    "nu of 0.5": (edit("nu = 0.3", "nu = 0.5"), "material.nu"),
    "zero E": (edit("E = 206000.0", "E = 0.0"), "material.E"),
    "negative backlash": (edit("backlash = 0.07", "backlash = -0.07"), "geometry.backlash"),
    "gears apart": (edit("centre_distance = 150.0", "centre_distance = 200.0"),
                    "centre_distance"),
    "pressure angle 50": (edit("pressure_angle_deg = 20.0", "pressure_angle_deg = 50.0"),
                          "geometry.pressure_angle_deg"),
    "unknown driver": (edit('driver = "pinion"', 'driver = "both"'), "load.driver"),
    "short ramp": (edit("speed_ramp = [0.0, 0.5]", "speed_ramp = [0.5]"),
                   "dynamics.speed_ramp"),
    "decreasing FE steps": (edit("step_factors = [2.0, 3.0]", "step_factors = [3.0, 2.0]"),
                            "fem.step_factors"),
    "old dynamics bore key": (add("dynamics", "bore_radius = 20.0"),
                              "dynamics.bore_radius: moved"),
    "old fem bore key": (add("fem", "bore_radius = 20.0"), "fem.bore_radius: moved"),
    "bore outside root": (edit("bore_radius = 20.0 ", "bore_radius = 75.0 "),
                          "geometry.bore_radius"),
    "negative body stiffness": (add("model.body", "k_gear = -1.0"), "model.body.k_gear"),
    "per-gear tip below base": (edit("[model.tooth]", "[geometry.gear]\ntip_diameter = 140.0\n"
                                                      "\n[model.tooth]"),
                                "geometry.gear.tip_diameter"),
    "solver kind": (edit('kind = "static"', 'kind = "quasi"'), "solver.kind"),
    # a study's FE evaluation: `fuzzygear ste` would have run CalculiX, then failed on its array
    "FE kind for ste": (edit('kind = "static"', 'kind = "fem"'), "fuzzygear fem CONFIG"),
}

STUDY = {
    "nan report position": (edit("report_positions = [0.0, 0.2, 0.5, 0.8, 0.9]",
                                 "report_positions = [0.0, nan]"), "study.report_positions"),
    "zero levels": (edit("levels = 6 ", "levels = 0 "), "fuzzy.levels"),
    "unknown scheme": (edit('scheme = "grid"', 'scheme = "magic"'), "fuzzy.scheme"),
    "lower above modal": (edit("values = [0.80e7, 1.15e7, 1.50e7]",
                               "values = [1.20e7, 1.15e7, 1.50e7]"),
                          "fuzzy.parameters.model.tooth.k_phi"),
    "zero-width support": (edit("values = [0.80e7, 1.15e7, 1.50e7]",
                                "values = [1.15e7, 1.15e7, 1.15e7]"), "zero width"),
    "crisp value off the modal": (edit("values = [0.80e7, 1.15e7, 1.50e7]",
                                       "values = [0.80e7, 1.25e7, 1.50e7]"),
                                  "crisp value model.tooth.k_phi"),
    "string fuzzy values": (edit("values = [0.80e7, 1.15e7, 1.50e7]",
                                 'values = ["0.8e7", 1.15e7, 1.50e7]'),
                            "fuzzy.parameters.model.tooth.k_phi.values"),
    "gear error in a study": (edit("module = 3.0", "module = -3.0"), "geometry.module"),
    "gear tip error in a study": (edit("tip_diameter = 156.0", "tip_diameter = 140.0"),
                                  "geometry.pinion.tip_diameter"),
    "unknown fuzzy key": (edit('scheme = "grid"', 'scheme = "grid"\npoint = 3'),
                          "fuzzy.point: unknown key"),
}


def invoke(*args):
    return CliRunner().invoke(app, [str(a) for a in args])


def refused(result, words):
    assert result.exit_code == 2, (result.exit_code, result.output, result.exception)
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and words in lines[0], result.stderr
    assert "Traceback" not in result.output


@pytest.mark.parametrize("name", sorted(CASES))
def test_bad_case_config(tmp_path, name):
    text, words = CASES[name]
    cfg = tmp_path / "bad.toml"
    cfg.write_text(text)
    out = tmp_path / "out"
    refused(invoke("ste", cfg, "--out", out), words)
    assert not out.exists()  # nothing left behind


@pytest.mark.parametrize("name", sorted(STUDY))
def test_bad_study_config(tmp_path, name):
    text, words = STUDY[name]
    cfg = tmp_path / "bad.toml"
    cfg.write_text(text)
    out = tmp_path / "out"
    refused(invoke("study", cfg, "--out", out, "--quiet"), words)
    assert not (out / "runlog.sqlite").exists()


@pytest.mark.parametrize("kind", ["directory", "latin-1", "binary", "deep", "missing",
                                  "not toml"])
def test_bad_config_file(tmp_path, kind):
    cfg = tmp_path / "c.toml"
    if kind == "directory":
        cfg.mkdir()
        words = "is a directory"
    elif kind == "latin-1":
        cfg.write_bytes(TEXT.replace("Valentini", "Val\u00e9ntini").encode("latin-1"))
        words = "not UTF-8"
    elif kind == "binary":
        cfg.write_bytes(b"\x00\x01\x02PNG\x00" * 50)
        words = "binary"
    elif kind == "deep":
        cfg.write_text("a = " + "[" * 100000 + "]" * 100000 + "\n")
        words = "nests too deeply"
    elif kind == "missing":
        words = "no such config file"
    else:
        cfg.write_text("[geometry\nmodule = 3\n")
        words = "not valid TOML"
    for cmd in (("ste", cfg, "--out", tmp_path / "o"), ("study", cfg, "--out", tmp_path / "o"),
                ("params", cfg)):
        refused(invoke(*cmd), words)


def test_bad_output_folders(tmp_path):
    cfg = tmp_path / "s.toml"
    cfg.write_text(TEXT)
    afile = tmp_path / "file"
    afile.write_text("x")
    refused(invoke("study", cfg, "--out", afile, "--quiet"), "is a file")
    refused(invoke("study", cfg, "--out", afile / "sub", "--quiet"), "lies under a file")


@pytest.mark.parametrize("damage", [b"", b"SQLite format 3\x00" + b"\x07" * 3000,
                                    b"just some text\n" * 40])
def test_damaged_run_log_is_refused_until_new(tmp_path, damage):
    cfg = tmp_path / "s.toml"
    cfg.write_text(edit("levels = 6 ", "levels = 1 ").replace("points = 7", "points = 2")
                   .replace("positions = 64", "positions = 8"))
    out = tmp_path / "out"
    out.mkdir()
    log = out / "runlog.sqlite"
    if damage:
        log.write_bytes(damage)
    else:  # a real log cut short
        assert invoke("study", cfg, "--out", out, "--quiet").exit_code == 0
        log.write_bytes(log.read_bytes()[:1500])
        for extra in ("runlog.sqlite-wal", "runlog.sqlite-shm"):
            (out / extra).unlink(missing_ok=True)
    refused(invoke("study", cfg, "--out", out, "--quiet"), "damaged")
    refused(invoke("study", "--plan", cfg, "--out", out), "damaged")
    ok = invoke("study", cfg, "--out", out, "--quiet", "--new")
    assert ok.exit_code == 0, ok.output
    assert list(out.glob("runlog.sqlite.*.bak"))


def test_an_input_error_crosses_a_process_whole():
    """Raised in a pool's worker (a gear's influence coefficients computed in its own process),
    an InputError is pickled back with its key and message, not as a broken pool."""
    import pickle

    from fuzzygear.errors import InputError

    e = pickle.loads(pickle.dumps(InputError("geometry.gear", "gmsh could not mesh it")))
    assert (e.field, e.message, str(e)) == ("geometry.gear", "gmsh could not mesh it",
                                            "geometry.gear: gmsh could not mesh it")


def test_an_unknown_solver_from_python_is_refused_not_run_as_static():
    from fuzzygear import InputError, load_case, solve_ste

    with pytest.raises(InputError, match="kind: must be one of static, dynamic, fem, ltca"):
        solve_ste(load_case(PAPER), "ltcaa")


# the list options: (command and its other arguments, the option, a value list to put in it)
LISTS = [
    (("harris", "{cfg}", "--relief", "0"), "--torques", "N mm"),
    (("harris", "{cfg}", "--torques", "1e5"), "--relief", "mm"),
    (("sweep", "{cfg}"), "--speeds", "rad/s"),
    (("identify", "{cfg}", "--from", "ltca"), "--torques", "N mm"),
]


@pytest.mark.parametrize("values,words", [
    ("1e4,nan", "nan is not allowed: each value must be a finite number"),
    ("inf", "inf is not allowed"), ("1e4,-inf", "-inf is not allowed"),
    ("nan:1e5:3", "nan is not allowed"), ("1:inf:4", "inf is not allowed"),
    ("1e4:1e5:0", "the count must be at least 1"), ("1e4:1e5", "'start:stop:count'"),
    ("1e4,,2e4", "'start:stop:count'"), ("many", "'start:stop:count'")])
@pytest.mark.parametrize("command,option,unit", LISTS)
def test_a_list_option_of_non_finite_values_is_refused_naming_it(tmp_path, command, option,
                                                                 unit, values, words):
    """No NaN or infinite torque, relief or speed reaches a solver (they ended in a
    traceback, or in a Newton iteration "not converging" on NaN, exit 1)."""
    cfg = tmp_path / "c.toml"
    cfg.write_text(TEXT)
    args = [a.replace("{cfg}", str(cfg)) for a in command]
    r = invoke(*args, option, values, *(("--out", tmp_path / "o") if "sweep" in args or
                                        "harris" in args else ()))
    refused(r, f"{option}: ")
    assert words in r.stderr and (unit in r.stderr or "count" in r.stderr), r.stderr
    assert not (tmp_path / "o").exists()


def test_parse_values_gives_the_values_it_is_given():
    import numpy as np

    from fuzzygear.commands.common import parse_values

    assert parse_values("1e4:3e4:3", "--torques").tolist() == [1e4, 2e4, 3e4]
    assert parse_values(" 0.5, 2 ", "--relief").tolist() == [0.5, 2.0]
    assert np.array_equal(parse_values("-1:1:5"), np.linspace(-1, 1, 5))


@pytest.mark.parametrize("extra,words", [
    ((), "load.torque: 0 N mm: identification needs a positive load"),
    (("--torques", "0,1e5"), "--torques: 0 N mm: identification needs positive torques"),
    (("--torques", "-5e4"), "--torques: -50000 N mm: identification needs positive")])
def test_identify_from_the_ltca_at_no_load_is_refused(tmp_path, extra, words):
    """At zero torque the LTCA's STE is the geometry's alone: identify printed the config's
    k_phi as "identified" (the fit moved nothing), exit 0."""
    cfg = tmp_path / "c.toml"
    cfg.write_text(edit("torque = 1.0e5", "torque = 0.0") if not extra else TEXT)
    r = invoke("identify", cfg, "--from", "ltca", *extra)
    refused(r, words)
    assert "identified" not in r.stdout


def test_identify_takes_torques_only_from_the_ltca(tmp_path):
    refused(invoke("identify", PAPER, "--fem", tmp_path, "--torques", "1e5"),
            "--torques: only with --from ltca")


LONG = "x" * 300  # longer than the 255 bytes a name may have (ENAMETOOLONG)


@pytest.mark.parametrize("command", [
    ("ste", "{cfg}"), ("harris", "{cfg}", "--torques", "1e5", "--relief", "0"),
    ("sweep", "{cfg}", "--speeds", "100"), ("fem", "{cfg}"), ("study", "{cfg}", "--quiet"),
    ("study", "--plan", "{cfg}")])
@pytest.mark.parametrize("where", ["name", "path"])
def test_an_output_folder_the_file_system_cannot_name_is_refused_first(tmp_path, command,
                                                                       where):
    """An --out of a 300-byte name (or a 5000-byte path) is one line naming --out, exit 2,
    before anything is computed (it was a traceback, after the computation)."""
    cfg = tmp_path / "c.toml"
    cfg.write_text(TEXT)
    out = tmp_path / LONG if where == "name" else tmp_path.joinpath(*["d" * 200] * 25)
    r = invoke(*[a.replace("{cfg}", str(cfg)) for a in command], "--out", out)
    refused(r, "--out: ")
    assert ("300 bytes, longer than the 255" if where == "name" else "a path may have") \
        in r.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c.toml"]  # nothing created


def test_a_config_path_the_file_system_cannot_name_is_one_line(tmp_path):
    refused(invoke("ste", tmp_path / f"{LONG}.toml", "--out", tmp_path / "o"),
            "too long for the file system")


@pytest.mark.parametrize("method", ["periodic", "run-up", "settle"])
@pytest.mark.parametrize("speeds", ["400:300:5", "300,200", "100:100:3", "300,300"])
def test_sweep_speeds_given_downwards_or_twice_are_refused(tmp_path, speeds, method):
    """A sweep's speeds ascend, each once: a range given downwards (which would read as a
    run-down) or a speed given twice is one line naming --speeds, before any work."""
    cfg = tmp_path / "c.toml"
    cfg.write_text(TEXT)
    r = invoke("sweep", str(cfg), "--speeds", speeds, "--method", method, "--out",
               tmp_path / "o")
    refused(r, "--speeds: ")
    assert "ascending, each once" in r.stderr and not (tmp_path / "o").exists()
