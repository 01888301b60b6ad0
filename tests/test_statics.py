"""Quasi-static MUBOCO-PR against analytic limits, symmetry and the geometry."""

import numpy as np
import pytest

from fuzzygear.errors import ConvergenceError
from fuzzygear.model import static_ste
from fuzzygear.model.contact import NINFO, flank_contact
from fuzzygear.model.statics import static_ste_batch
from fuzzygear.model.system import geometry_vector
from fuzzygear.stiffness import pitch_point_lever_arms

MID_DOUBLE, MID_SINGLE = 0.38, 0.8773  # c = eps/2 is the pitch point of the identical pair


def normal_load(model):
    return model.torque / model.mesh_pair.gear.base_radius


def test_rigid_involutes_are_conjugate(model_of):
    """With rigid teeth at TE = 0 every pair on the path of contact touches with zero gap."""
    m = model_of()
    p, geo = m.mesh_pair, geometry_vector(m)
    g, H, info = np.zeros(4), np.zeros((3, 3)), np.zeros(NINFO)
    for c in np.linspace(0.01, p.contact_ratio - 0.01, 25):
        th1 = p.pinion_angle_at_start + c * 2 * np.pi / p.pinion.teeth
        th2 = -th1 * p.pinion.base_radius / p.gear.base_radius
        d = flank_contact(geo, False, th1, 0.0, th2, np.pi + p.gear_phase, 0.0, g, H, info)
        assert info[0] == 1 and abs(d) < 1e-11
        # the back flanks are open by the normal backlash
        k = 1
        d = flank_contact(geo, True, th1 + 2 * np.pi * k / 50, 0.0, th2,
                          np.pi + p.gear_phase + 2 * np.pi * (1 - k) / 50, 0.0, g, H, info)
        if info[0] == 1:
            assert d == pytest.approx(-p.normal_backlash, abs=1e-10)


def test_periodic_over_one_mesh_cycle(model_of):
    c = np.array([0.05, 0.4, 0.83, 0.95])
    res = static_ste(model_of(), cycle=np.concatenate([c, c + 1.0, c - 1.0]))
    s = res.ste_um.reshape(3, -1)
    assert np.allclose(s[1], s[0], rtol=1e-9) and np.allclose(s[2], s[0], rtol=1e-9)


def test_linear_in_torque_and_zero_at_zero_torque(model_of):
    c = [MID_DOUBLE, MID_SINGLE]
    s1 = static_ste(model_of({"load.torque": 5e4}), cycle=c).te
    s2 = static_ste(model_of({"load.torque": 1e5}), cycle=c).te
    assert np.allclose(s2, 2 * s1, rtol=2e-4)
    s0 = static_ste(model_of({"load.torque": 0.0}), cycle=c).te
    assert np.allclose(s0, 0.0, atol=1e-12)


def test_contact_only_limit(model_of):
    """k_phi -> infinity: STE -> W / (n k_con) with n pairs in contact."""
    m = model_of({"model.tooth.k_phi": 1e15})
    res = static_ste(m, cycle=[MID_DOUBLE, MID_SINGLE])
    w, k = normal_load(m), m.contact.k_con
    assert list(res.pairs_in_contact) == [2, 1]
    assert res.te == pytest.approx([w / (2 * k), w / k], rel=1e-6)


def test_contact_only_limit_nonlinear_law(model_of):
    """With Fn = k delta^m1 and rigid teeth, STE = (W / (n k))^(1/m1)."""
    m = model_of({"model.tooth.k_phi": 1e15, "model.contact.m1": 1.5,
                  "model.contact.k_con": 3e8})
    res = static_ste(m, cycle=[MID_DOUBLE, MID_SINGLE])
    w, k = normal_load(m), m.contact.k_con
    assert res.te == pytest.approx([(w / (2 * k)) ** (1 / 1.5), (w / k) ** (1 / 1.5)], rel=1e-6)


