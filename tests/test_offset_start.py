"""The offset start (`SearchProfile.offset_start`): a multi-point finalist learns a residual
pull around its searched base offset, so its untrained start is holding that offset, not
holding still. Its policy is kept only where it beats the offset; refused, it holds the
offset (no policy) where that beats holding still on the selection trials; the evaluation
cuts what the search chose; a search trained without the rule is completed without training
again."""

import json
import shutil
from dataclasses import replace

import pytest

from mdrlt.contours import load_contour, split_segments
from mdrlt.registry import CANDIDATES_IGNORE, IGNORES, PROFILES, method_cost
from mdrlt.rundir import record
from mdrlt.search import jobs, multipoint
from mdrlt.search.jobs import CandidateJob, HoldBase, cut_combination
from mdrlt.train import TrainConfig
from tests.test_learning import LINE, TARGETS
from tests.test_path_start import PROFILE as PATH_PROFILE, VARIED

#: a segment finalist's result: its policy's scores, holding still's on the selection trials
#: and its offset's (`path_...`)
RESULT = dict(index=0, segment=0, pinch_mm=[50.0, 50.0], score_mm2=40.0, unstable=False,
              base_offset_mm=[2.0, 0.0], selection_mm2=47.0, untrained_selection_mm2=50.0,
              untrained_selection_trials_mm2=[50.0], path_score_mm2=45.0, path_unstable=False,
              path_selection_mm2=46.0, path_selection_trials_mm2=[46.0])
HELD = dict(index=0, segment=0, pinch_mm=[50.0, 50.0], score_mm2=49.0, unstable=False)
PROFILE = replace(PATH_PROFILE, base_path=None)  # a multi-point search's: no SDRLT path


def _finalists(tmp_path, monkeypatch, offset_start: bool, segment=0, **res):
    """The (job, result) a trained finalist cuts with and the job it trained as."""
    job = CandidateJob(LINE, replace(TARGETS, segment=segment), None, str(tmp_path / "0_00"),
                       0, 0)
    ran = []
    monkeypatch.setattr(multipoint, "run_jobs",
                        lambda f, js, *a, **k: ran.extend(js) or [{**RESULT, **res}])
    (j, r), = multipoint._train_finalists([[(job, HELD)]], 1, TrainConfig(), 5,
                                         ((), "grid", None), None, "local", 1, None, "", True,
                                         False, offset_start)[0][0]
    return j, r, ran[0]


def test_refused_for_its_offset_it_holds_the_offset_with_no_policy(tmp_path, monkeypatch):
    # better than holding still (47 < 50), worse than its offset (47 > 46)
    j, r, trained = _finalists(tmp_path, monkeypatch, False)
    assert j.policy is not None and not trained.offset_start
    j, r, trained = _finalists(tmp_path, monkeypatch, True)
    assert trained.offset_start and j.policy is None and j.task.base_offset_mm == (2.0, 0.0)
    assert r["score_mm2"] == 45.0 and r["selection_mm2"] == 46.0  # the offset's own scores
    j, r, _ = _finalists(tmp_path, monkeypatch, True, selection_mm2=45.0)
    assert j.policy is not None and j.task.base_offset_mm == (2.0, 0.0)  # it beats both
    j, r, _ = _finalists(tmp_path, monkeypatch, True, selection_mm2=51.0,
                         path_selection_mm2=52.0)  # neither beats holding still
    assert j.policy is None and j.task.base_offset_mm == (0.0, 0.0) and r["score_mm2"] == 49.0


def test_only_a_multi_point_finalist_whose_offset_moved_needs_the_start(tmp_path,
                                                                       monkeypatch):
    job = CandidateJob(LINE, replace(TARGETS, segment=0), TrainConfig(), "x", 0, 0,
                       selection_trials=2, offset_start=True)
    bare = {k: v for k, v in RESULT.items() if not k.startswith("path_")}
    assert jobs.needs_path_start(job, bare)
    assert not jobs.needs_path_start(job, RESULT)  # scored already
    assert not jobs.needs_path_start(job, {**bare, "base_offset_mm": [0.0, 0.0]})
    assert not jobs.needs_path_start(replace(job, offset_start=False), bare)
    _, _, whole = _finalists(tmp_path, monkeypatch, True, segment=None)
    assert not whole.offset_start  # SDRLT's finalists start from their paths (`path_start`)


