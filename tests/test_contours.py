"""Contours: the testbed, loaders (JSON, Berkeley .npz), errors, and segmentation."""

import json
from math import factorial
from pathlib import Path

import numpy as np
import pytest

from mdrlt.contours import (Contour, candidate_orders, get_testbed, joint_points, load_contour,
                            plan_path, save_contour_json, split_segments, testbed_names)
from mdrlt.errors import ContourError

ANCHORS = Path(__file__).parents[2] / "shared" / "anchor-contours"
#: segment counts of the Berkeley anchor contours (split at the exact extrema of x)
ANCHOR_SEGMENTS = {3: 2, 7: 4, 8: 2, 9: 2, 10: 2, 11: 2, 12: 1, 14: 4, 16: 4, 17: 2, 18: 2,
                   19: 1, 20: 1, 21: 1}
TESTBED = get_testbed()


def assert_monotone_cover(contour: Contour, segments, tol: float = 0.0):
    """Each segment monotone in x (within tol); together they cover the path, sharing joints."""
    for s in segments:
        dx = np.diff(s.points[:, 0])
        assert np.all(dx >= -tol - 1e-9) or np.all(dx <= tol + 1e-9), f"segment {s.index}"
    for a, b in zip(segments, segments[1:]):
        np.testing.assert_array_equal(a.points[-1], b.points[0])
    joined = np.vstack([segments[0].points] + [s.points[1:] for s in segments[1:]])
    assert [s.index for s in segments] == list(range(len(segments)))
    if contour.closed:
        np.testing.assert_array_equal(joined[0], joined[-1])
        k = int(np.flatnonzero(np.all(contour.points == joined[0], axis=1))[0])
        np.testing.assert_array_equal(joined[:-1], np.roll(contour.points, -k, axis=0))
    else:
        np.testing.assert_array_equal(joined, contour.path())


# ------------------------------------------------------------------------------------ testbed
def test_testbed_names_and_kinds():
    assert testbed_names() == list("ABCDEFGHIJKLMN") == list(TESTBED)
    assert sum(c.closed for c in TESTBED.values()) == 7
    counts = {closed: sorted({len(split_segments(c)) for c in TESTBED.values()
                              if c.closed == closed}) for closed in (True, False)}
    assert counts == {True: [2, 4], False: [2, 3, 4]}  # a mix (a loop always has an even count)


@pytest.mark.parametrize("name", testbed_names())
def test_testbed_contour(name):
    c = TESTBED[name]
    c.validate()
    assert c.sheet_mm == (100.0, 100.0) and 40 <= len(c.points) <= 150 and c.line.is_simple
    steps = np.linalg.norm(np.diff(c.path(), axis=0), axis=1)
    assert steps.max() <= 2.0 + 1e-9
    if c.closed:
        assert c.points.min() >= 12.0 and c.points.max() <= 88.0
    else:
        ends = np.array([c.points[0], c.points[-1]])
        assert np.all(np.min(np.hstack([ends, 100 - ends]), axis=1) < 1e-9)  # on the sheet edge
    segments = split_segments(c)
    assert 2 <= len(segments) <= 4
    assert_monotone_cover(c, segments)


def test_testbed_lookup_is_case_insensitive_and_scales():
    assert load_contour("a") is load_contour("A") is TESTBED["A"]
    big = load_contour("h", sheet_mm=(200, 100))
    assert big.sheet_mm == (200.0, 100.0)
    np.testing.assert_allclose(big.points, TESTBED["H"].points * [2, 1])


def test_unknown_testbed_name_lists_valid_names():
    with pytest.raises(ContourError, match=r"Z: unknown contour.*A, B, C.*N"):
        load_contour("Z")


# ------------------------------------------------------------------------------------ anchors
@pytest.mark.skipif(not ANCHORS.is_dir(), reason="anchor contours not present")
@pytest.mark.parametrize("number", sorted(ANCHOR_SEGMENTS))
def test_anchor_contours_load_and_split(number):
    path = ANCHORS / f"pts_{number}.npz"
    c = load_contour(path)
    grid = np.load(path)["points"][:, :2]
    assert c.name == f"pts_{number}" and c.source == str(path)
    assert c.closed == (number <= 10)
    np.testing.assert_allclose(c.points[0], grid[0] * 100 / 49)
    segments = split_segments(c)
    assert len(segments) == ANCHOR_SEGMENTS[number]
    assert_monotone_cover(c, segments)
    assert len(joint_points(c, segments)) == len(segments) - (not c.closed)


