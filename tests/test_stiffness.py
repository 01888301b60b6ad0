"""Stiffnesses from the geometry: potential-energy tooth compliance with Sainsot's foundation."""

import numpy as np
import pytest

from fuzzygear.case import build_model, build_pair, load_case
from fuzzygear.geometry import Gear, GearPair
from fuzzygear.model import ToothLaw
from fuzzygear.stiffness import (
    analytic_parameters,
    hertz_line_stiffness,
    mesh_compliance,
    tooth_compliance,
)

from .conftest import PAPER

E, NU = 206000.0, 0.3


def scaled_pair(s):
    """The reference pair with every length times s."""
    g = Gear(50, 3.0 * s, np.radians(20.0), 78.0 * s, 70.5 * s, 20.0 * s, 0.0, 0.035 * s,
             0.75 * s)
    return GearPair(g, g, 150.0 * s)


def test_geometric_similarity():
    """Every length times s: compliances (mm/N) scale as 1/s, k_phi (N mm/rad) as s^2 times
    s (arm^2 / compliance), k_con as s."""
    a = analytic_parameters(scaled_pair(1.0), ToothLaw(1.0), E, NU, (20.0, 20.0))
    b = analytic_parameters(scaled_pair(2.0), ToothLaw(1.0), E, NU, (40.0, 40.0))
    assert b.pinion.total == pytest.approx(a.pinion.total / 2, rel=1e-4)
    assert b.k_phi == pytest.approx(8 * a.k_phi, rel=1e-4)
    assert b.k_con == pytest.approx(2 * a.k_con, rel=1e-12)


def test_parts_follow_their_moduli_and_the_load_height():
    g = scaled_pair(1.0).pinion
    roll = np.linspace(g.form_roll + 0.02, g.tip_roll, 9)
    c = tooth_compliance(g, E, NU, 20.0, roll)
    stiff = tooth_compliance(g, 2 * E, NU, 20.0, roll)
    assert np.allclose(stiff.total, c.total / 2, rtol=1e-12)  # all parts are linear in 1/E
    # a load higher on the flank bends the tooth more, and loads the body more
    assert np.all(np.diff(c.bending) > 0) and np.all(np.diff(c.foundation) > 0)
    strain = tooth_compliance(g, E, NU, 20.0, roll, plane_strain=True)
    assert np.allclose(strain.bending, c.bending * (1 - NU**2), rtol=1e-12)
    assert np.allclose(strain.foundation, c.foundation * (1 - NU**2), rtol=1e-12)
    assert np.allclose(strain.shear, c.shear)  # G is the same in both


def test_larger_hub_stiffens_the_foundation_only():
    g = scaled_pair(1.0).pinion
    roll = [np.tan(np.radians(20.0))]
    small, large = (tooth_compliance(g, E, NU, r, roll) for r in (20.0, 45.0))
    assert large.foundation[0] < small.foundation[0]
    assert large.bending[0] == small.bending[0]


def test_mesh_compliance_of_equal_pairs():
    """Pairs of one compliance c0: one pair for (2 - eps) of the cycle, two for (eps - 1)."""
    pair = scaled_pair(1.0)
    path = np.linspace(pair.start_of_contact, pair.end_of_contact, 5)
    eps = pair.contact_ratio
    mean = mesh_compliance(pair, path, np.full(5, 2e-6), cycles=20000).mean()
    assert mean == pytest.approx(2e-6 * ((2 - eps) + (eps - 1) / 2), rel=1e-3)


def test_k_phi_gives_the_mean_compliance_of_the_teeth():
    ap = analytic_parameters(scaled_pair(1.0), ToothLaw(1.0), E, NU, (20.0, 20.0))
    pair, d2 = scaled_pair(1.0), (ap.arms**2).sum(axis=0)
    teeth = mesh_compliance(pair, ap.path, ap.pinion.total + ap.gear.total + 1 / ap.k_con)
    rigid = mesh_compliance(pair, ap.path, d2 / ap.k_phi + 1 / ap.k_con)
    assert rigid.mean() == pytest.approx(teeth.mean(), rel=1e-9)
    assert np.ptp(rigid) != pytest.approx(np.ptp(teeth), rel=0.05)  # the shapes differ
    assert ap.k_con == pytest.approx(hertz_line_stiffness(E, NU, 20.0))


def test_single_pair_stiffness_near_iso_6336():
    """At the pitch point the single-pair stiffness per face width is of the size ISO 6336-1's
    c' gives for this pair (method B, about 12-14 N/(mm um) for these teeth)."""
    from fuzzygear.stiffness import modal_parameters

    case = load_case(PAPER)
    pair = build_pair(case.geometry)
    ap = analytic_parameters(pair, ToothLaw(1.0), E, NU, (20.0, 20.0))
    mid = len(ap.path) // 2
    c_single = ap.mesh_single[mid] / pair.pinion.face_width / 1e3  # N/(mm um)
    iso = modal_parameters(build_model(case), E, NU).iso["c_single"]
    assert 0.7 * iso < c_single < 1.3 * iso


def test_analytic_keys_in_a_config(tmp_path):
    text = PAPER.read_text().replace("k_phi = 1.15e7", 'k_phi = "analytic"').replace(
        "k_con = 3.48e6", 'k_con = "analytic"')
    (tmp_path / "a.toml").write_text(text)
    model = build_model(load_case(tmp_path / "a.toml"))
    pair = build_pair(load_case(PAPER).geometry)
    ap = analytic_parameters(pair, model.tooth, E, NU, (20.0, 20.0))
    assert model.tooth.k_phi == pytest.approx(ap.k_phi) and model.contact.k_con == ap.k_con


def test_fuzzy_spread_around_the_values_from_geometry(tmp_path):
    from fuzzygear.case.study import load_study
    from fuzzygear.study.model import SteModel

    text = PAPER.read_text().replace("k_phi = 1.15e7", 'k_phi = "analytic"').replace(
        "values = [0.80e7, 1.15e7, 1.50e7]", "relative = [0.8, 1.0, 1.25]")
    (tmp_path / "s.toml").write_text(text)
    study = load_study(tmp_path / "s.toml")
    k = build_model(study.case).tooth.k_phi
    num = study.fuzzy_numbers()["model.tooth.k_phi"]
    assert num.support == pytest.approx((0.8 * k, 1.25 * k)) and num.modal == pytest.approx(k)
    model = SteModel.from_case(study.case)
    crisp = model()
    assert np.allclose(model(**{"model.tooth.k_phi": k}), crisp, rtol=0, atol=1e-12)
    assert model(**{"model.tooth.k_phi": 0.8 * k}).mean() > crisp.mean()
