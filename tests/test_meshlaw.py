"""The mesh law F(c, delta) (``fuzzygear.analysis.meshlaw``, ``fuzzygear mesh``) on the small
pair of test_ltca.py (module 2, 24 teeth): the law carries the case's load at the LTCA's own
STE, interpolates the LTCA's deflection between its torques and converges as they are refined,
mirrors its drive flank on the coast flank, carries nothing across the backlash, and the
command writes what the function computes and refuses what cannot make a law."""

import csv
import re
from dataclasses import replace

import numpy as np
import pytest
from typer.testing import CliRunner

from fuzzygear.cli import app

from .test_ltca import SMALL, isolated_cache  # noqa: F401 (the fixture)

pytest.importorskip("skfem")

TORQUE = 3.0e4  # SMALL's load.torque, N mm
KNOTS8 = np.linspace(5e3, 6e4, 8)  # N mm: 7857 N mm apart, 3e4 not among them


@pytest.fixture(scope="module")
def config(tmp_path_factory, isolated_cache):  # noqa: F811
    path = tmp_path_factory.mktemp("case") / "small.toml"
    path.write_text(SMALL)
    return path


@pytest.fixture(scope="module")
def case(config):
    from fuzzygear.case import load_case

    return load_case(config)


@pytest.fixture(scope="module")
def ltca(case):
    """ltca_ste at torque T, straight from the solver (64 positions, or at cycle ratios c)."""
    from fuzzygear.case import ltca_model
    from fuzzygear.ltca import ltca_ste

    model = ltca_model(case)
    return lambda t, c=None: ltca_ste(replace(model, torque=float(t)), 64, cycle=c)


@pytest.fixture(scope="module")
def law(case):
    """Both flanks, 12 torques a flank, the case's load among them."""
    from fuzzygear.analysis.meshlaw import mesh_law

    t = np.linspace(5e3, 6e4, 12)
    assert np.any(np.isclose(t, TORQUE))
    return mesh_law(case, np.concatenate([-t, t]))


def test_the_law_carries_the_case_s_load_at_the_ltca_s_ste(law, ltca):
    """F(c, STE(c, T)) = T / rb2 at every position, on both flanks (T a torque of the table:
    the law passes through its points), and the local stiffness there is the table's. The
    table's positions are the 64 equally spaced ones and others between them."""
    c = law.cycle_ratio
    assert np.all(np.diff(c) > 0) and c[0] == 0 and c[-1] < 1 and law.positions == 64
    assert np.all(np.isin(np.arange(64) / 64, c)) and c.size > 64
    for t in (TORQUE, -TORQUE):
        s = ltca(t, c)
        f = law.force(c, s.ste_um)
        assert f == pytest.approx(np.full(c.size, t / law.base_radius), rel=1e-6)
        j = int(np.flatnonzero(np.isclose(law.torque, t))[0])
        k = law.stiffness_at(law.cycle_ratio, s.ste_um)
        assert k == pytest.approx(law.stiffness[:, j], rel=1e-6)
    # the law grows on each flank, on a fine grid through and past the table (its straight ends)
    d = np.linspace(law.deflection_um.min() - 5, law.deflection_um.max() + 5, 4001)
    for c in (0.0, 0.3, 0.64, 0.97, 0.953125):
        assert np.all(np.diff(law.force(c, d)) >= 0)
        assert np.all(law.stiffness_at(c, d) >= 0)