# ------------------------------------------------------------------------------- JSON files
@pytest.mark.parametrize("name", ["B", "K"])
def test_json_round_trip(tmp_path, name):
    c = TESTBED[name]
    path = save_contour_json(c, tmp_path / "c.json")
    data = json.loads(path.read_text())
    assert data["closed"] == c.closed and data["name"] == name
    assert (data["points"][0] == data["points"][-1]) == c.closed  # a loop repeats its start
    back = load_contour(path)
    assert (back.name, back.closed, back.source) == (name, c.closed, str(path))
    np.testing.assert_array_equal(back.points, c.points)


def test_json_name_defaults_to_file_stem(tmp_path):
    path = tmp_path / "line.json"
    path.write_text(json.dumps({"closed": False, "points": [[50, 100], [50, 0]]}))
    c = load_contour(str(path))
    assert c.name == "line" and not c.closed and len(c.points) == 2


SQUARE = [[20, 20], [80, 20], [80, 80], [20, 80]]
BAD_JSON = {
    "corrupt": ('{"closed": true, "points": [', "not valid JSON (line 1"),
    "not_object": ("[[1, 2], [3, 4]]", "expected a JSON object"),
    "no_points": ('{"closed": true}', "missing key 'points'"),
    "no_keys": ("{}", "missing keys 'closed', 'points'"),
    "closed_str": ({"closed": "yes", "points": SQUARE}, "'closed' must be true or false"),
    "points_str": ({"closed": False, "points": "abc"}, "'points' must be a list"),
    "point_str": ({"closed": False, "points": [["a", 1], [2, 3]]}, "point 0 must be a pair"),
    "point_3d": ({"closed": False, "points": [[50, 100], [50, 0, 0]]}, "point 1 must be a pair"),
    "name_int": ({"name": 3, "closed": False, "points": [[50, 100], [50, 0]]}, "'name' must be"),
    "one_point": ({"closed": False, "points": [[50, 100]]}, "at least 2 points, got 1"),
    "nan": ('{"closed": false, "points": [[50, 100], [NaN, 0]]}', "point 1 is not finite"),
    "outside": ({"closed": False, "points": [[50, 100], [50, -10]]}, "outside the 100 x 100 mm"),
    "self_crossing": ({"closed": False, "points": [[0, 50], [60, 50], [60, 80], [40, 80], [40, 0]]},
                      "intersects itself"),
    "not_closing": ({"closed": True, "points": SQUARE}, "closed contour does not close"),
    "not_edge_to_edge": ({"closed": False, "points": [[50, 100], [50, 50]]}, "edge to edge"),
    "too_few_closed": ({"closed": True, "points": [[20, 20], [80, 20], [20, 20]]},
                       "at least 3 distinct points"),
}


@pytest.mark.parametrize("case", sorted(BAD_JSON))
def test_bad_json_names_file_and_problem(tmp_path, case):
    content, problem = BAD_JSON[case]
    path = tmp_path / f"{case}.json"
    path.write_text(content if isinstance(content, str) else json.dumps(content))
    with pytest.raises(ContourError) as err:
        load_contour(path)
    message = str(err.value)
    assert message.startswith(f"{path}: ") and problem in message and "\n" not in message


def test_closed_json_with_repeated_end_is_accepted(tmp_path):
    path = tmp_path / "square.json"
    path.write_text(json.dumps({"closed": True, "points": SQUARE + SQUARE[:1]}))
    c = load_contour(path)
    assert c.closed and len(c.points) == 4 and c.ideal_region().area == pytest.approx(3600)


def _write_npz(path: Path, **arrays):
    with open(path, "wb") as f:
        np.savez(f, **arrays)


@pytest.mark.parametrize("case, problem", [
    ("missing", "no such file"),
    ("unknown_ext", "unknown contour format '.txt'"),
    ("corrupt_npz", "not a readable .npz file"),
    ("npy_in_npz", "not an .npz archive (no zip signature)"),
    ("text_npz", "not an .npz archive (no zip signature)"),
    ("npz_no_points", "missing array 'points' (has: corners)"),
    ("npz_bad_shape", "'points' must be a numeric K x 3"),
    ("npz_one_point", "at least 2 points, got 1"),
    ("npz_outside", "outside the 100 x 100 mm"),
])
def test_bad_files_name_file_and_problem(tmp_path, case, problem):
    path = tmp_path / (f"{case}.txt" if case == "unknown_ext" else f"{case}.npz")
    corners = np.array([[0, 0, 0], [50, 0, 0], [0, 50, 0], [50, 50, 0]])
    if case == "unknown_ext":
        path.write_text("{}")
    elif case == "text_npz":
        path.write_text("points = [[1, 2], [3, 4]]")
    elif case == "corrupt_npz":
        path.write_bytes(b"PK\x03\x04 this is not really a zip archive")
    elif case == "npy_in_npz":
        with open(path, "wb") as f:
            np.save(f, corners)
    elif case == "npz_no_points":
        _write_npz(path, corners=corners)
    elif case == "npz_bad_shape":
        _write_npz(path, points=np.arange(5), corners=corners)
    elif case == "npz_one_point":
        _write_npz(path, points=np.array([[10, 49, 0]]), corners=corners)
    elif case == "npz_outside":
        _write_npz(path, points=np.array([[10, 49, 0], [10, 60, 0], [10, 0, 0]]), corners=corners)
    with pytest.raises(ContourError) as err:
        load_contour(path)
    message = str(err.value)
    assert message.startswith(f"{path}: ") and problem in message and "\n" not in message