def test_a_stroke_with_an_offset_and_no_policy_holds_the_offset():
    c = load_contour("H")
    n = len(split_segments(c))
    tasks = [replace(TARGETS, pinch_mm=(60.0, 50.0), segment=k, base_offset_mm=(0.0, -6.0))
             for k in range(n)]
    none = cut_combination(c, tasks, [None] * n, 0, 0)
    held = cut_combination(c, tasks, [HoldBase()] * n, 0, 0)
    still = cut_combination(c, [replace(t, base_offset_mm=(0.0, 0.0)) for t in tasks],
                            [None] * n, 0, 0)
    assert none.symmetric_difference_mm2 == held.symmetric_difference_mm2
    assert none.symmetric_difference_mm2 != still.symmetric_difference_mm2


def test_the_profile_needs_an_offset_search_and_only_the_multi_point_methods_read_it():
    assert PROFILES["basestart"].offset_start and PROFILES["basestart"].path_start
    assert "offset_start" not in record(PROFILES["pathstart"])
    with pytest.raises(ValueError, match="offset_start"):
        replace(PROFILES["pull3"], base_grid=0, offset_start=True)
    with pytest.raises(ValueError, match="offset_start"):
        replace(PROFILES["pathstart"], offset_start=True, selection_trials=0, path_start=False)
    key = "profile.search.offset_start"
    assert all(key in IGNORES[m] for m in ("ntb", "sfp", "stp", "sdrlt"))
    assert not any(key in IGNORES[m] for m in ("mdrlt1", "mdrlt2"))
    assert all(key in CANDIDATES_IGNORE[m] for m in ("mdrlt1", "mdrlt2"))
    c = load_contour("H")  # 2 strokes x 1 finalist x (1 nominal + 5 selection trials), at most
    assert method_cost(c, "mdrlt1", 1, 0, "basestart")["episodes"] - \
        method_cost(c, "mdrlt1", 1, 0, "pathstart")["episodes"] == 12
    assert method_cost(c, "sdrlt", 1, 0, "basestart") == method_cost(c, "sdrlt", 1, 0,
                                                                     "pathstart")


def test_a_search_without_the_rule_is_completed_without_training_again(tmp_path, monkeypatch):
    c = load_contour("H")
    monkeypatch.setitem(multipoint.PROFILES, "tiny_residual", PROFILE)
    monkeypatch.setitem(multipoint.PROFILES, "tiny_basestart",
                        replace(PROFILE, offset_start=True))
    # every finalist's offset search ends off holding still, so each needs its start
    monkeypatch.setattr(jobs, "best_base_offset", lambda job, grid, *a, **k: (
        (2.0, -2.0), {o: None for o in grid}))
    old, new = tmp_path / "old", tmp_path / "new"
    multipoint.run_search(c, "mdrlt1", old, "tiny_residual", config=VARIED, workers=1,
                          quiet=True)
    fins = sorted(p.relative_to(old) for p in old.glob("candidates/*/train"))
    before = {f: json.loads((old / f / "result.json").read_text()) for f in fins}
    assert fins and not any("path_score_mm2" in r for r in before.values())
    shutil.copytree(old / "candidates", new / "candidates")  # as `reproduce --reuse` does
    monkeypatch.setattr(jobs, "train_policy", lambda *a, **k: pytest.fail("trained again"))
    sel = multipoint.run_search(c, "mdrlt1", new, "tiny_basestart", config=VARIED, workers=1,
                                quiet=True)
    for f in fins:
        res = json.loads((new / f / "result.json").read_text())
        assert len(res["path_selection_trials_mm2"]) == 2
        assert {k: res[k] for k in before[f]} == before[f]  # kept as they were
    for o, p in zip(sel["base_offsets_mm"], sel["policies"]):  # its offset, or held still
        assert o == [2.0, -2.0] or (p is None and o == [0.0, 0.0])
    nominal = multipoint.cut_with_run(c, new, "mdrlt1", trials=1, seed=0,
                                      config=VARIED.nominal())
    assert nominal.trials[0].symmetric_difference_mm2 == pytest.approx(
        sel["best_symmetric_difference_mm2"], abs=1e-3)  # the evaluation cuts what it chose