def test_the_law_is_scipy_s_monotone_cubic_where_no_pair_comes_in(law):
    """At a position whose contacts are the same at every load of a flank, the law between the
    table's points is scipy's PchipInterpolator through them (the onset among them); where a
    pair comes in (the tooth pairs in contact change) ``contact_change`` marks it."""
    from scipy.interpolate import PchipInterpolator

    drive = law.torque > 0
    smooth = ~law.contact_change[:, drive].any(axis=1)
    assert 0.6 * smooth.size < smooth.sum() < smooth.size
    for p in np.flatnonzero(smooth)[::7]:
        x = np.concatenate([[law.onset_um[p, 1]], law.deflection_um[p, drive]])
        y = np.concatenate([[0.0], law.force_N[drive]])
        mid = 0.5 * (x[1:] + x[:-1])
        cubic = PchipInterpolator(x, y)
        assert law.force(law.cycle_ratio[p], mid) == pytest.approx(cubic(mid), rel=1e-9)
        assert law.stiffness_at(law.cycle_ratio[p], mid) == pytest.approx(
            cubic.derivative()(mid), rel=1e-9)
    grew = np.diff(law.pairs[:, drive], axis=1) != 0
    assert grew.any() and np.all(law.contact_change[:, drive][:, 1:][grew])


def _contacts(s):
    return np.hstack([np.where(s.force > 0, s.kind, 0), s.back_force > 0])


def _errors(case, ltca, knots, t):
    """|delta_law - delta_LTCA| / delta_LTCA at torque t (%), and the positions whose contacts
    are the same at t and at the four knots whose points the cubic's interval there uses."""
    from fuzzygear.analysis.meshlaw import mesh_law

    law = mesh_law(case, knots)
    c = law.cycle_ratio
    s = ltca(t, c)
    d = law.deflection(c, t / law.base_radius)
    err = 100 * np.abs(d - s.ste_um) / s.ste_um
    j = int(np.searchsorted(knots, t))
    same = np.ones(c.size, bool)
    for x in knots[max(j - 2, 0):j + 2]:
        same &= np.all(_contacts(ltca(x, c)) == _contacts(s), axis=1)
    return err, same


def test_the_law_interpolates_the_ltca_and_converges(case, ltca):
    """8 torques 7857 N mm apart predict the LTCA's deflection at 25,000 and 41,000 N mm, loads
    between their points, within 0.1 % at every position (0.012 % and 0.021 % measured at
    most; where a second pair comes in between two points, the tangents' crossing: a cubic
    across it erred by 0.65 %); halving the spacing (15 torques) lowers the largest error
    (to 0.0024 % and 0.0009 %) and the mean over the cycle."""
    for t in (2.5e4, 4.1e4):
        err8, same8 = _errors(case, ltca, KNOTS8, t)
        err15, _ = _errors(case, ltca, np.linspace(5e3, 6e4, 15), t)
        assert not same8.all()  # a pair comes in between the points: the kink is tested
        assert err8.max() < 0.1, (t, err8.max())
        assert err15.max() < 0.5 * err8.max(), (t, err8.max(), err15.max())
        assert err15.mean() < 0.5 * err8.mean(), (t, err8.mean(), err15.mean())


def test_the_coast_flank_mirrors_the_drive_flank(law):
    """A symmetric pair's back flank is its drive flank's mirror: at each torque the elastic
    part of the coast deflection, -(delta + j_bn), has the drive's mean and peak-to-peak over
    the cycle within 1 % (0.4 % and 0.5 % measured)."""
    n = law.torque.size // 2
    coast = -(law.deflection_um[:, :n][:, ::-1] + law.backlash_um)
    drive = law.deflection_um[:, n:]
    assert np.all(law.torque[:n] == -law.torque[n:][::-1])
    assert coast.mean(axis=0) == pytest.approx(drive.mean(axis=0), rel=0.01)
    assert np.ptp(coast, axis=0) == pytest.approx(np.ptp(drive, axis=0), rel=0.01)
    assert np.all(law.stiffness > 0)


