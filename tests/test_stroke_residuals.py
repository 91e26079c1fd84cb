"""Residuals around the stroke paths (`SearchProfile.stroke_residuals`): after a multi-point
search's stroke paths, each stroke that follows a kept path with no policy trains a residual
pull around it, kept only where the whole contour then cuts the nominal episode and the
selection trials better; the evaluation cuts with what was kept, the phase resumes without
training again, and a profile that adds it reuses the trained candidates."""

import json
import shutil
from dataclasses import replace
from pathlib import Path

import pytest

from mdrlt import experiments
from mdrlt.contours import load_contour
from mdrlt.envs.suite import TensionTask
from mdrlt.errors import MdrltError
from mdrlt.registry import PROFILES, method_cost
from mdrlt.rundir import finished, record
from mdrlt.search import jobs, multipoint, stroke_paths
from mdrlt.search.jobs import HoldBase
from tests.test_learning import SMALL, TARGETS
from tests.test_stroke_paths import PROFILE as REFINED, VARIED, reproduce_reusing, search_h

#: (its policies keep their last weights: a kept best checkpoint may be the start, the path)
PROFILE = replace(REFINED, stroke_residuals=True, keep="last")


@pytest.fixture(scope="module")
def searched(tmp_path_factory):
    """An MDRLT-1 search of H with residuals around its kept stroke paths."""
    out = tmp_path_factory.mktemp("residuals") / "run"
    return out, search_h(out, PROFILE, "tiny_residuals")


def test_each_kept_path_trains_a_residual_kept_only_where_the_contour_cuts_both_better(
        searched):
    out, sel = searched
    paths, residuals = sel["stroke_paths"], sel["stroke_residuals"]
    following = [k for k, r in enumerate(paths) if r["kept"]]
    assert following and [r["stroke"] for r in residuals] == following
    last = paths[-1]
    before = (last["nominal_mm2"], last["selection_mm2"]) if last["kept"] else \
        (last["before_nominal_mm2"], last["before_selection_mm2"])
    for r in residuals:
        k = r["stroke"]
        assert (r["before_nominal_mm2"], r["before_selection_mm2"]) == before
        assert r["kept"] == (r["nominal_mm2"] < before[0] and r["selection_mm2"] < before[1])
        assert (out / r["policy"]).is_file() and r["policy"].startswith("stroke_paths/")
        # a kept residual cuts around its stroke's path; refused, the stroke follows the path
        assert sel["policies"][k] == (r["policy"] if r["kept"] else None)
        assert sel["base_paths_mm"][k] == paths[k]["base_path_mm"]
        if r["kept"]:
            before = (r["nominal_mm2"], r["selection_mm2"])
    assert sel["best_symmetric_difference_mm2"] == pytest.approx(before[0], abs=1e-3)


def test_the_evaluation_cuts_with_what_was_kept(searched):
    out, sel = searched
    nominal = multipoint.cut_with_run(load_contour("H"), out, "mdrlt1", trials=1, seed=0,
                                      config=VARIED.nominal())
    assert nominal.trials[0].symmetric_difference_mm2 == pytest.approx(
        sel["best_symmetric_difference_mm2"], abs=1e-3)


def test_a_kept_residual_cuts_otherwise_than_its_path(searched, monkeypatch, tmp_path):
    """Forced to keep the last residual (its gate's scores as they are), the nominal cut is
    that residual's record, not its path's."""
    out = tmp_path / "run"
    shutil.copytree(searched[0], out)
    f = out / "stroke_paths" / f"{searched[1]['stroke_residuals'][-1]['stroke']}_residual.json"
    f.write_text(json.dumps({**json.loads(f.read_text()), "kept": True}))
    monkeypatch.setitem(multipoint.PROFILES, "tiny_residuals", PROFILE)
    monkeypatch.setattr(stroke_paths, "run_candidate", lambda *a: pytest.fail("trained again"))
    sel = multipoint.run_search(load_contour("H"), "mdrlt1", out, "tiny_residuals",
                                config=VARIED, workers=1, quiet=True)
    last = sel["stroke_residuals"][-1]
    assert sel["policies"][last["stroke"]] == last["policy"]
    nominal = multipoint.cut_with_run(load_contour("H"), out, "mdrlt1", trials=1, seed=0,
                                      config=VARIED.nominal())
    assert nominal.trials[0].symmetric_difference_mm2 == pytest.approx(last["nominal_mm2"],
                                                                       abs=1e-3)
    assert last["nominal_mm2"] != last["before_nominal_mm2"]  # the residual moved the cut


