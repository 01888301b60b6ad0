"""Long revolutions (issue 26): ste.csv written as the csv module wrote it, row for row; the
figure of a long curve drawn from each pixel column's extremes; progress after a few seconds.
(Their speed is measured by bench/bench_revolution.py, not here.)"""

import csv
import io

import numpy as np
import pytest

from fuzzygear.case import CaseConfig, build_model, validate
from fuzzygear.model import static_ste
from fuzzygear.output.curves import extremes
from fuzzygear.output.files import write_ste_csv
from fuzzygear.study import progress


def csv_module_ste(result):
    """ste.csv as it was written before issue 26: ``csv.writer``, a row at a time."""
    out = io.StringIO(newline="")
    w = csv.writer(out)
    w.writerow(["cycle_ratio", "ste_um", "pairs_in_contact", "theta1_rad", "theta2_rad",
                "driver_rotation_deg", "teeth_in_contact"]
               + [f"force_pair_{k}_N" for k in result.teeth]
               + [f"back_force_pair_{k}_N" for k in result.teeth]
               + [f"share_pair_{k}" for k in result.teeth])
    z1 = result.teeth_per_gear[0]
    ste, pairs, share = result.ste_um, result.pairs_in_contact, result.load_sharing
    d1, d2 = result.tooth_numbers()
    for i in range(result.cycle_ratio.size):
        teeth = " ".join(f"{d1[i, j]}/{d2[i, j]}" for j in np.flatnonzero(result.force[i] > 0))
        w.writerow([f"{result.cycle_ratio[i]:.6f}", f"{ste[i]:.8g}", int(pairs[i]),
                    f"{result.theta1[i]:.12g}", f"{result.theta2[i]:.12g}",
                    f"{360.0 * result.cycle_ratio[i] / z1:.8g}", teeth]
                   + [f"{v:.8g}" for v in result.force[i]]
                   + [f"{v:.8g}" for v in result.back_force[i]]
                   + [f"{v:.6g}" for v in share[i]])
    return out.getvalue().encode()


def case_of(paper_case, **geometry):
    d = paper_case.model_dump()
    d["geometry"].update(geometry)
    return validate(CaseConfig, d)


@pytest.mark.parametrize("kind", ["one cycle", "deviated, 12 cycles", "reversed torque"])
def test_ste_csv_is_byte_for_byte_what_the_csv_module_wrote(paper_case, tmp_path, kind,
                                                            monkeypatch):
    import fuzzygear.output.files as files

    if kind == "one cycle":
        res = static_ste(build_model(paper_case), 64)
    elif kind == "deviated, 12 cycles":
        case = case_of(paper_case, tip_relief=0.002, pitch_deviation_random=0.003,
                       pitch_seed=3)
        res = static_ste(build_model(case), 32, cycles=12)
    else:
        res = static_ste(build_model(paper_case.with_values({"load.torque": -5e4})), 64)
    monkeypatch.setattr(files, "ROWS", 100)  # several blocks, the last one short
    write_ste_csv(res, tmp_path / "ste.csv")
    assert (tmp_path / "ste.csv").read_bytes() == csv_module_ste(res)


def test_extremes_keep_each_column_s_lowest_and_highest_point():
    rng = np.random.default_rng(1)
    y = rng.normal(size=100_003)
    y[77_777] = 40.0  # a one-point peak that thinning by a stride would most likely lose
    x = np.arange(y.size) * 0.5
    xs, ys = extremes(x, y, columns=500)
    assert ys.size <= 1000
    assert ys.max() == 40.0 and xs[np.argmax(ys)] == x[77_777]
    assert ys.min() == y.min()
    assert np.all(np.diff(xs) >= 0)  # in the order they come
    width = -(-y.size // 500)
    for c in (0, 137, 497):  # the last runs are short (padding)
        run = y[c * width:(c + 1) * width]
        assert run.min() in ys and run.max() in ys
    short = np.arange(10.0)
    assert extremes(short, short)[1].size == 10  # a short curve is drawn whole


def test_the_rotation_figure_of_a_long_curve_is_drawn_from_its_extremes(paper_case):
    from fuzzygear.output import figures

    res = static_ste(build_model(case_of(paper_case, pitch_deviation_random=0.003)), 64,
                     cycles=100)
    ax = figures.plot_ste_rotation(res)
    line = ax.get_lines()[0]
    assert len(line.get_ydata()) <= 4000 < res.ste_um.size
    assert line.get_ydata().max() == res.ste_um.max()
    assert line.get_ydata().min() == res.ste_um.min()


def test_static_ste_reports_each_mesh_cycle(model_of):
    done = []
    static_ste(model_of(), 8, cycles=3, progress=done.append)
    assert done == [1, 2, 3]


def test_progress_is_silent_until_its_first_seconds_have_passed(monkeypatch):
    clock = iter([0.0] + [1.0] * 4 + [5.0] * 8)
    monkeypatch.setattr(progress.time, "perf_counter", lambda: next(clock))
    out = io.StringIO()
    p = progress.Progress(100, quiet=True, stream=out, what="mesh cycles", after=3.0)
    p.advance(10)  # t = 1 s: a task that ends now has said nothing
    assert out.getvalue() == ""
    p.advance(10)  # t = 5 s
    assert out.getvalue().startswith("mesh cycles: 20/100 done (20 %)")