def test_no_force_across_the_backlash(law, case):
    """Between the coast flank's contact (-j_bn, 46.98 um here) and the drive flank's (0: the
    LTCA's TE is 0 where the rigid drive flanks touch) the force and stiffness are 0; each
    flank's contact begins there within 0.002 um (its deflection at 1e-3 of the smallest
    load), and just past it the force has its flank's sign."""
    from fuzzygear.case import build_model

    jbn = 1e3 * build_model(case).pair.normal_backlash
    assert law.backlash_um == pytest.approx(jbn, rel=1e-12) and 40 < jbn < 50
    n = law.cycle_ratio.size
    assert law.onset_um[:, 1] == pytest.approx(np.zeros(n), abs=0.002)
    assert law.onset_um[:, 0] == pytest.approx(np.full(n, -jbn), abs=0.002)
    c = np.linspace(-1, 2, 301)[:, None]
    gap = np.linspace(-jbn + 0.003, -0.003, 97)[None, :]
    assert np.all(law.force(c, gap) == 0.0) and np.all(law.stiffness_at(c, gap) == 0.0)
    assert np.all(law.force(c, 0.01) > 0) and np.all(law.force(c, -jbn - 0.01) < 0)
    # periodic in c
    assert law.force(0.3, 5.0) == law.force(1.3, 5.0) == law.force(-0.7, 5.0)


def test_the_static_law_from_muboco_pr(case):
    """MUBOCO-PR's TE at zero torque is its rigid value, 0 (within 1e-9 um: the drive flanks
    touch at TE = 0, as the LTCA's), so its deflection is its TE; its law carries the case's
    load at its own STE and its coast onset is at -j_bn."""
    from fuzzygear.analysis.meshlaw import mesh_law
    from fuzzygear.case import build_model
    from fuzzygear.model import static_ste

    model = build_model(case)
    assert np.abs(static_ste(replace(model, torque=0.0), 64).ste_um).max() < 1e-9
    t = np.linspace(1e4, 5e4, 5)
    law = mesh_law(case, np.concatenate([-t, t]), solver="static")
    c = law.cycle_ratio
    s = static_ste(model, 64, cycle=c)
    assert law.force(c, s.ste_um) == pytest.approx(
        np.full(c.size, TORQUE / law.base_radius), rel=1e-6)
    assert law.onset_um[:, 0] == pytest.approx(np.full(c.size, -law.backlash_um), abs=0.002)


def test_a_table_whose_stiffness_is_not_positive_is_refused(law):
    """A deflection that does not grow with the load at a position, or a stiffness there that
    is not positive: refused naming the position, the flank (and the torque)."""
    from fuzzygear.analysis.meshlaw import _table_stiffness
    from fuzzygear.errors import InputError

    p = int(np.flatnonzero(law.cycle_ratio == 17 / 64)[0])  # 0.265625
    bent = law.deflection_um.copy()
    j = int(np.flatnonzero(law.torque > 0)[4])
    bent[p, j] = bent[p, j - 1] - 0.01
    with pytest.raises(InputError, match=r"^torques: the drive flank's law at cycle ratio "
                       r"0\.265625 is not monotone: its deflection does not grow"):
        _table_stiffness(replace(law, deflection_um=bent), "torques")
    # growing, but so little past the last point that the cubic's end slope is 0
    bent = law.deflection_um.copy()
    bent[p, -1] += 50.0
    with pytest.raises(InputError, match=r"^torques: the drive flank's law at cycle ratio "
                       r"0\.265625 is not monotone: its stiffness at 60000 N mm is 0 N/um"):
        _table_stiffness(replace(law, deflection_um=bent), "torques")


def invoke(*args):
    return CliRunner().invoke(app, [str(a) for a in args])


