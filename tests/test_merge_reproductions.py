"""Pooling reproduction folders (scripts/merge_reproductions.py) gives the summary one
reproduction of all their contours gives, and refuses what does not belong together."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

from mdrlt.errors import MdrltError
from mdrlt.experiments import summarize, write_outputs

SCRIPTS = Path(__file__).resolve().parents[1] / "scripts"
sys.path.insert(0, str(SCRIPTS))
import merge_reproductions as mr  # noqa: E402

METHODS = ["ntb", "sfp", "sdrlt"]
SETTINGS = dict(trials=2, seed=0, profile="quick")


def result(*scores):
    return dict(trials=[dict(symmetric_difference_mm2=v, unstable=False) for v in scores],
                mean_symmetric_difference_mm2=sum(scores) / len(scores),
                std_symmetric_difference_mm2=abs(scores[0] - scores[1]) / 2)


RESULTS = {"A": dict(ntb=result(100, 110), sfp=result(60, 64), sdrlt=result(50, 70)),
           "H": dict(ntb=result(40, 44), sfp=result(38, 40), sdrlt=result(35, 37)),
           "K": dict(ntb=result(70, 70), sfp=result(72, 74), sdrlt=result(60, 62))}
CLOSED = dict(A=True, H=False, K=False)


def reproduction(folder: Path, names, settings=SETTINGS):
    """A folder as `mdrlt reproduce` leaves it: method results, then the summary."""
    for n in names:
        for m, r in RESULTS[n].items():
            (folder / "contours" / n).mkdir(parents=True, exist_ok=True)
            (folder / "contours" / n / f"{m}.json").write_text(json.dumps(r))
    write_outputs(summarize({n: RESULTS[n] for n in names}, METHODS, settings,
                            {n: CLOSED[n] for n in names}), folder)
    return folder


def test_pooled_halves_summarize_like_one_reproduction(tmp_path):
    a = reproduction(tmp_path / "a", ["A", "H"])
    b = reproduction(tmp_path / "b", ["K"])
    merged = mr.merge([a, b])
    whole = summarize(RESULTS, METHODS, SETTINGS, CLOSED)
    assert merged["overall"] == whole["overall"] and merged["contours"] == whole["contours"]
    assert merged["settings"]["merged_from"] == [str(a), str(b)]
    out = tmp_path / "ab"
    subprocess.run([sys.executable, str(SCRIPTS / "merge_reproductions.py"), str(a), str(b),
                    "--out", str(out)], check=True, capture_output=True)
    assert json.loads((out / "summary.json").read_text())["overall"] == whole["overall"]
    assert (out / "fig8.png").is_file() and "**" in (out / "table1.md").read_text()


def test_other_settings_overlaps_and_unfinished_folders_are_refused(tmp_path):
    a = reproduction(tmp_path / "a", ["A", "H"])
    with pytest.raises(MdrltError, match="other settings"):
        mr.merge([a, reproduction(tmp_path / "b", ["K"], dict(SETTINGS, trials=3))])
    with pytest.raises(MdrltError, match="contour H is in two folders"):
        mr.merge([a, reproduction(tmp_path / "c", ["H"])])
    (tmp_path / "d").mkdir()
    with pytest.raises(MdrltError, match="not a finished reproduction"):
        mr.merge([a, tmp_path / "d"])
    bad = subprocess.run([sys.executable, str(SCRIPTS / "merge_reproductions.py"), str(a),
                          str(tmp_path / "d"), "--out", str(tmp_path / "e")],
                         capture_output=True, text=True)
    assert bad.returncode == 2 and len(bad.stderr.strip().splitlines()) == 1
