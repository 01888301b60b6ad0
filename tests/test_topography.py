"""Flank topography files: read, interpolated bilinearly, and refused line by line."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fuzzygear.errors import InputError
from fuzzygear.geometry.topography import read_topography

S_ACTIVE = (17.88, 33.42)  # roll lengths (mm) of the start of the active profile and the tip
B = 20.0
ROLL = np.array([17.0, 20.0, 26.5, 30.0, 34.0])  # uneven spacing is allowed
FACE = np.array([-10.0, -4.0, 0.0, 10.0])


def bilinear(s, z):
    return 2.0 - 0.1 * s + 0.3 * z + 0.02 * s * z  # um


def write(path, rows, header="roll_mm,face_mm,deviation_um"):
    path.write_text(header + "\n" + "\n".join(",".join(str(c) for c in r) for r in rows) + "\n")
    return path


def grid_rows(fn=bilinear, prefix=()):
    return [(*prefix, s, z, fn(s, z)) for s in ROLL for z in FACE]


@pytest.fixture(scope="module")
def grid_file(tmp_path_factory):
    rows = grid_rows()
    rows = rows[7:] + rows[:7]  # rows in any order
    return write(tmp_path_factory.mktemp("topo") / "flank.csv", rows)


@settings(max_examples=40, deadline=None)
@given(s=st.floats(S_ACTIVE[0], S_ACTIVE[1]), z=st.floats(-0.5 * B, 0.5 * B))
def test_a_bilinear_surface_is_reproduced_exactly_between_the_points(grid_file, s, z):
    topo = read_topography(grid_file, S_ACTIVE, B)
    # every tooth, both flanks; mm from um
    for tooth, flank in ((0, "+"), (7, "-")):
        got = topo.deviation(tooth, flank, s, z)
        assert got == pytest.approx(1e-3 * bilinear(s, z), rel=1e-12, abs=1e-15)


def test_a_curved_surface_is_exact_at_the_points_and_bilinear_between(tmp_path):
    def bump(s, z):
        return 5.0 * np.sin(s / 3.0) * np.cos(z / 7.0)

    topo = read_topography(write(tmp_path / "c.csv", grid_rows(bump)), S_ACTIVE, B)
    s, z = np.meshgrid(ROLL, FACE, indexing="ij")
    assert np.allclose(topo.deviation(0, "+", s, z), 1e-3 * bump(s, z), rtol=1e-14, atol=0)
    # midway between four points: the mean of the four
    i, j = 1, 2
    sm, zm = 0.5 * (ROLL[i] + ROLL[i + 1]), 0.5 * (FACE[j] + FACE[j + 1])
    four = bump(ROLL[[i, i, i + 1, i + 1]], FACE[[j, j + 1, j, j + 1]]).mean()
    assert topo.deviation(0, "+", sm, zm) == pytest.approx(1e-3 * four, rel=1e-12)


def test_diameters_read_as_roll_lengths_and_one_damaged_tooth(tmp_path):
    rb = 70.0
    d = 2.0 * np.hypot(rb, ROLL)
    rows = [(3, "+", dd, z, bilinear(s, z)) for dd, s in zip(d, ROLL, strict=True)
            for z in FACE]
    path = write(tmp_path / "t.csv", rows, "tooth,flank,diameter_mm,face_mm,deviation_um")
    topo = read_topography(path, S_ACTIVE, B, base_radius=rb, teeth=25)
    assert topo.deviation(3, "+", 25.0, 1.0) == pytest.approx(1e-3 * bilinear(25.0, 1.0),
                                                              rel=1e-11)
    # the other teeth and tooth 3's back flank are exact
    assert topo.deviation(4, "+", 25.0, 1.0) == 0.0
    assert topo.deviation(3, "-", 25.0, 1.0) == 0.0


@pytest.mark.parametrize("text,what", [
    ("roll_mm,face_mm\n1,2\n", "no column deviation_um"),
    ("roll_mm,face_mm,deviation_mm\n1,2,3\n", "unknown column 'deviation_mm'"),
    ("face_mm,deviation_um\n1,2\n", "one of roll_mm and diameter_mm"),
    ("roll_mm,face_mm,deviation_um\n", "no rows"),
    ("", "empty"),
    ("roll_mm,face_mm,deviation_um\n17,-10,1\n17,10,nan\n", "line 3: deviation_um 'nan'"),
    ("roll_mm,face_mm,deviation_um\n17,-10,1\n17,ten,1\n", "line 3: face_mm 'ten'"),
    ("roll_mm,face_mm,deviation_um\n17,-10,1\n17,-10,2\n", "line 3: the point .* twice"),
    ("roll_mm,face_mm,deviation_um\n17,-10,1,4\n", "line 2 has 4 cells"),
    ("tooth,roll_mm,face_mm,deviation_um\n25,17,-10,1\n", "line 2: tooth '25' must be 0 .. 24"),
    ("flank,roll_mm,face_mm,deviation_um\nleft,17,-10,1\n", "line 2: flank 'left'"),
    ("diameter_mm,face_mm,deviation_um\n140,-10,1\n", "base radius"),
])
def test_a_file_that_is_not_a_topography_is_refused_in_one_line(tmp_path, text, what):
    path = tmp_path / "bad.csv"
    path.write_text(text)
    with pytest.raises(InputError, match=what) as err:
        read_topography(path, S_ACTIVE, B, teeth=25)
    assert err.value.field == str(path) and "\n" not in str(err.value)


def test_binary_files_holes_and_short_grids_are_refused(tmp_path):
    path = tmp_path / "bin.csv"
    path.write_bytes(b"roll_mm\0face_mm")
    with pytest.raises(InputError, match="binary"):
        read_topography(path, S_ACTIVE, B)
    rows = grid_rows()
    with pytest.raises(InputError, match="not whole: 5 roll lengths by 4 face coordinates "
                                         "need 20 points, got 19 .none at roll 20 mm, face 0"):
        read_topography(write(tmp_path / "hole.csv", rows[:6] + rows[7:]), S_ACTIVE, B)
    short = [r for r in rows if r[0] < 34.0]  # stops at 30 mm, below the tip's 33.42
    with pytest.raises(InputError, match="spans roll 17 to 30 mm, short of"):
        read_topography(write(tmp_path / "short.csv", short), S_ACTIVE, B)
    narrow = [r for r in rows if r[1] > -10.0]
    with pytest.raises(InputError, match="spans face -4 to 10 mm"):
        read_topography(write(tmp_path / "narrow.csv", narrow), S_ACTIVE, B)
    line = [r for r in rows if r[1] == 0.0]
    with pytest.raises(InputError, match="two of each"):
        read_topography(write(tmp_path / "line.csv", line), S_ACTIVE, B)
    with pytest.raises(InputError, match="inside the base circle") as err:
        read_topography(write(tmp_path / "d.csv", [(100.0, 0.0, 1.0)],
                              "diameter_mm,face_mm,deviation_um"), S_ACTIVE, B, base_radius=70)
    assert "line 2" in str(err.value)