def test_the_command_writes_what_the_function_computes(config, case, tmp_path):
    from fuzzygear.analysis.meshlaw import case_stiffness, mesh_law

    out = tmp_path / "mesh"
    r = invoke("mesh", config, "--torques", "1e4:5e4:5", "--positions", 32, "--out", out)
    assert r.exit_code == 0, r.output
    t = np.linspace(1e4, 5e4, 5)
    law = mesh_law(case, np.concatenate([-t, t]), 32)
    rows = list(csv.DictReader((out / "mesh_law.csv").open()))
    n = law.cycle_ratio.size
    assert len(rows) == n * 10 and n > 32
    col = {k: np.array([r[k] for r in rows]) for k in rows[0]}
    assert col["torque_Nmm"].astype(float) == pytest.approx(np.tile(law.torque, n))
    # the table's own positions, to 1e-10 (a change located within 1e-5 of the cycle)
    assert col["cycle_ratio"].astype(float) == pytest.approx(np.repeat(law.cycle_ratio, 10),
                                                             rel=1e-9, abs=1e-12)
    for name, table in (("deflection_um", law.deflection_um), ("te_um", law.te_um),
                        ("stiffness_N_per_um", law.stiffness)):
        assert col[name].astype(float) == pytest.approx(table.ravel(), rel=1e-9)
    assert col["force_N"].astype(float) == pytest.approx(np.tile(law.force_N, n), rel=1e-9)
    assert list(col["flank"][:10]) == ["coast"] * 5 + ["drive"] * 5
    import xarray as xr

    with xr.open_dataset(out / "mesh_law.nc") as ds:
        assert ds["deflection"].dims == ("cycle_ratio", "torque")
        assert ds["deflection"].attrs["units"] == "um"
        assert ds["stiffness"].attrs["units"] == "N/um"
        assert ds["torque"].attrs["units"] == "N mm"
        assert ds["stiffness"].values == pytest.approx(law.stiffness, rel=1e-12)
        assert ds["cycle_ratio"].values == pytest.approx(law.cycle_ratio, rel=1e-15)
        assert ds["cycle_ratio"].attrs["units"] == "1"
        assert ds.attrs["equally_spaced_positions"] == 32
    assert (out / "mesh_law.png").stat().st_size > 10_000
    k = case_stiffness(law)
    assert (f"mean {k.mean():.6g} N/µm, {k.min():.6g} to {k.max():.6g} N/µm over the cycle"
            in r.stdout), r.stdout
    # the ISO 6336 scale of a mesh stiffness: c_gamma ~ 20 N/(mm um) x b = 16 mm
    assert 150 < k.mean() < 450
    # --no-coast: the drive flank alone, the same numbers
    r = invoke("mesh", config, "--torques", "1e4:5e4:5", "--positions", 32, "--no-coast",
               "--out", tmp_path / "drive")
    assert r.exit_code == 0, r.output
    drive = list(csv.DictReader((tmp_path / "drive" / "mesh_law.csv").open()))
    assert {r["flank"] for r in drive} == {"drive"} and len(drive) % 5 == 0
    # at the 32 equally spaced positions (both tables have them; the others are each
    # table's own contacts' changes) the drive flank's deflections are the two flanks' law's
    at = {(float(r["cycle_ratio"]), float(r["torque_Nmm"])): float(r["deflection_um"])
          for r in drive}
    ours = [at[(j / 32, x)] for j in range(32) for x in t]
    rows32 = np.isin(law.cycle_ratio, np.arange(32) / 32)
    assert ours == pytest.approx(law.deflection_um[rows32, 5:].ravel(), rel=1e-9)


@pytest.mark.parametrize("torques, words", [
    ("4e4:6e4:5", "--torques: the table must contain the case's load (30000 N mm, "
                  "load.torque) between two torques; its torques of that sense run from 40000"),
    ("1e4:2.5e4:4", "--torques: the table must contain the case's load"),
    ("1e4,3e4", "--torques: 2 torques on the drive flank: give at least 3"),
    ("1e4,2e4,nan", "--torques: nan is not allowed"),
    ("1e4,inf,4e4", "--torques: inf is not allowed"),
    ("1e4,3e4,3e4,4e4", "--torques: 30000 N mm is given twice"),
    ("-1e4,3e4,5e4", "--torques: torques must be positive"),
])
def test_the_command_refuses_a_table_that_cannot_make_a_law(config, tmp_path, torques, words):
    r = invoke("mesh", config, "--torques", torques, "--out", tmp_path / "o")
    assert r.exit_code == 2, r.output
    lines = r.output.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"error: {words}"), r.output
    assert not (tmp_path / "o").exists()


def test_the_command_refuses_an_unknown_solver(config, tmp_path):
    r = invoke("mesh", config, "--torques", "1e4:5e4:5", "--solver", "fem", "--out", tmp_path)
    assert r.exit_code == 2 and re.search(r"--solver: must be static or ltca", r.output)
