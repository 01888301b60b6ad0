"""Physical bounds before solving (issue 26): a relief or deviation the tooth cannot take, a
runout that jams or loses contact, an FE mesh too large to make, a scheduler address that is
none: each one line naming the key and its bound, exit 2, before anything runs. A valid case
that does not converge still ends in exit 1 naming the position."""

import shutil
import subprocess
import sys
import time

import numpy as np
import pytest

from fuzzygear.case import build_model, fem_settings
from fuzzygear.errors import ConvergenceError, InputError
from fuzzygear.geometry.bounds import allowed_deviation, runout_limit
from fuzzygear.geometry.pair import GearPair
from fuzzygear.model import static_ste

from .conftest import PAPER


def cli(*args, timeout=300):
    return subprocess.run([sys.executable, "-m", "fuzzygear.cli", *map(str, args)],
                          capture_output=True, text=True, timeout=timeout)


def refused(p, *words):
    assert p.returncode == 2, p.stderr
    assert p.stderr.count("\n") == 1 and "Traceback" not in p.stderr, p.stderr
    for w in words:
        assert w in p.stderr, p.stderr


def test_the_tooth_takes_a_quarter_of_its_normal_thickness_at_each_point(paper_case):
    g = build_model(paper_case).pair.pinion
    tip = np.sqrt(g.tip_radius**2 - g.base_radius**2)
    # at the tip: s_a = 2.2899 mm, cos(alpha_a) = rb / ra
    assert allowed_deviation(g, tip) == pytest.approx(
        0.25 * g.thickness(g.tip_radius) * g.base_radius / g.tip_radius)
    assert allowed_deviation(g, tip) == pytest.approx(0.5173, abs=1e-4)
    ok = build_model(paper_case.with_values({"geometry.tip_relief": 0.5}))
    assert static_ste(ok, 16).ste_um.max() > 0  # within the bound: solved as before


@pytest.mark.parametrize("key, value, bound", [
    ("geometry.tip_relief", 5.0, "at most 0.5173 mm"),
    ("geometry.pinion.root_relief", 2.0, "at most 1.439 mm"),
    ("geometry.profile_crowning", 0.6, "at most 0.5173 mm"),
    ("geometry.gear.profile_slope_modification", 2.5, "at most 1.035 mm"),
    ("geometry.pinion.profile_form_amplitude", 1.0, "at most 0.5173 mm"),
])
def test_a_deviation_larger_than_the_tooth_can_take_is_refused(paper_case, key, value, bound):
    side = "gear" if ".gear." in key else "pinion"
    with pytest.raises(InputError) as err:
        build_model(paper_case.with_values({key: value}))
    msg = str(err.value)
    assert msg.startswith(f"geometry.{side}.{key.rsplit('.', 1)[1]}: ") and bound in msg
    assert "more than the tooth can take" in msg and "\n" not in msg


def test_deviations_each_within_the_bound_are_refused_together(paper_case):
    both = paper_case.with_values({"geometry.tip_relief": 0.3, "geometry.profile_crowning": 0.3})
    with pytest.raises(InputError, match=r"^geometry.pinion: its profile modifications and "
                                         r"deviations together are 0.6 mm at d = 156 mm"):
        build_model(both)


def test_the_runout_bound_is_where_the_backlash_closes(paper_case):
    pair = build_model(paper_case).pair
    bound, what = runout_limit(pair)
    assert "backlash closes" in what and bound == pytest.approx(0.0964, abs=1e-4)
    GearPair(pair.pinion, pair.gear, pair.centre_distance - 0.999 * bound)  # still runs
    with pytest.raises(InputError, match="the teeth jam"):
        GearPair(pair.pinion, pair.gear, pair.centre_distance - 1.001 * bound)
    build_model(paper_case.with_values({"geometry.gear.runout": 0.09}))
    with pytest.raises(InputError) as err:
        build_model(paper_case.with_values({"geometry.pinion.runout": 0.05,
                                            "geometry.gear.runout": 0.06}))
    assert str(err.value).startswith("geometry.gear.runout: 0.06 mm (with the pinion's 0.05 mm)")
    assert "at most 0.0464 mm here" in str(err.value)


def test_the_runout_bound_where_contact_would_be_lost(paper_case):
    # shorter teeth (contact ratio 1.21) and a wide backlash: the contact ratio's bound
    pair = build_model(paper_case.with_values({"geometry.tip_diameter": 154.0,
                                               "geometry.backlash": 0.5})).pair
    bound, what = runout_limit(pair)
    assert "lose contact" in what
    far = GearPair(pair.pinion, pair.gear, pair.centre_distance + 0.999 * bound)
    assert far.contact_ratio == pytest.approx(1.0, abs=2e-3)


