"""Body compliance: the annulus formula and its effect on the static STE."""

from dataclasses import replace

import numpy as np
import pytest

from fuzzygear.case import build_model, load_case
from fuzzygear.errors import InputError
from fuzzygear.model import static_ste
from fuzzygear.model.body import BodyCompliance, annulus_torsional_stiffness

from .conftest import PAPER


def test_annulus_thin_ring_limit():
    """A thin ring (thickness t << r) in in-plane shear: k = 2 pi r^3 G b / t."""
    E, nu, b, r, t = 206000.0, 0.3, 20.0, 100.0, 0.01
    G = E / (2 * (1 + nu))
    k = annulus_torsional_stiffness(E, nu, b, r - t / 2, r + t / 2)
    assert k == pytest.approx(2 * np.pi * r**3 * G * b / t, rel=1e-6)


def test_annulus_refuses_a_bore_outside_the_root():
    with pytest.raises(InputError, match="geometry.bore_radius"):
        annulus_torsional_stiffness(206000.0, 0.3, 20.0, 80.0, 70.0)


def test_body_twist_adds_the_series_compliance_of_both_bodies(paper_case):
    rigid = build_model(paper_case)
    k1, k2 = 5e9, 9e9
    soft = replace(rigid, body=BodyCompliance(k1, k2))
    c = np.arange(16) / 16
    a, b = static_ste(rigid, cycle=c), static_ste(soft, cycle=c)
    rb1, rb2 = rigid.pair.pinion.base_radius, rigid.pair.gear.base_radius
    T = rigid.torque
    expected = rb1 * (T * rb1 / rb2) / k1 + rb2 * T / k2
    assert np.allclose(b.te - a.te, expected, rtol=1e-12, atol=0)
    assert np.allclose(b.force, a.force)  # the rims carry the same mesh
    # the gear driving: the roles of the two springs swap
    back = replace(soft, driver="gear")
    d = static_ste(back, cycle=c).te - static_ste(replace(back, body=None), cycle=c).te
    assert np.allclose(d, rb2 * (T * rb2 / rb1) / k2 + rb1 * T / k1)


def test_reference_case_body_twist_is_about_1_6_um(tmp_path):
    """The hub radius 20 mm of the reference case: the two annuli give about 1.6 um."""
    text = PAPER.read_text().replace("compliance = false", "compliance = true")
    (tmp_path / "c.toml").write_text(text)
    on = build_model(load_case(tmp_path / "c.toml"))
    off = build_model(load_case(PAPER))
    assert off.body is None and on.body is not None
    d = static_ste(on, 8).ste_um - static_ste(off, 8).ste_um
    assert np.allclose(d, d[0]) and 1.5 < d[0] < 1.7


def test_bore_inside_the_root_circle_is_refused_by_every_command(tmp_path):
    from .test_cli import run

    key = "geometry.bore_radius"
    text = PAPER.read_text().replace("bore_radius = 20.0 ", "bore_radius = 71.0 ")
    (tmp_path / "c.toml").write_text(text)
    for args in (("ste", tmp_path / "c.toml", "--out", tmp_path / "o"),
                 ("params", tmp_path / "c.toml")):
        p = run(*args)
        assert p.returncode == 2 and key in p.stderr and len(p.stderr.splitlines()) == 1


def test_old_bore_keys_say_where_they_moved(tmp_path):
    from .test_cli import run

    for section in ("dynamics", "fem"):
        text = PAPER.read_text().replace(f"[{section}]", f"[{section}]\nbore_radius = 20.0", 1)
        (tmp_path / "c.toml").write_text(text)
        p = run("ste", tmp_path / "c.toml", "--out", tmp_path / "o")
        assert p.returncode == 2 and f"{section}.bore_radius: moved" in p.stderr
        assert "geometry.bore_radius" in p.stderr


def test_dynamics_with_body_compliance_reproduces_statics(paper_case):
    """The rims are bodies of their own: at 0.1 rad/s the dynamic procedure gives the static
    STE with the body twist; a nearly rigid body gives the paper's model."""
    from fuzzygear.case import dynamic_settings
    from fuzzygear.model.dynamics import simulate

    rigid = build_model(paper_case)
    soft = replace(rigid, body=BodyCompliance(8.66e9, 6e9, 20.0, 20.0))
    s = dynamic_settings(paper_case)
    dyn, st = simulate(soft, s, 32).ste.te, static_ste(soft, 32).te
    assert dyn.mean() == pytest.approx(st.mean(), rel=2e-5)
    assert np.sqrt(np.mean((dyn - st) ** 2)) < 1e-3 * st.mean()
    stiff = replace(rigid, body=BodyCompliance(1e15, 1e15, 20.0, 20.0))
    a, b = simulate(stiff, s, 16).ste.te, simulate(rigid, s, 16).ste.te
    assert np.sqrt(np.mean((a - b) ** 2)) < 2e-4 * b.mean()


@pytest.mark.parametrize("driver", ["pinion", "gear"])
def test_a_gear_s_extra_inertia_stays_on_that_gear_whichever_drives(paper_case, driver):
    """``dynamics.extra_inertia`` is (pinion, gear): the pinion's share lands on the pinion's
    body in the dynamic system, which is the driven one (row 0) when the gear drives."""
    from fuzzygear.case import dynamic_settings
    from fuzzygear.model.dynamics import build_system

    def driven_inertia(extra):
        case = paper_case.with_values({"load.driver": driver, "dynamics.extra_inertia": extra})
        return build_system(build_model(case), dynamic_settings(case), 0.0, 1.0).mass[0, 0]

    base = driven_inertia([0.0, 0.0])
    on_pinion, on_gear = driven_inertia([5.0, 0.0]) - base, driven_inertia([0.0, 5.0]) - base
    assert (on_pinion, on_gear) == ((0.0, 5.0) if driver == "pinion" else (5.0, 0.0))