def test_npz_open_contour_maps_grid_to_mm(tmp_path):
    path = tmp_path / "curve.npz"
    _write_npz(path, points=np.array([[10, 49, 0], [20, 25, 0], [30, 0, 0]]))
    c = load_contour(path, sheet_mm=(98.0, 49.0))
    assert not c.closed
    np.testing.assert_allclose(c.points, [[20, 49], [40, 25], [60, 0]])


# ------------------------------------------------------------------------------ segmentation
def _open(points) -> Contour:
    return Contour("t", np.asarray(points, float), closed=False)


def test_monotone_open_contour_is_one_segment():
    segments = split_segments(_open([[10, 100], [20, 60], [20, 40], [30, 0]]))
    assert len(segments) == 1 and segments[0].direction == 1


def test_plateau_at_an_extremum_splits_at_its_middle():
    c = _open([[10, 100], [30, 80], [40, 70], [40, 60], [40, 50], [40, 40], [40, 30], [20, 0]])
    segments = split_segments(c)
    assert len(segments) == 2 and [s.direction for s in segments] == [1, -1]
    np.testing.assert_array_equal(segments[0].points[-1], [40, 50])
    assert_monotone_cover(c, segments)


def test_loop_starts_at_its_leftmost_plateau():
    c = Contour("sq", np.array(SQUARE, float), closed=True)  # both sides are plateaus
    segments = split_segments(c)
    assert len(segments) == 2  # a two-vertex plateau splits at its first vertex in path order
    np.testing.assert_array_equal(segments[0].points[0], [20, 80])
    np.testing.assert_array_equal(joint_points(c, segments), [[80, 20], [20, 80]])
    assert_monotone_cover(c, segments)


def test_wiggle_below_tolerance_does_not_split():
    c = _open([[10, 100], [30, 80], [29.5, 70], [50, 50], [60, 0]])  # 0.5 mm step back
    assert len(split_segments(c)) == 3
    segments = split_segments(c, tol_mm=1.0)
    assert len(segments) == 1
    assert_monotone_cover(c, segments, tol=1.0)


def test_joint_points_open_and_closed():
    for c in TESTBED.values():
        segments = split_segments(c)
        joints = joint_points(c, segments)
        ends = [s.points[-1] for s in segments]
        np.testing.assert_array_equal(joints, ends if c.closed else ends[:-1])
        if c.closed:
            np.testing.assert_array_equal(joints[-1], segments[0].points[0])


@pytest.mark.parametrize("k", [1, 2, 3, 4])
def test_candidate_orders_enumerate_all_plans(k):
    plans = candidate_orders(k)
    assert len(plans) == len(set(plans)) == 2 * factorial(k)
    assert all(sorted(order) == list(range(k)) and isinstance(rev, bool) for order, rev in plans)


def test_plan_path_orders_and_reverses_strokes():
    segments = split_segments(TESTBED["I"])
    strokes = plan_path(segments, (2, 0, 1), reverse=True)
    for stroke, i in zip(strokes, (2, 0, 1)):
        np.testing.assert_array_equal(stroke, segments[i].points[::-1])
    forward = plan_path(segments, (0, 1, 2), reverse=False)
    np.testing.assert_array_equal(np.vstack([forward[0]] + [s[1:] for s in forward[1:]]),
                                  TESTBED["I"].path())
    with pytest.raises(ValueError):
        plan_path(segments, (0, 1), reverse=False)


def test_shipped_testbed_files_match_the_builtin_testbed():
    from pathlib import Path

    from mdrlt.contours import get_testbed, load_contour
    folder = Path(__file__).parents[1] / "assets" / "testbed"
    for name, c in get_testbed().items():
        f = load_contour(folder / f"{name}.json")
        assert f.closed == c.closed and np.allclose(f.points, c.points, atol=1e-6), name
