"""The path start (`SearchProfile.path_start`): an SDRLT finalist with a pull path learns a
residual around it, so its untrained start is the path, not holding still. Its policy is kept
only where it beats the path; refused, it cuts along the path where that beats holding still
on the selection trials; a finalist trained under the earlier rule gets its path's scores
without training again."""

import json
import shutil
from dataclasses import replace

import pytest

from mdrlt.config import Config
from mdrlt.contours import load_contour
from mdrlt.registry import CANDIDATES_IGNORE, PROFILES, PathSearch, SearchProfile, method_cost
from mdrlt.rundir import record
from mdrlt.search import jobs, multipoint
from mdrlt.search.jobs import CandidateJob, cuts_with, gate_view
from mdrlt.train import TrainConfig
from tests.test_learning import LINE, SMALL, TARGETS
from tests.test_stroke_paths import reproduce_reusing

TINY = PathSearch(knots=2, rounds=1, samples=3, elite=2, std_mm=1.0)
PATH = [[1.0, 0.0], [2.0, -1.0]]
#: a finalist's result: its policy's scores, holding still's on the selection trials (the
#: start of the earlier rule) and its path's
RESULT = dict(index=0, segment=None, pinch_mm=[50.0, 50.0], score_mm2=40.0, unstable=False,
              base_offset_mm=[1.0, 0.0], base_path_mm=PATH, selection_mm2=44.0,
              untrained_selection_mm2=50.0, untrained_selection_trials_mm2=[50.0],
              path_score_mm2=45.0, path_unstable=False, path_selection_mm2=46.0,
              path_selection_trials_mm2=[46.0])
HELD = dict(index=0, segment=None, pinch_mm=[50.0, 50.0], score_mm2=49.0, unstable=False)


def _finalist(tmp_path, monkeypatch, path_start: bool, **res):
    """The (job, result) one trained finalist cuts with, its training's result `res`."""
    job = CandidateJob(LINE, TARGETS, None, str(tmp_path / "0_00"), 0, 0)
    monkeypatch.setattr(multipoint, "run_jobs", lambda *a, **k: [{**RESULT, **res}])
    (j, r), = multipoint._train_finalists([[(job, HELD)]], 1, TrainConfig(), 5,
                                         ((), "grid", TINY), None, "local", 1, None, "", True,
                                         path_start)[0][0]
    return j, r


def test_the_policy_is_kept_only_where_it_beats_its_path(tmp_path, monkeypatch):
    j, r = _finalist(tmp_path, monkeypatch, True)
    assert j.policy is not None and [list(k) for k in j.task.base_path_mm] == PATH
    assert r["selection_mm2"] == 44.0


def test_refused_it_cuts_along_its_path_where_that_beats_holding_still(tmp_path, monkeypatch):
    # better than holding still (47 < 50), worse than its path (47 > 46): kept by the
    # earlier rule, refused for the path by this one
    j, r = _finalist(tmp_path, monkeypatch, False, selection_mm2=47.0)
    assert j.policy is not None
    j, r = _finalist(tmp_path, monkeypatch, True, selection_mm2=47.0)
    assert j.policy is None and [list(k) for k in j.task.base_path_mm] == PATH
    assert j.task.base_offset_mm == (1.0, 0.0)
    assert r["score_mm2"] == 45.0 and r["selection_mm2"] == 46.0  # the path's own scores
    # the nominal episode counts too: cut worse than the path there, the policy is refused
    j, r = _finalist(tmp_path, monkeypatch, True, score_mm2=45.5)
    assert j.policy is None and r["selection_mm2"] == 46.0


def test_where_neither_beats_holding_still_it_holds_still(tmp_path, monkeypatch):
    j, r = _finalist(tmp_path, monkeypatch, True, selection_mm2=51.0, path_selection_mm2=52.0)
    assert j.policy is None and j.task.base_path_mm == () and j.task.base_offset_mm == (0, 0)
    assert r["score_mm2"] == 49.0 and r["selection_mm2"] == 50.0
    assert j.out_dir == str(tmp_path / "0_00")  # the candidate as it was scored


def test_the_gate_sees_the_path_as_the_start_only_with_the_rule():
    assert gate_view(RESULT, False) is RESULT
    seen = gate_view(RESULT, True)
    assert seen["untrained_selection_mm2"] == 46.0 and seen["still_selection_mm2"] == 50.0
    assert cuts_with(gate_view({**RESULT, "selection_mm2": 47.0}, True), HELD) == "start"
    assert cuts_with({**RESULT, "selection_mm2": 47.0}, HELD) == "trained"
    no_path = {k: v for k, v in RESULT.items() if not k.startswith("path_")}
    assert gate_view(no_path, True) is no_path  # not scored: as it is


