"""The dynamics on the mesh law (``fuzzygear.model.meshdynamics``, ``analysis.meshdynamics``,
``fuzzygear sweep --mesh ltca``): the kernel evaluates the law as ``MeshLaw`` does, a
constant-stiffness law is the linear oscillator (its resonance, forced response and Floquet
multipliers in closed form), the static limit is the LTCA's STE, a steady state near
resonance is scipy's integration of the same equation, and the command writes the periodic
sweep's files and refuses what it cannot run. On a coarse law of test_ltca.py's small pair."""

import csv
import re

import numpy as np
import pytest
from typer.testing import CliRunner

from fuzzygear.cli import app

from .test_ltca import SMALL, isolated_cache  # noqa: F401 (the fixture)

pytest.importorskip("skfem")

POSITIONS = 16  # the law's positions: a coarse one, 256 steps a cycle hit each
COARSE = SMALL + "[solver]\npositions = 16\n"


@pytest.fixture(scope="module")
def config(tmp_path_factory, isolated_cache):  # noqa: F811
    path = tmp_path_factory.mktemp("case") / "small.toml"
    path.write_text(COARSE)
    return path


@pytest.fixture(scope="module")
def case(config):
    from fuzzygear.case import load_case

    return load_case(config)


@pytest.fixture(scope="module")
def dyn(case):
    """The small pair's law model: 6 torques a flank, the case's 3e4 N mm among them."""
    from fuzzygear.analysis.meshdynamics import law_dynamics
    from fuzzygear.analysis.meshlaw import mesh_law

    t = 3e4 * np.array([0.1, 0.3, 0.6, 1.0, 2.0, 4.0])
    return law_dynamics(case, mesh_law(case, np.r_[-t[::-1], t], POSITIONS))


def test_the_kernel_evaluates_the_law_as_meshlaw(dyn):
    """F and dF/ddelta of the numba kernel equal ``MeshLaw.force`` and ``stiffness_at`` at
    random points over both flanks, the gap between and past the table's ends."""
    law, table = dyn.law, dyn.cycle_map.table
    rng = np.random.default_rng(1)
    lo, hi = law.deflection_um.min() - 5, law.deflection_um.max() + 5
    c, d = rng.uniform(-1, 2, 3000), rng.uniform(lo, hi, 3000)
    n = law.cycle_ratio.size  # the table's positions: the 16 and where the contacts change
    c[:n] = law.cycle_ratio  # just inside each position's drive contact
    d[:n] = law.onset_um[:, 1] + 1e-4
    got = np.array([table.force(ci, 1e-3 * di) for ci, di in zip(c, d, strict=True)])
    assert got[:, 0] == pytest.approx(law.force(c, d), rel=1e-10, abs=1e-9)
    assert 1e-3 * got[:, 1] == pytest.approx(law.stiffness_at(c, d), rel=1e-10, abs=1e-9)
    assert np.sum(got[:, 0] == 0) > 100  # points across the backlash: no force there


def _linear_table(k, a, positions=64):
    """A law of constant stiffness k (N/mm) on both flanks, the drive flank's contact at
    e(c) = a cos(2 pi c) (mm), the coast's 0.06 mm below: F = k (delta - e(c))."""
    from fuzzygear.model.meshdynamics import MeshTable

    e = a * np.cos(2 * np.pi * np.arange(positions) / positions)
    y = np.linspace(0.0, 5e3, 6)
    drive = (e[:, None] + y / k, y, np.full((positions, 6), k), np.zeros((positions, 5), bool))
    coast = (e[:, None] - 0.06 - y[::-1] / k, -y[::-1], drive[2], drive[3])
    return MeshTable.from_flanks(coast, drive, np.column_stack([coast[0][:, -1], e]))