def test_the_phase_resumes_without_training_again(searched, monkeypatch, tmp_path):
    out = tmp_path / "run"
    shutil.copytree(searched[0], out)
    monkeypatch.setitem(multipoint.PROFILES, "tiny_residuals", PROFILE)
    monkeypatch.setattr(stroke_paths, "run_candidate", lambda *a: pytest.fail("trained again"))
    again = multipoint.run_search(load_contour("H"), "mdrlt1", out, "tiny_residuals",
                                  config=VARIED, workers=1, quiet=True)
    assert {**again, "resumed_candidates": 0} == {**searched[1], "resumed_candidates": 0}


def test_the_profile_records_it_needs_stroke_paths_and_counts_its_policies():
    assert "stroke_residuals" not in record(PROFILES["pathstart"])  # earlier runs resume
    assert record(PROFILES["pathresidual"])["stroke_residuals"] is True
    c = load_contour("H")  # 2 strokes
    for m in ("mdrlt1", "mdrlt2"):
        a, b = method_cost(c, m, 1, 0, "pathresidual"), method_cost(c, m, 1, 0, "pathstart")
        assert a["policies"] - b["policies"] == 2
        assert a["episodes"] - b["episodes"] == 2 * (2 + 5)
        assert a["steps"] - b["steps"] == 2 * 10 * 500
        assert method_cost(c, m, 1, 0, "prefixresidual")["episodes"] == a["episodes"] + 1
    assert method_cost(c, "sdrlt", 1, 0, "pathresidual") == \
        method_cost(c, "sdrlt", 1, 0, "pathstart")
    with pytest.raises(ValueError, match="stroke_paths"):
        replace(PROFILE, stroke_paths=None)


def test_a_profile_adding_it_reuses_the_other_methods_and_the_trained_candidates(
        tmp_path, monkeypatch):
    def no_more_paths():  # the evaluation phase and the stroke paths are copied, not cut
        monkeypatch.setattr(stroke_paths, "search_stroke_path",
                            lambda *a: pytest.fail("searched again"))
        monkeypatch.setattr(multipoint, "score_combination", lambda job: finished(
            Path(job.out_path)) or pytest.fail("cut again"))

    old, new, res = reproduce_reusing(tmp_path, monkeypatch,
                                      replace(PROFILE, stroke_residuals=False), PROFILE,
                                      ("sfp", "mdrlt1"), between=no_more_paths)
    assert res["sfp"]["reused_from"] == str(old)
    assert "reused_from" not in res["mdrlt1"] and res["mdrlt1"]["candidates_from"] == str(old)
    a, b = (json.loads((experiments.search_path(f, "H", "mdrlt1") / "selection.json")
                       .read_text()) for f in (old, new))
    assert b["stroke_paths"] == a["stroke_paths"] and "stroke_residuals" in b


def _stroke_score(contour, tasks, policies, k: int, config) -> float:
    """Stroke `k`'s share of a combination's nominal cut (mm²)."""
    ep, tasks = jobs._combination_episode(contour, tasks, 0, 0, config)
    jobs.run_policies(ep, tasks, policies, until=k)
    return ep.partial_symmetric_difference_mm2(k + 1) - ep.partial_symmetric_difference_mm2(k)