def test_rigid_contact_limit_single_pair(model_of):
    """k_con -> infinity, one pair at the pitch point: STE -> W (d1^2 + d2^2) / k_phi."""
    m = model_of({"model.contact.k_con": 1e12})
    res = static_ste(m, cycle=[MID_SINGLE])
    (d1, d2), _ = pitch_point_lever_arms(m)
    expected = normal_load(m) * (d1**2 + d2**2) / m.tooth.k_phi
    assert res.pairs_in_contact[0] == 1
    assert res.te[0] == pytest.approx(expected, rel=2e-3)


def mirrored(c, res, pair):
    """Cycle ratio of the mirror-image configuration: the loaded body lags by TE, so the
    image of (c, TE) is eps - c + TE / pb."""
    return np.mod(pair.contact_ratio - c + res.te / pair.base_pitch, 1.0)


C_MIRROR = np.array([0.02, 0.2, 0.45, 0.7, 0.8, 0.85, 0.95])


def test_mirror_symmetric_about_pitch_point(model_of):
    # rigid teeth: exact mirror image about the pitch point
    m = model_of({"model.tooth.k_phi": 1e15})
    a = static_ste(m, cycle=C_MIRROR)
    assert static_ste(m, cycle=mirrored(C_MIRROR, a, m.pair)).te == pytest.approx(a.te, rel=1e-9)
    # compliant teeth: the contact normals leave the nominal line of action by the tooth
    # rotations (1e-4 rad), which breaks the exchange of the held and the loaded gear at that order
    m = model_of()
    a = static_ste(m, cycle=C_MIRROR)
    b = static_ste(m, cycle=mirrored(C_MIRROR, a, m.pair))
    assert b.te == pytest.approx(a.te, rel=2e-3)
    assert b.te[[1, 2, 3, 5]] == pytest.approx(a.te[[1, 2, 3, 5]], rel=1e-4)


def test_swapping_the_driver_mirrors_the_curve(model_of):
    """An unequal pair (z 31/50): gear driving gives the pinion-driving curve mirrored."""
    vals = {"geometry.pinion.teeth": 31, "geometry.centre_distance": 121.5,
            "geometry.pinion.tip_diameter": 99.0, "geometry.pinion.root_diameter": 84.0}
    mp = model_of(vals)
    mg = model_of({**vals, "load.torque": 1e5 * 31 / 50}, load__driver="gear")
    a = static_ste(mp, cycle=C_MIRROR)
    b = static_ste(mg, cycle=mirrored(C_MIRROR, a, mp.pair))
    assert b.te == pytest.approx(a.te, rel=2e-3)
    assert b.te[[1, 2, 3, 5]] == pytest.approx(a.te[[1, 2, 3, 5]], rel=1e-4)
    # and it is not trivially the same curve: the unequal pair is asymmetric
    assert not np.allclose(a.te, static_ste(mp, cycle=mirrored(C_MIRROR, a, mp.pair)).te,
                           rtol=1e-3)


def test_loaded_single_pair_zone_is_narrower(model_of):
    n = 400
    light = static_ste(model_of({"load.torque": 1.0}), n)
    loaded = static_ste(model_of(), n)
    eps = light_eps = model_of().pair.contact_ratio
    assert np.mean(light.pairs_in_contact == 1) == pytest.approx(2 - light_eps, abs=2.0 / n)
    assert np.mean(loaded.pairs_in_contact == 1) < 2 - eps - 0.05
    # the extra contact comes from tip corners off the line of action
    assert np.any(np.isin(loaded.kind, [2, 3]) & (loaded.force > 0))


def test_load_sharing_and_equilibrium(model_of):
    m = model_of()
    res = static_ste(m, 32)
    assert np.allclose(res.load_sharing.sum(axis=1), 1.0)
    # the forces' moments about the gear balance the torque (exact geometry: near W per pair)
    assert np.all(res.force.sum(axis=1) == pytest.approx(normal_load(m), rel=2e-3))


def test_reverse_torque_closes_the_backlash(model_of):
    m = model_of({"load.torque": -1e5})
    res = static_ste(m, cycle=[MID_DOUBLE, MID_SINGLE])
    assert np.all(res.force == 0) and np.all(res.back_force.sum(axis=1) > 0)
    assert np.all(res.te < -m.pair.normal_backlash)
    assert np.all(res.te > -m.pair.normal_backlash - 5e-3)