def test_a_constant_stiffness_law_is_the_linear_oscillator():
    """m delta'' + c delta' + k delta = F + k a cos(z1 om t): the resonance at sqrt(k / m),
    the DTE 2 a / sqrt((1 - r^2)^2 + (2 zeta r)^2) at r = z1 om / sqrt(k / m) (the law's
    excitation linear between 64 positions: its first harmonic 8e-4 low), the Floquet
    multipliers' modulus exp(-zeta w_n T)."""
    from fuzzygear.model.meshdynamics import LawCycleMap, mesh_damping

    k, a, m, load, zeta, z1 = 3e5, 1e-4, 2e-3, 1400.0, 0.05, 50
    table = _linear_table(k, a)
    assert table.mean_stiffness(load) == pytest.approx(k, rel=1e-12)
    cm = LawCycleMap(table, m, mesh_damping(table, m, load, zeta), load, 70.0, z1)
    wn = np.sqrt(k / m)
    assert cm.natural_frequency == pytest.approx(wn, rel=1e-12)
    assert cm.damping_ratio == pytest.approx(zeta, rel=1e-12)
    for r in (0.5, 1.0, 1.5):
        st = cm.steady(r * wn / z1)
        gain = 1 / np.sqrt((1 - r**2) ** 2 + (2 * zeta * r) ** 2)
        assert st.converged and st.stable
        assert st.dte_pp == pytest.approx(2e3 * a * gain, rel=3e-3)
        assert np.mean(st.te[:-1]) == pytest.approx(load / k, rel=1e-5)
        period = 2 * np.pi / (r * wn)
        assert np.abs(st.multipliers) == pytest.approx(np.exp(-zeta * wn * period), rel=2e-3)