def test_a_prefix_task_continues_the_combinations_strokes_before_it_bit_for_bit(tmp_path):
    c = load_contour("H")
    task = replace(TARGETS, config=SMALL.nominal())
    tasks = [replace(task, pinch_mm=(60.0, 50.0), segment=0,
                     base_path_mm=((0.0, 0.0), (0.0, -4.0))),
             replace(task, pinch_mm=(40.0, 55.0), segment=1)]
    combo = stroke_paths.Combination(tasks, [None, None])
    prefixed = stroke_paths.residual_task(c, combo, 1, 0, SMALL, tmp_path / "prefix.pkl")
    assert prefixed.prefix_pinches_mm == ((60.0, 50.0),)
    assert Path(prefixed.prefix_file).is_file()
    whole = _stroke_score(c, tasks, [None, None], 1, SMALL.nominal())
    job = jobs.CandidateJob(c, prefixed, None, str(tmp_path), 0, 0)
    assert jobs.candidate_score(job, HoldBase(), SMALL.nominal(), 0)[0] == whole
    # held still at its own pinch point, the strokes before it cut otherwise
    assert jobs.candidate_score(replace(job, task=tasks[1]), HoldBase(), SMALL.nominal(),
                                0)[0] != whole
    # the environment's episode starts where the combination's stroke starts
    env = TensionTask(c, prefixed)
    physics = env.make_physics()
    env.initialize_episode(physics)
    assert (physics.episode.stroke, len(physics.episode.cut_log)) == (1, len(
        jobs.combination_prefix(c, tasks, [None, None], 0, 0, SMALL.nominal(), 1).cut_log))
    with pytest.raises(MdrltError, match="nominal"):  # a snapshot of the nominal sheet only
        jobs.candidate_score(job, HoldBase(), VARIED, 1)


@pytest.mark.parametrize("bad, why", [
    (dict(prefix_file="missing.pkl"), "no readable episode snapshot"),
    (dict(prefix_file="not_a_snapshot.pkl"), "no readable episode snapshot"),
    (dict(segment=0), "segment > 0"),
    (dict(prefix_pinches_mm=((60.0, 50.0), (50.0, 50.0))), "2 pinch points for the 1 strokes"),
    (dict(pinch_mm=(50.0, 50.0)), "differ from the snapshot"),  # another stroke's pinch
])
def test_a_bad_prefix_is_a_clear_error(tmp_path, bad, why):
    c = load_contour("H")
    task = replace(TARGETS, config=SMALL.nominal())
    tasks = [replace(task, pinch_mm=(60.0, 50.0), segment=0),
             replace(task, pinch_mm=(40.0, 55.0), segment=1)]
    good = stroke_paths.residual_task(c, stroke_paths.Combination(tasks, [None, None]), 1, 0,
                                      SMALL, tmp_path / "prefix.pkl")
    (tmp_path / "not_a_snapshot.pkl").write_text("plain text")
    bad = {k: str(tmp_path / v) if k == "prefix_file" else v for k, v in bad.items()}
    with pytest.raises(MdrltError, match=why):  # on construction or on the first reset
        env = TensionTask(c, replace(good, **bad))
        env.initialize_episode(env.make_physics())


def test_with_the_prefix_a_later_strokes_residual_trains_on_it(tmp_path):
    out = tmp_path / "run"
    sel = search_h(out, replace(PROFILE, residual_prefix=True), "tiny_prefix")
    assert any(r["stroke"] > 0 for r in sel["stroke_residuals"])
    for r in sel["stroke_residuals"]:
        k = r["stroke"]
        meta = json.loads((out / "stroke_paths" / f"{k}_residual" / "config.json").read_text())
        assert bool(meta["task"].get("prefix_file")) == (k > 0)
        assert (out / "stroke_paths" / stroke_paths.PREFIX.format(k)).is_file() == (k > 0)
    with pytest.raises(ValueError, match="stroke_residuals"):
        replace(REFINED, residual_prefix=True)


def test_a_profile_with_the_prefix_trains_again_only_the_later_strokes_residuals(
        tmp_path, monkeypatch):
    trained = []

    def counting():
        real = stroke_paths.run_candidate
        monkeypatch.setattr(stroke_paths, "run_candidate",
                            lambda job: trained.append(Path(job.out_dir).name) or real(job))

    old, new, _ = reproduce_reusing(tmp_path, monkeypatch, PROFILE,
                                    replace(PROFILE, residual_prefix=True), ("mdrlt1",),
                                    VARIED, counting)
    a, b = (json.loads((experiments.search_path(f, "H", "mdrlt1") / "selection.json")
                       .read_text())["stroke_residuals"] for f in (old, new))
    assert [r["stroke"] for r in a] == [r["stroke"] for r in b] and a
    assert trained == [f"{r['stroke']}_residual" for r in a if r["stroke"] > 0]
    assert [r for r in a if r["stroke"] == 0] == [r for r in b if r["stroke"] == 0]