def test_refusals_are_one_line_from_the_command(tmp_path):
    text = PAPER.read_text()
    cases = {"relief": (text.replace("[model.tooth]", "tip_relief = 5.0\n\n[model.tooth]"),
                        "geometry.pinion.tip_relief: 5 mm"),
             "runout": (text.replace("[model.tooth]",
                                     "[geometry.gear]\nrunout = 2.0\n\n[model.tooth]"),
                        "geometry.gear.runout: 2 mm")}
    for name, (body, words) in cases.items():
        cfg = tmp_path / f"{name}.toml"
        cfg.write_text(body)
        refused(cli("ste", cfg, "--out", tmp_path / name), words)
        assert not (tmp_path / name).exists()


def test_a_fuzzy_support_beyond_the_bound_is_refused_before_the_study(tmp_path):
    cfg = tmp_path / "s.toml"
    cfg.write_text(PAPER.read_text() + '\n[fuzzy.parameters."geometry.gear.runout"]\n'
                   "values = [0.0, 0.0, 0.2]\n")
    refused(cli("study", cfg, "--out", tmp_path / "out"),
            "fuzzy.parameters.geometry.gear.runout: support end 0.2 is not allowed",
            "backlash closes")


def test_a_valid_case_that_does_not_converge_still_names_its_position(paper_case):
    # a 0.1 mm form deviation is within what the tooth takes (0.52 mm) but no solution is found
    case = paper_case.with_values({"geometry.profile_form_amplitude": 0.1})
    with pytest.raises(ConvergenceError, match=r"quasi-static position \d+ \(cycle ratio"):
        static_ste(build_model(case), 64)


def test_an_fe_mesh_too_large_is_refused_before_meshing(tmp_path):
    cfg = tmp_path / "tiny.toml"
    cfg.write_text(PAPER.read_text().replace("body_size = 8.0 ", "body_size = 0.001 "))
    t0 = time.perf_counter()
    p = cli("fem", cfg, "--out", tmp_path / "fem")
    wall = time.perf_counter() - t0
    refused(p, "fem.body_size: 0.001 mm (default 8) makes a mesh of about",
            "more than fem.max_nodes = 250000")
    assert not (tmp_path / "fem").exists() and wall < 60  # not meshing for minutes
    refused(cli("fem", cfg, "--out", tmp_path / "fem", "--max-nodes", "0"), "--max-nodes")


def test_the_mesh_limit_is_a_key_and_the_study_checks_it(paper_case, tmp_path):
    from fuzzygear.fem.reference import check_mesh

    model = build_model(paper_case)
    settings, _ = fem_settings(paper_case)
    assert 25_000 < check_mesh(model, settings, [0.0, 0.5]) < 40_000
    settings, _ = fem_settings(paper_case.with_values({"fem.max_nodes": 10_000}))
    with pytest.raises(InputError, match="more than fem.max_nodes = 10000"):
        check_mesh(model, settings, [0.0])
    text = PAPER.read_text().replace('kind = "static"', 'kind = "fem"', 1).replace(
        "positions = 16\n", "positions = 16\nmax_nodes = 10000\n")
    cfg = tmp_path / "fe.toml"
    cfg.write_text(text.replace('[fuzzy.parameters."model.tooth.k_phi"]\nshape = "triangular"\n'
                                "values = [0.80e7, 1.15e7, 1.50e7]     # N mm/rad\n", "")
                   .replace('[fuzzy.parameters."model.contact.k_con"]', '[fuzzy.parameters.'
                            '"material.E"]').replace("[3.27e6, 3.48e6, 3.69e6]",
                                                     "[2.0e5, 2.06e5, 2.1e5]")
                   .replace("report_positions = [0.0, 0.2, 0.5, 0.8, 0.9]",
                            "report_positions = [0.2]"))
    refused(cli("study", cfg, "--out", tmp_path / "out", "--plan"), "fem.max_nodes = 10000")


@pytest.mark.skipif(shutil.which("ccx") is None, reason="the FE extra is not installed")
def test_the_node_estimate_is_within_a_few_percent_of_gmsh(paper_case):
    pytest.importorskip("gmsh")
    from fuzzygear.fem.mesh import MeshSizes, gear_pair_mesh
    from fuzzygear.fem.reference import mesh_estimates, position_layout

    case = paper_case.with_values({"fem.contact_size": 0.3, "fem.zone_size": 1.5})
    model = build_model(case)
    settings, _ = fem_settings(case)
    bodies, pts, teeth, pitch, _ = position_layout(model, 0.7)
    mesh = gear_pair_mesh(bodies, pts, settings.sizes, settings.bore_radius, pitch, teeth)
    assert mesh_estimates(model, settings, [0.7])[0] == pytest.approx(mesh.n_nodes, rel=0.06)
    assert isinstance(settings.sizes, MeshSizes)


@pytest.mark.parametrize("address", ["notaurl", "tcp://host", "tcp://host:99999", "tcp:/h:1"])
def test_a_malformed_scheduler_address_is_one_line(tmp_path, address):
    cfg = tmp_path / "s.toml"
    cfg.write_text(PAPER.read_text())
    refused(cli("study", cfg, "--out", tmp_path / "out", "--scheduler", address),
            f"--scheduler: {address!r} is not a Dask scheduler address", "tcp://HOST:PORT")
    assert not (tmp_path / "out").exists()