def test_the_static_limit_is_the_ltca_s_ste(case, dyn):
    """At 0.1 rad/s the steady state's TE at the table's positions is the LTCA's STE at the
    case's torque (``ltca_ste``, the curve ``mesh_law`` takes) within 0.1 % at each."""
    from fuzzygear.case import ltca_model
    from fuzzygear.ltca import ltca_ste

    st = dyn.cycle_map.steady(0.1)
    assert st.converged
    ref = ltca_ste(ltca_model(case), POSITIONS).ste_um
    te = 1e3 * st.te[:-1:dyn.cycle_map.steps // POSITIONS]
    assert np.max(np.abs(te / ref - 1)) < 1e-3


def test_the_reduced_mass_is_muboco_pr_s_and_the_damping_the_case_s(case, dyn):
    """m_e = J2 / rb2^2, MUBOCO-PR's m_eq with rigid bodies (the driver's speed prescribed in
    both; the law has the bodies' compliance, quasi-static, so the driven gear moves whole),
    and the mesh damping 5 % of critical on the mean local stiffness (no c_phi given)."""
    from dataclasses import replace

    from fuzzygear.case import build_model, dynamic_settings
    from fuzzygear.model.meshdynamics import reduced_mass
    from fuzzygear.model.sweep import mesh_properties

    cm = dyn.cycle_map
    assert cm.mass == pytest.approx(mesh_properties(replace(build_model(case), body=None),
                                                    dynamic_settings(case))[1],
                                    rel=1e-12)
    assert reduced_mass(4.0, 2.0, 1.0, 1.0) == pytest.approx(1 / (1 / 1 + 4 / 4))
    assert dyn.ratio == 0.05 and cm.damping_ratio == pytest.approx(0.05, rel=1e-12)


def test_a_steady_state_near_resonance_is_scipy_s_integration(dyn):
    """From the shooting's state at the resonance, scipy's DOP853 (rtol 1e-10) on
    m delta'' + c delta' + F(c, delta) = F, F by ``MeshLaw.force``, ends the cycle where it
    began and passes the shooting's TE within 0.2 % of its peak-to-peak."""
    from scipy.integrate import solve_ivp

    cm, law = dyn.cycle_map, dyn.law
    om = cm.natural_frequency / cm.z1
    st = cm.steady(om)
    assert st.converged
    rate = om / cm.pitch  # cycle ratios a second

    def rhs(t, y):
        f = float(law.force(rate * t, 1e3 * y[0]))
        return [y[1], (cm.load - f - cm.damping * y[1]) / cm.mass]

    t = np.linspace(0, 1 / rate, cm.steps + 1)
    sol = solve_ivp(rhs, (0, t[-1]), st.y0 * cm.r, method="DOP853", rtol=1e-10, atol=1e-14,
                    t_eval=t)
    assert np.max(np.abs(sol.y[0] - st.te)) < 2e-3 * np.ptp(st.te)
    assert sol.y[0, -1] == pytest.approx(sol.y[0, 0], abs=2e-3 * np.ptp(st.te))


def _run(args):
    return CliRunner().invoke(app, args)


def test_the_sweep_command_on_the_mesh_law(config, tmp_path):
    """``sweep --mesh ltca`` writes the periodic sweep's sweep.csv (its columns, a row a
    state, each converged) and sweep.png, and names the law and its damping."""
    out = tmp_path / "sw"
    r = _run(["sweep", str(config), "--mesh", "ltca", "--speeds", "600,900,1200", "--out",
              str(out), "--quiet"])
    assert r.exit_code == 0, r.output
    assert re.search(r"mesh law \(ltca, 16 positions \+ \d+ where the contacts change or "
                     r"the STE curves, x 22 torques\)", r.output), r.output
    rows = list(csv.DictReader((out / "sweep.csv").open()))
    assert list(rows[0])[:6] == ["speed_rad_s", "mesh_frequency_rad_s", "branch", "stable",
                                 "converged", "dte_pp_um"]
    assert {float(x["speed_rad_s"]) for x in rows} == {600.0, 900.0, 1200.0}
    assert all(x["converged"] == "1" for x in rows)
    assert (out / "sweep.png").stat().st_size > 0


@pytest.mark.parametrize("args, field", [
    (["--mesh", "fe"], "--mesh: must be muboco or ltca"),
    (["--mesh", "ltca", "--method", "settle"], "--mesh: the mesh-law dynamics (ltca) run"),
])
def test_the_sweep_refuses_what_the_law_cannot_run(config, tmp_path, args, field):
    r = _run(["sweep", str(config), "--speeds", "600", "--out", str(tmp_path / "o"), *args])
    assert r.exit_code == 2
    lines = r.output.strip().splitlines()
    assert len(lines) == 1 and field in lines[0]


def test_the_case_key_is_read_and_checked(tmp_path, isolated_cache):  # noqa: F811
    """``dynamics.mesh = "ltca"`` is the sweep's mesh (a settle sweep refused naming it), a
    value not muboco or ltca refused naming the key."""
    for value, expect in (('"ltca"', "dynamics.mesh: the mesh-law dynamics"),
                          ('"rigid"', "dynamics.mesh")):
        path = tmp_path / f"c{len(value)}.toml"
        path.write_text(COARSE + f"[dynamics]\nmesh = {value}\n")
        r = _run(["sweep", str(path), "--method", "settle", "--speeds", "600", "--out",
                  str(tmp_path / "o")])
        assert r.exit_code == 2 and expect in r.output, r.output
        assert len(r.output.strip().splitlines()) == 1



def test_a_dynamic_study_s_run_log_still_belongs_to_it(tmp_path):
    """``dynamics.mesh`` at its default leaves a dynamic study's fingerprint as it was before
    the key (dc66b0b3494abefb for examples/fuzzy_sweep.toml: the code of round 29 computed
    it), so its run logs are reused; "ltca" is another study."""
    from fuzzygear.case.study import load_study

    from .conftest import ROOT

    text = (ROOT / "examples" / "fuzzy_sweep.toml").read_text()
    prints = []
    for extra in ("", 'mesh = "muboco"\n', 'mesh = "ltca"\n'):
        path = tmp_path / f"s{len(prints)}.toml"
        path.write_text(text.replace("[dynamics]", "[dynamics]\n" + extra, 1))
        prints.append(load_study(path, solver_kind="dynamic").fingerprint())
    assert prints[0] == prints[1] == "dc66b0b3494abefb" != prints[2]
