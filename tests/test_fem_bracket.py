"""The FE's load steps bracket the target moment: found, never extrapolated (no CalculiX)."""

import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fuzzygear.fem import bracket


def _curve(gap, k, convex):
    """A hub moment against the rotation like the FE's: zero until the flanks touch at ``gap``,
    then stiffening (N mm per rad)."""
    def moment(beta):
        x = max(beta - gap, 0.0)
        return k * x * (1.0 + convex * x / 1e-4)
    return moment


def _settle(moment, betas, target):
    """The steps ``solve_position`` would run, one CalculiX run a round."""
    br, steps, rounds = bracket.search(
        lambda bs, _: [{"beta": b, "moment": moment(b)} for b in bs], betas, target)
    return br, [st["beta"] for st in steps], [st["moment"] for st in steps], rounds


@settings(max_examples=300, deadline=None)
@given(gap=st.floats(0.0, 3e-5), k=st.floats(5e8, 1e10), convex=st.floats(0.0, 0.2),
       first=st.floats(0.2, 8.0), spread=st.floats(1.05, 3.0), sign=st.sampled_from([1, -1]))
def test_any_first_steps_end_bracketed_and_interpolated(gap, k, convex, first, spread, sign):
    # the reference pair's FE: about 1.3e9 N mm/rad, its slope 2 % steeper at twice the
    # rotation (convex 0.02); curves ten times as convex, and flanks apart by a gap, here
    curve = _curve(gap, k, convex)
    target = 1e5
    true = gap + 2 * target / (k * (1.0 + np.sqrt(1.0 + 4 * convex * target / (k * 1e-4))))
    estimate = true / 1.5  # MUBOCO-PR's, somewhere off
    betas = [sign * first * estimate, sign * first * spread * estimate]
    br, b, m, rounds = _settle(lambda x: sign * curve(sign * x), betas, sign * target)
    assert br is not None, (b, m)
    lo, hi = sorted((m[br.lo], m[br.hi]))
    assert lo <= sign * target <= hi  # straddled: interpolated, not extrapolated
    assert 0.0 <= br.weight <= 1.0
    # the chord of a convex curve: the interpolated rotation errs on the short side, a little
    assert abs(br.beta) <= true * (1 + 1e-9)
    assert abs(abs(br.beta) - true) <= br.width * abs(br.beta)  # within the bracket
    if convex <= 0.02 and gap <= 0.25 * true:  # a curve like the FE's: narrowed to 0.2 %
        assert abs(br.beta) == pytest.approx(true, rel=2e-3)


def test_a_narrow_bracket_takes_one_run_and_a_wide_one_is_narrowed():
    def run(curve):
        return lambda bs, _: [{"beta": b, "moment": curve(b)} for b in bs]

    br, steps, rounds = bracket.search(run(lambda b: 80.0 * b), [1.0, 1.3], 100.0)
    assert rounds == 1 and br.beta == pytest.approx(1.25)
    # a bracket of 0.8 of the rotation is narrowed, by at most NARROWINGS more runs
    convex = _curve(0.0, 1.0, 0.1)
    br, steps, rounds = bracket.search(run(lambda b: convex(b * 1e-4) * 1e4), [1.0, 2.0], 1.3)
    assert 1 < rounds <= 1 + bracket.NARROWINGS and br.width <= bracket.WIDE


def test_a_contact_closing_inside_the_bracket_is_narrowed_out():
    """A tip corner that closes just past the target rotation puts a kink in the moment; the
    chord of a bracket across it would miss the rotation, so the bracket is narrowed until its
    ends have the same pairs in contact, or to TIGHT."""
    k, kink, extra = 1e9, 1.02e-4, 0.6  # the corner adds 60 % stiffness from 1.02e-4 rad

    def run(bs, _):
        return [{"beta": b, "moment": k * b + extra * k * max(b - kink, 0.0),
                 "contacts": (0, 1) if b > kink else (0,)} for b in bs]

    target = k * 1e-4  # carried at 1e-4 rad, just before the corner closes
    br, steps, rounds = bracket.search(run, [0.9e-4, 1.3e-4], target)
    assert br.width <= bracket.TIGHT or steps[br.lo]["contacts"] == steps[br.hi]["contacts"]
    assert br.beta == pytest.approx(1e-4, rel=2e-3)
    # without the contacts, the first bracket (0.4 of the rotation) would have been kept
    plain = bracket.find([0.9e-4, 1.3e-4], [run([b], 0)[0]["moment"] for b in (0.9e-4, 1.3e-4)],
                         target)
    assert abs(plain.beta - 1e-4) > 0.01e-4


def test_steps_that_never_reach_the_target_are_refused_not_extrapolated(monkeypatch, tmp_path,
                                                                         paper_case):
    """A position whose moments never straddle the target is an error naming it, and no
    result.json is written."""
    from fuzzygear.case import build_model, fem_settings
    from fuzzygear.fem import reference

    def flat(model, material, settings, mesh, teeth, betas, deck):  # a contact that slips off
        return [{"beta": b, "moment": 10.0 * np.tanh(b), "resultant": [0.0, 0.0],
                 "forces": [1.0, 1.0], "points": [None, None], "contacts": (0, 1)} for b in betas]

    class Mesh:
        n_nodes = n_elements = 1

    monkeypatch.setattr(reference, "gear_pair_mesh", lambda *a: Mesh())
    monkeypatch.setattr(reference, "_load_steps", flat)
    model = build_model(paper_case)
    settings, material = fem_settings(paper_case)
    with pytest.raises(RuntimeError, match=r"cycle ratio 0\.3000: 4 CalculiX runs did not "
                                           r"bracket"):
        reference.solve_position(model, material, settings, 0.3, tmp_path / "p")
    assert not (tmp_path / "p" / "result.json").exists()


def test_a_stored_result_that_was_extrapolated_is_recomputed(monkeypatch, tmp_path, paper_case):
    """result.json of an earlier version whose steps did not straddle the target is not reused:
    the position is solved again, by steps that do."""
    from fuzzygear.case import build_model, fem_settings
    from fuzzygear.fem import reference

    model = build_model(paper_case)
    settings, material = fem_settings(paper_case)
    folder = tmp_path / "p"
    folder.mkdir()
    key = reference.position_key(model, material, settings, 0.3)
    old = {"key": key, "betas": [1.0, 2.0], "moments": [2e5, 4e5], "target_moment": 1e5,
           "ste_um": -1.0}
    (folder / "result.json").write_text(json.dumps(old))
    calls = []

    def linear(model, material, settings, mesh, teeth, betas, deck):
        calls.append(list(betas))
        return [{"beta": b, "moment": 1e5 * b / 2.5e-4, "resultant": [0.0, 0.0],
                 "forces": [400.0 * b / 2.5e-4, 600.0 * b / 2.5e-4], "points": [None, None],
                 "contacts": (0, 1)}
                for b in betas]

    class Mesh:
        n_nodes = n_elements = 1

    monkeypatch.setattr(reference, "gear_pair_mesh", lambda *a: Mesh())
    monkeypatch.setattr(reference, "_load_steps", linear)
    res = reference.solve_position(model, material, settings, 0.3, folder)
    assert calls  # solved again
    assert res["ste_um"] == pytest.approx(model.pair.gear.base_radius * 2.5e-4 * 1e3)
    assert min(res["bracket"]["moments"]) <= 1e5 <= max(res["bracket"]["moments"])
    assert all(f >= 0 for f in res["pair_force_N"])
    assert json.loads((folder / "result.json").read_text())["ste_um"] == res["ste_um"]
