"""The draw-spread table (scripts/draw_spread.py): MDRLT's results per draw, its range and
best counts, and a refusal of folders that are not the same evaluation."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "scripts"))
import draw_spread as ds  # noqa: E402

from mdrlt.errors import MdrltError  # noqa: E402
from tests.test_learning_targets import SHAPES  # noqa: E402

SCRIPT = Path(__file__).resolve().parents[1] / "scripts" / "draw_spread.py"


def write_draw(root: Path, mdrlt2: dict, sdrlt: float | None = None):
    """SHAPES' results with MDRLT-2's means replaced by `mdrlt2` (and SDRLT's, for one)."""
    for name, methods in SHAPES.items():
        d = root / "contours" / name
        d.mkdir(parents=True)
        for m, (mean, std) in methods.items():
            mean = mdrlt2.get(name, mean) if m == "mdrlt2" else mean
            mean = sdrlt if m == "sdrlt" and sdrlt is not None else mean
            (d / f"{m}.json").write_text(json.dumps(dict(
                mean_symmetric_difference_mm2=mean, std_symmetric_difference_mm2=std)))
    return root


def test_each_draw_is_tabled_with_the_range_and_the_best_counts(tmp_path):
    a = write_draw(tmp_path / "a", {})  # "one": MDRLT-2 ties SDRLT at 50, "two": best at 80
    b = write_draw(tmp_path / "b", {"one": 58.0, "two": 70.0})  # "one": SDRLT best
    lines = ds.tables(ds.load([a, b]), [a, b])
    row = {line.split(" | ")[0].lstrip("| "): line for line in lines if line.startswith("| ")}
    assert "| 50.0 / 58.0 | 8.0 | 2.0 | 1 of 2 |" in row["one"]
    assert "| 80.0 / 70.0 | 10.0 | 1.0 | 2 of 2 |" in row["two"]
    assert "best in every folder on 1 of 2 shapes, in none on 0" in "\n".join(lines)
    rows = [row[str(a)], row[str(b)]]
    assert rows[0].endswith("| 2 of 2 |") and rows[1].endswith("| 1 of 2 |")
    # MDRLT-2's gain: (.5 + .6) / 2 in a, (.42 + .65) / 2 in b
    assert "+0.550" in rows[0] and "+0.535" in rows[1]
    assert not any(line.startswith("Left out") for line in lines)


def test_a_contour_one_folder_has_not_finished_is_left_out_and_named(tmp_path):
    a = write_draw(tmp_path / "a", {})
    b = write_draw(tmp_path / "b", {})
    (b / "contours" / "two" / "mdrlt2.json").unlink()
    lines = ds.tables(ds.load([a, b]), [a, b])
    assert "Left out, not finished in every folder: two." in lines
    assert "best in every folder on 1 of 1 shapes" in "\n".join(lines)


def test_folders_with_other_single_point_results_are_refused(tmp_path):
    a = write_draw(tmp_path / "a", {})
    b = write_draw(tmp_path / "b", {}, sdrlt=49.0)
    with pytest.raises(MdrltError, match="baselines or SDRLT differ"):
        ds.load([a, b])
    run = subprocess.run([sys.executable, str(SCRIPT), str(a), str(b)], capture_output=True,
                         text=True)
    assert run.returncode == 2 and len(run.stderr.strip().splitlines()) == 1