def test_the_profile_needs_a_path_and_selection_trials_and_records_only_when_set():
    assert PROFILES["pathstart"].path_start and "path_start" not in record(PROFILES["refined"])
    assert record(PROFILES["pathstart"])["path_start"] is True
    with pytest.raises(ValueError, match="path_start"):
        replace(PROFILES["pull3"], path_start=True)
    with pytest.raises(ValueError, match="path_start"):
        replace(PROFILES["paths"], path_start=True, selection_trials=0)
    assert "profile.search.path_start" in CANDIDATES_IGNORE["sdrlt"]
    c = load_contour("H")  # the path start: 3 finalists x (1 nominal + 5 selection trials)
    for trained in (True, False):
        assert method_cost(c, "sdrlt", 1, 0, "pathstart", trained)["episodes"] - \
            method_cost(c, "sdrlt", 1, 0, "refined", trained)["episodes"] == 18
    assert method_cost(c, "mdrlt1", 1, 0, "pathstart") == method_cost(c, "mdrlt1", 1, 0,
                                                                      "refined")


PROFILE = SearchProfile(m_two=2, m_more=2, sdrlt_candidates=2, iterations=1, batch=40,
                        discrete=False, offset_mm=8.0, log_std_init=-3.0, still_start=True,
                        finalists=1, keep="best", base_grid=2, selection_trials=2,
                        base_path=TINY)
VARIED = replace(SMALL, variation=Config().variation)


def test_a_search_under_the_earlier_rule_is_completed_without_training_again(tmp_path,
                                                                              monkeypatch):
    c = load_contour("H")
    monkeypatch.setitem(multipoint.PROFILES, "tiny_paths", PROFILE)
    monkeypatch.setitem(multipoint.PROFILES, "tiny_pathstart", replace(PROFILE, path_start=True))
    old, new = tmp_path / "old", tmp_path / "new"
    multipoint.run_search(c, "sdrlt", old, "tiny_paths", config=VARIED, workers=1, quiet=True)
    fin = next(old.glob("candidates/*/train")).relative_to(old)
    trained = json.loads((old / fin / "result.json").read_text())
    assert "path_score_mm2" not in trained  # the earlier rule does not score the path
    shutil.copytree(old / "candidates", new / "candidates")  # as `reproduce --reuse` does
    monkeypatch.setattr(jobs, "train_policy", lambda *a, **k: pytest.fail("trained again"))
    sel = multipoint.run_search(c, "sdrlt", new, "tiny_pathstart", config=VARIED, workers=1,
                                quiet=True)
    fin = new / fin
    res = json.loads((fin / "result.json").read_text())
    walk = json.loads((fin.parent / "train_path.json").read_text())
    assert res["path_score_mm2"] == pytest.approx(min(walk["scores_mm2"]))  # the path it found
    assert len(res["path_selection_trials_mm2"]) == 2
    assert {k: res[k] for k in trained} == trained  # the earlier scores are kept as they were
    held = json.loads((fin.parent / "result.json").read_text())
    kind = cuts_with(gate_view(res, True), held)
    assert (sel["policies"][0] is None) == (kind != "trained")
    assert bool(sel["base_paths_mm"][0]) == (kind != "still")
    nominal = multipoint.cut_with_run(c, new, "sdrlt", trials=1, seed=0, config=VARIED.nominal())
    assert nominal.trials[0].symmetric_difference_mm2 == pytest.approx(
        sel["best_symmetric_difference_mm2"], abs=1e-3)  # the evaluation cuts what it chose


def test_reproduce_reuses_every_method_but_sdrlt_and_sdrlt_its_trained_finalists(
        tmp_path, monkeypatch):
    from mdrlt import experiments
    from mdrlt.registry import IGNORES
    assert all("profile.search.path_start" in IGNORES[m] for m in ("ntb", "sfp", "mdrlt1",
                                                                   "mdrlt2"))
    old, new, res = reproduce_reusing(
        tmp_path, monkeypatch, PROFILE, replace(PROFILE, path_start=True), ("sfp", "sdrlt"),
        VARIED, lambda: monkeypatch.setattr(jobs, "train_policy",
                                            lambda *a, **k: pytest.fail("trained again")))
    assert res["sfp"]["reused_from"] == str(old)
    assert "reused_from" not in res["sdrlt"] and res["sdrlt"]["candidates_from"] == str(old)
    fin = next(experiments.search_path(new, "H", "sdrlt").glob("candidates/*/train"))
    assert "path_score_mm2" in json.loads((fin / "result.json").read_text())


def test_a_still_start_finalist_is_named_by_what_its_gate_cuts_with():
    from mdrlt.search.jobs import still_start_pick
    assert still_start_pick(RESULT, HELD, True) == "trained"  # 44 beats its path's 46
    assert still_start_pick({**RESULT, "selection_mm2": 47.0}, HELD, True) == "base"
    assert still_start_pick({**RESULT, "selection_mm2": 47.0}, HELD, False) == "trained"
    assert still_start_pick({**RESULT, "selection_mm2": 51.0, "path_selection_mm2": 52.0},
                            HELD, True) == "still"
