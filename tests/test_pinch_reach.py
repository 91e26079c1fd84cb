"""scripts/pinch_reach.py measures SDRLT's pinch point against the multi-point searches' radius
d: its distance to the nearest segment, whether MDRLT-1 drew it (and from how many vertices),
and where SDRLT won."""

import json
import subprocess
import sys
from pathlib import Path

SCRIPTS = Path(__file__).resolve().parents[1] / "scripts"
sys.path.insert(0, str(SCRIPTS))
import pinch_reach  # noqa: E402

from mdrlt.config import Config  # noqa: E402

#: two segments, (0, 30) -> (70, 50) and (70, 50) -> (40, 100), cut second first
POINTS = [[0.0, 30.0], [70.0, 50.0], [40.0, 100.0]]


def _json(path: Path, obj):
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(obj))


def write_run(root: Path, sdrlt_pinch, scores):
    d = root / "contours" / "v"
    _json(d / "search_mdrlt1" / "manifest.json", dict(
        contour="v", contour_points=POINTS, closed=False, order=[1, 0],
        config=Config().to_dict(),
        profile=dict(d_frac=0.2), drawn=[[[60.0, 60.0]], [[10.0, 40.0], [35.0, 35.0]]]))
    _json(d / "search_mdrlt1" / "selection.json",
          dict(pinch_points=[[60.0, 60.0], [35.0, 35.0]]))
    _json(d / "search_sdrlt" / "selection.json", dict(pinch_points=[sdrlt_pinch]))
    for m, mean in scores.items():
        _json(d / f"{m}.json", dict(mean_symmetric_difference_mm2=mean,
                                    **({"same_as": "mdrlt1"} if m == "mdrlt2" else {})))


def test_a_point_beyond_d_of_every_segment_is_out_of_reach(tmp_path):
    write_run(tmp_path, [10.0, 90.0], dict(sdrlt=50.0, mdrlt1=70.0, mdrlt2=60.0))
    res = pinch_reach.finished_methods(tmp_path)["v"]
    row = pinch_reach.reach(tmp_path, "v", res)
    assert row["d_mm"] == 20.0 and row["segments"] == 2
    assert row["sdrlt_to_segment_mm"] > 20.0 and not row["sdrlt_in_reach"]
    assert not row["sdrlt_drawn"]
    assert len(row["pool"]) == 2 and all(50 < n < 625 for n in row["pool"])  # within d
    # each MDRLT-1 stroke's point against its own segment (order [1, 0])
    assert row["mdrlt1_to_segment_mm"][0] < 10.0 and row["mdrlt1_to_segment_mm"][1] < 10.0
    s = pinch_reach.summary([row])
    assert s["sdrlt_beats_mdrlt2"] == s["out_of_reach"] == s["not_drawn"] == ["v"]


def test_a_drawn_point_in_reach_where_mdrlt2_wins(tmp_path):
    write_run(tmp_path, [10.0, 40.0], dict(sdrlt=50.0, mdrlt1=45.0, mdrlt2=40.0))
    row = pinch_reach.reach(tmp_path, "v", pinch_reach.finished_methods(tmp_path)["v"])
    assert row["sdrlt_in_reach"] and row["sdrlt_drawn"]
    assert pinch_reach.summary([row])["sdrlt_beats_mdrlt2"] == []


def test_a_folder_without_results_exits_2_with_one_line(tmp_path):
    (tmp_path / "contours").mkdir()
    p = subprocess.run([sys.executable, str(SCRIPTS / "pinch_reach.py"), str(tmp_path)],
                       capture_output=True, text=True)
    assert p.returncode == 2 and p.stderr.count("\n") == 1 and "no contour" in p.stderr