def test_non_convergence_names_the_position(model_of):
    with pytest.raises(ConvergenceError, match="position 0 .cycle ratio 0.0000"):
        static_ste(model_of(), 8, max_iter=1)


def test_continuation_and_the_general_detection_do_not_change_the_answer(model_of):
    """Each position solved alone (cold start, its own general detection) equals the curve
    solved by continuation (predictor, slots carried from the previous position) to 1e-9 um,
    including zero backlash, where back flanks join in."""
    for values in ({}, {"geometry.backlash": 0.0}, {"load.torque": -1e5}):
        m = model_of(values)
        curve = static_ste(m, 32)
        alone = [static_ste(m, cycle=[c]).te[0] for c in curve.cycle_ratio]
        assert np.max(np.abs(np.array(alone) - curve.te)) * 1e3 < 1e-9


def test_a_batch_is_each_model_solved_alone_bit_for_bit(model_of):
    """``static_ste_batch``'s rows equal ``static_ste``'s STE exactly, for laws, joints and
    torques that differ along the batch: with flank deviations over several mesh cycles (each
    set carries its own teeth from one cycle into the next), and with a reversed and a zero
    torque among them (each set starts from its own first guess)."""
    from dataclasses import replace

    def batch(base, sets, cycles):
        return [replace(base, tooth=replace(base.tooth, k_phi=k, joint_radius_offset=off),
                        contact=replace(base.contact, k_con=kc), torque=t)
                for k, off, kc, t in sets], cycles

    deviated = model_of(geometry__runout=0.01, geometry__pitch_deviation_random=0.005,
                        geometry__pitch_seed=1, geometry__tip_relief=0.01)
    for models, cycles in (
            batch(deviated, [(1.15e7, 0.0, 3.27e6, 1e5), (0.8e7, 0.5, 5e6, 1.2e5),
                             (1.5e7, -0.5, 3e6, 8e4)], 3),
            batch(model_of(), [(1.15e7, 0.0, 3.27e6, 1e5), (1.5e7, -0.5, 3e6, -8e4),
                               (1.15e7, 0.2, 4e6, 0.0)], 1)):
        got = static_ste_batch(models, 16, cycles=cycles)
        assert got.shape == (3, 16 * cycles)
        for m, row in zip(models, got, strict=True):
            assert np.array_equal(row, static_ste(m, 16, cycles=cycles).ste_um)
        assert np.ptp(got[:, 0]) > 0.5  # the sets differ: a row read from another would show


def test_a_batch_refuses_other_pairs_and_names_the_model_that_failed(model_of):
    with pytest.raises(ValueError, match="share the pair"):
        static_ste_batch([model_of(), model_of({"geometry.backlash": 0.0})], 8)
    with pytest.raises(ConvergenceError, match="model 0 of the batch: quasi-static position 0"):
        static_ste_batch([model_of(), model_of()], 8, max_iter=1)


def test_the_kernels_lu_solves_pivoted_systems_and_reuses_its_factors():
    """One factorisation, several right-hand sides (the Newton step and its line search's
    trials), against numpy's solve; a matrix that needs row exchanges; a singular one refused.
    Only the leading m x m block is used."""
    from fuzzygear.model._static_kernel import _factor, _substitute

    rng = np.random.default_rng(3)
    n, m = 9, 6
    A = np.zeros((n, n))
    A[:m, :m] = rng.normal(size=(m, m))
    A[0, 0] = 0.0  # the first pivot must come from another row
    W, piv, out = np.zeros((n, n)), np.zeros(n, dtype=np.int64), np.zeros(n)
    assert _factor(A, W, piv, m)
    assert piv[0] != 0
    for _ in range(3):
        b = np.zeros(n)
        b[:m] = rng.normal(size=m)
        _substitute(W, piv, b, out, m)
        np.testing.assert_allclose(out[:m], np.linalg.solve(A[:m, :m], b[:m]), rtol=1e-12,
                                   atol=1e-12)
    A[:m, 2] = 0.0
    assert not _factor(A, W, piv, m)
