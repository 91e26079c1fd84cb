"""scripts/evaluation_time.py finds every finalist's phases, in a `shared` search's layout
(trained from holding still under `still/`, fine-tuned under `finetune/`) as in `pull3`'s."""

import json
import os
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "scripts"))
import evaluation_time as et  # noqa: E402


def _file(path: Path, text: str, t: float):
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)
    os.utime(path, (t, t))


def _trained(d: Path, wall_s: list, t_nominal: float, t_done: float):
    rows = "\n".join(f"{k},{w}" for k, w in enumerate(wall_s))
    _file(d / "progress.csv", f"iteration,wall_s\n{rows}\n", t_nominal - 1)
    _file(d / "nominal_scores.json", "{}", t_nominal)
    _file(d / "result.json", "{}", t_done)


def test_a_shared_search_counts_its_fine_tunes_and_its_still_start_finalists(tmp_path):
    s = tmp_path / "search_sdrlt" / "candidates"
    for c in ("0_00", "0_01"):  # ranked: cut with the shared policy and held still
        _file(s / c / "result.json", "{}", 1000.0)
        _file(s / c / "still" / "result.json", "{}", 1010.0)
    grid = dict(grid=[[0.0, 0.0], [1.0, 0.0]], search="grid", base_offset_mm=[0.0, 0.0],
                scores_mm2=[1.0, 2.0])
    _file(s / "0_00" / "still" / "train_base.json", json.dumps(grid), 1030.0)
    _trained(s / "0_00" / "still" / "train", [40.0, 50.0], 1130.0, 1136.0)
    _trained(s / "0_01" / "finetune", [30.0], 1170.0, 1174.0)
    phases = et.finalists(tmp_path / "search_sdrlt")
    assert [p["training"] for p in phases] == [90.0, 30.0]
    assert [p["base"] for p in phases] == [20.0, 0.0]  # the fine-tune searched no offset
    assert [p["selection"] for p in phases] == [6.0, 4.0]


def test_a_paths_finalist_counts_its_path_search_between_its_offset_search_and_training(
        tmp_path):
    s = tmp_path / "search_sdrlt" / "candidates"
    _file(s / "0_00" / "result.json", "{}", 1000.0)
    grid = dict(grid=[[0.0, 0.0], [1.0, 0.0]], search="grid", base_offset_mm=[0.0, 0.0],
                scores_mm2=[1.0, 2.0])
    _file(s / "0_00" / "train_base.json", json.dumps(grid), 1020.0)
    _file(s / "0_00" / "train_path.json", "{}", 1065.0)
    _trained(s / "0_00" / "train", [40.0], 1110.0, 1116.0)
    phase, = et.finalists(tmp_path / "search_sdrlt")
    assert (phase["base"], phase["path"], phase["training"], phase["selection"]) == \
        (20.0, 45.0, 40.0, 6.0)


def test_a_refined_search_counts_its_stroke_paths_from_its_last_combination(tmp_path):
    s = tmp_path / "search_mdrlt1"
    _file(s / "combinations" / "00-00.json", "{}", 1000.0)
    _file(s / "combinations" / "01-00.json", "{}", 1010.0)
    _file(s / "stroke_paths" / "0.json", "{}", 1050.0)
    _file(s / "stroke_paths" / "1.json", "{}", 1090.0)
    assert et.stroke_paths(s) == 80.0
    _file(s / "stroke_paths" / "1.json", "{}", 5000.0)  # stopped and resumed
    assert et.stroke_paths(s) is None and et.stroke_paths(tmp_path / "search_sdrlt") is None


def test_a_paper_search_counts_each_candidate_trained_in_its_own_folder(tmp_path):
    s = tmp_path / "search_sdrlt" / "candidates"
    _trained(s / "0_00", [20.0, 26.5], 1100.0, 1101.0)
    _trained(s / "0_01", [40.0], 1200.0, 1201.0)
    _file(s / "0_02" / "progress.csv", "iteration,wall_s\n0,9.0\n", 1250.0)  # still training
    _file(s / "0_03" / "result.json", "{}", 1260.0)  # ranked held still, not trained
    assert et.candidate_policies(tmp_path / "search_sdrlt") == [46.5, 40.0]
    assert et.finalists(tmp_path / "search_sdrlt") == []  # no finalist phases to time
