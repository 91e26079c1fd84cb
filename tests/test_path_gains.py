"""scripts/path_gains.py reads a `paths` finalist's four nominal scores: held still, at its
base offset (the path search's start), along its path and with its trained residual policy;
and a `refined` search's stroke paths."""

import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "scripts"))
import path_gains  # noqa: E402


def _json(path: Path, obj):
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(obj))


def test_a_finalist_reads_still_offset_path_and_trained_and_the_gate(tmp_path):
    for name, trained, sel in (("0_00", 60.0, 70.0), ("0_01", 95.0, 99.0)):
        c = tmp_path / "candidates" / name
        _json(c / "result.json", dict(score_mm2=100.0, unstable=False))
        _json(c / "train_path.json", dict(scores_mm2=[90.0, 80.0, 75.0, 85.0]))
        _json(c / "train" / "result.json", dict(score_mm2=trained, unstable=False,
                                                selection_mm2=sel, untrained_selection_mm2=98.0))
    _json(tmp_path / "candidates" / "0_02" / "result.json", dict(score_mm2=120.0))  # not a finalist
    a, b = path_gains.finalists(tmp_path)
    assert a == dict(still=100.0, offset=90.0, path=75.0, trained=60.0, kept=True,
                     cuts="trained")
    assert b["trained"] == 95.0 and not b["kept"]  # worse than still on the selection trials
    assert b["cuts"] == "still"  # its start: holding still, without a path start


def test_a_path_start_search_reads_the_gate_against_the_path(tmp_path):
    c = tmp_path / "candidates" / "0_00"
    _json(tmp_path / "manifest.json", dict(profile=dict(path_start=True)))
    _json(c / "result.json", dict(score_mm2=100.0, unstable=False))
    _json(c / "train_path.json", dict(scores_mm2=[90.0, 80.0, 75.0, 85.0]))
    _json(c / "train" / "result.json", dict(
        score_mm2=70.0, unstable=False, selection_mm2=90.0, untrained_selection_mm2=98.0,
        untrained_selection_trials_mm2=[98.0], path_score_mm2=75.0, path_unstable=False,
        path_selection_mm2=85.0, path_selection_trials_mm2=[85.0]))
    fin, = path_gains.finalists(tmp_path)
    assert not fin["kept"] and fin["cuts"] == "path"  # better than still, not its path
    assert path_gains.REFUSED[fin["cuts"]] == " (refused: its path)"


def test_a_refined_search_reads_its_strokes_from_before_the_first_to_after_the_last_kept(
        tmp_path):
    rec = lambda kept, before, after: dict(kept=kept, before_nominal_mm2=before,  # noqa: E731
                                           nominal_mm2=after, before_selection_mm2=before + 1,
                                           selection_mm2=after + 1)
    _json(tmp_path / "selection.json", dict(stroke_paths=[
        rec(True, 100.0, 90.0), rec(True, 90.0, 80.0), rec(False, 80.0, 85.0)]))
    assert path_gains.stroke_paths(tmp_path) == dict(strokes=3, kept=2, first_kept=True,
                                                     nominal=100.0,
                                                     refined=80.0, selection=101.0,
                                                     refined_selection=81.0)
    _json(tmp_path / "selection.json", dict(stroke_paths=[rec(False, 50.0, 60.0)]))
    assert path_gains.stroke_paths(tmp_path)["refined"] == 50.0  # none kept: as chosen
    _json(tmp_path / "selection.json", dict(policies=[None]))
    assert path_gains.stroke_paths(tmp_path) is None


def test_a_multi_point_finalist_off_holding_still_reads_its_offset_and_its_gate(tmp_path):
    _json(tmp_path / "manifest.json", dict(profile=dict(path_start=True, offset_start=True)))
    grid = [[0.0, 0.0], [2.0, 0.0], [0.0, 2.0]]
    for name, off, sel in (("0_00", [2.0, 0.0], 90.0), ("1_00", [0.0, 0.0], 80.0)):
        c = tmp_path / "candidates" / name
        _json(c / "result.json", dict(score_mm2=100.0, unstable=False))
        _json(c / "train_base.json", dict(grid=grid, scores_mm2=[100.0, 88.0, 99.0],
                                          base_offset_mm=off))
        _json(c / "train" / "result.json", dict(
            score_mm2=70.0, unstable=False, base_offset_mm=off, selection_mm2=sel,
            untrained_selection_mm2=98.0, untrained_selection_trials_mm2=[98.0],
            path_score_mm2=88.0, path_unstable=False, path_selection_mm2=85.0,
            path_selection_trials_mm2=[85.0]))
    assert path_gains.finalists(tmp_path) == []  # no path searched
    fin, = path_gains.finalists(tmp_path, paths=False)  # 1_00 kept holding still: not one
    assert fin == dict(still=100.0, offset=88.0, path=None, trained=70.0, kept=False,
                       cuts="offset")  # better than still on the selection trials, not its offset
    assert path_gains.REFUSED[fin["cuts"]] == " (refused: its offset)"


def test_a_searchs_residuals_around_its_stroke_paths_are_tabled_and_counted(tmp_path, capsys):
    rec = lambda k, kept, before, after: dict(  # noqa: E731
        stroke=k, kept=kept, policy=f"stroke_paths/{k}_residual/policy.zip",
        before_nominal_mm2=before, nominal_mm2=after, before_selection_mm2=before + 2,
        selection_mm2=after + (1 if kept else 5), stroke_mm2=10.0)
    recs = [rec(0, True, 100.0, 90.0), rec(1, False, 90.0, 88.0)]
    _json(tmp_path / "selection.json", dict(stroke_residuals=recs))
    assert path_gains.stroke_residuals(tmp_path) == recs
    _json(tmp_path / "selection.json", dict(stroke_paths=[]))
    assert path_gains.stroke_residuals(tmp_path) == []
    path_gains._residual_lines([("H", "mdrlt1", r) for r in recs])
    out = capsys.readouterr().out
    assert "| H | MDRLT-1 | 1 | 100.0 → 90.0 | 102.0 → 91.0 | yes |" in out
    assert "| H | MDRLT-1 | 2 | 90.0 → 88.0 | 92.0 → 93.0 | no |" in out
    # both cut the nominal episode better, one the selection trials; one kept
    assert "2 residuals around stroke paths; better than the path on the nominal episode 2, " \
           "on the selection trials 1, kept 1" in out
    assert "- first strokes: 1, better on the nominal episode 1, kept 1, over 20 % worse on " \
           "it 0" in out and "- later strokes: 1, better" in out
