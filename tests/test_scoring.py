"""Scoring: symmetric difference with gaps, the lattice score, and the combined CutScore."""

import numpy as np
import pytest
from shapely.geometry import Point

from mdrlt.contours import Contour, get_testbed, region_of_path, testbed_names
from mdrlt.scoring import CutScore, lattice_score, score_cut, symmetric_difference_mm2

TESTBED = get_testbed()
LINE = Contour("line", np.array([[50.0, 100.0], [50.0, 0.0]]), closed=False)


def circle(r: float, n: int = 400) -> np.ndarray:
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    return np.column_stack([50 + r * np.cos(t), 50 + r * np.sin(t)])


CIRCLE = Contour("circle", circle(30), closed=True)


@pytest.mark.parametrize("name", testbed_names())
def test_ideal_cut_scores_perfect(name):
    c = TESTBED[name]
    assert score_cut(c, c.path()) == CutScore(pytest.approx(0, abs=1e-6), 0.0, 0)
    path = c.path()  # the same path with a midpoint inserted in every chord
    dense = np.insert(path, np.arange(1, len(path)), (path[:-1] + path[1:]) / 2, axis=0)
    assert score_cut(c, dense) == CutScore(pytest.approx(0, abs=1e-6), 0.0, 0)
    resampled = c.resample(0.5)  # nearly the same path (its vertices cut by ~0.01 mm)
    assert symmetric_difference_mm2(c, resampled)[0] < 0.5


def test_shifted_open_cut_scores_shift_times_length():
    area, gap = symmetric_difference_mm2(LINE, LINE.path() + [2.0, 0.0])
    assert area == pytest.approx(2.0 * 100.0) and gap == 0.0
    bow = TESTBED["H"]  # a graph x(y) spanning the sheet's height: shifted in x by 2 mm
    assert symmetric_difference_mm2(bow, bow.path() + [2.0, 0.0])[0] == pytest.approx(200, rel=0.01)
    assert lattice_score(LINE, LINE.path() + [2.0, 0.0]) == 0  # within the same lattice cells
    assert lattice_score(LINE, LINE.path() + [5.0, 0.0]) < 0


def test_offset_closed_cut_scores_about_offset_times_length():
    area, gap = symmetric_difference_mm2(CIRCLE, circle(32))
    assert gap == pytest.approx(np.linalg.norm(circle(32)[-1] - circle(32)[0]))
    assert area == pytest.approx(2.0 * CIRCLE.length_mm, rel=0.05)


def test_nan_gap_is_bridged_by_its_chord():
    c = TESTBED["A"]
    path = c.path()
    cut = path.copy()
    cut[20:40] = np.nan
    area, gap = symmetric_difference_mm2(c, cut)
    assert gap == pytest.approx(np.linalg.norm(path[40] - path[19]))
    chord_cut_off = c.ideal_region().symmetric_difference(
        region_of_path(np.vstack([path[:20], path[40:]]), True)).area
    assert area == pytest.approx(chord_cut_off) and area > 10
    assert lattice_score(c, cut) < 0


def test_open_cut_ends_are_not_gaps_and_closed_cut_is_closed_by_its_chord():
    cut = TESTBED["I"].path().copy()
    cut[:3] = cut[-3:] = np.nan
    assert symmetric_difference_mm2(TESTBED["I"], cut)[1] == 0.0
    loop = TESTBED["B"]  # the loop without its repeated end point: closed by a ~2 mm chord
    gap = symmetric_difference_mm2(loop, loop.points)[1]
    assert gap == pytest.approx(np.linalg.norm(loop.points[-1] - loop.points[0])) and 0 < gap <= 2


@pytest.mark.parametrize("cut", [np.empty((0, 2)), np.full((30, 2), np.nan), [[50.0, 50.0]]])
@pytest.mark.parametrize("name", ["A", "H"])
def test_nothing_cut_scores_the_ideal_area(name, cut):
    c = TESTBED[name]
    score = score_cut(c, np.asarray(cut, float))
    assert score.symmetric_difference_mm2 == pytest.approx(c.ideal_region().area)
    assert score.gap_mm == pytest.approx(c.length_mm)
    assert score.lattice_score < -50


def test_open_contour_region_is_left_of_the_path():
    down = LINE.ideal_region()  # heading down (-y): the left side is east (x > 50)
    assert down.area == pytest.approx(5000) and down.contains(Point(75, 50))
    up = region_of_path(LINE.path()[::-1], False)
    assert up.area == pytest.approx(5000) and up.contains(Point(25, 50))
    assert symmetric_difference_mm2(LINE, LINE.path()[::-1])[0] == pytest.approx(10000)


def _with_stroke(c: Contour, a, b) -> np.ndarray:
    """The ideal cut plus a stray straight stroke from a to b (after a NaN gap)."""
    return np.vstack([c.path(), [[np.nan, np.nan], a, b]])


def test_lattice_counts_outside_vertices_cut_off():
    c = TESTBED["A"]  # its lowest point is at y ~ 30 mm
    free = lattice_score(c, _with_stroke(c, (29.0, 16.0), (71.4, 16.0)))  # isolates nothing
    corner = lattice_score(c, _with_stroke(c, (0.0, 30.0), (30.0, 0.0)))  # same length
    assert free < 0 and corner <= free - 15  # the corner's ~20-30 vertices fall off


def test_lattice_counts_inside_vertices_cut_off():
    short = lattice_score(CIRCLE, _with_stroke(CIRCLE, (35.0, 50.0), (65.0, 50.0)))
    across = lattice_score(CIRCLE, _with_stroke(CIRCLE, (15.0, 50.0), (85.0, 50.0)))
    # the longer stroke adds ~20 vertices of XOR; splitting the disc loses ~half its inside
    assert short < 0 and across <= short - 40


def test_material_path_must_be_k_by_2():
    with pytest.raises(ValueError, match="material_path must be"):
        symmetric_difference_mm2(LINE, np.zeros((4, 3)))
