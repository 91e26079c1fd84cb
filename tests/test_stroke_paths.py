"""Stroke paths: a multi-point search's last phase refines its chosen combination stroke by
stroke with a pull path searched on the whole contour, kept only where it cuts the nominal
episode and the selection trials better; the evaluation follows the kept paths, the phase
resumes, and a profile that adds it reuses every other method's work."""

import json
import shutil
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from mdrlt import experiments, registry
from mdrlt.config import Config
from mdrlt.contours import load_contour, split_segments
from mdrlt.registry import PROFILES, PathSearch, SearchProfile, method_cost
from mdrlt.rundir import record
from mdrlt.search import multipoint, stroke_paths
from mdrlt.search.jobs import HoldBase, combination_prefix, cut_combination, load_policies
from tests.test_learning import SMALL, TARGETS

#: a small search that keeps a path on H's second stroke (1 mm steps suit the small sheet)
TINY = PathSearch(knots=2, rounds=1, samples=4, elite=2, std_mm=1.0)

PROFILE = SearchProfile(m_two=2, m_more=2, sdrlt_candidates=2, iterations=1, batch=40,
                        max_combinations=4, discrete=False, offset_mm=8.0, log_std_init=-3.0,
                        still_start=True, finalists=1, keep="best", base_grid=2,
                        selection_trials=2, stroke_paths=TINY)
VARIED = replace(SMALL, variation=Config().variation)  # selection trials vary the sheet


def search_h(out, profile: SearchProfile, name: str) -> dict:
    """An MDRLT-1 search of H into `out` with `profile` (registered as `name` meanwhile),
    selection trials on varied sheets: its selection."""
    with pytest.MonkeyPatch.context() as mp:
        mp.setitem(multipoint.PROFILES, name, profile)
        return multipoint.run_search(load_contour("H"), "mdrlt1", out, name, config=VARIED,
                                     workers=1, quiet=True)


@pytest.fixture(scope="module")
def searched(tmp_path_factory):
    """A refined MDRLT-1 search of H and its selection."""
    out = tmp_path_factory.mktemp("refined") / "run"
    return out, search_h(out, PROFILE, "tiny_refined")


def test_each_stroke_is_searched_and_kept_only_where_it_cuts_both_better(searched):
    out, sel = searched
    recs = sel["stroke_paths"]
    assert len(recs) == sel["segments"] == len(list((out / "stroke_paths").glob("*.json")))
    # it starts from the evaluation phase's best combination
    assert recs[0]["before_nominal_mm2"] == pytest.approx(min(
        json.loads(f.read_text())["symmetric_difference_mm2"]
        for f in (out / "combinations").glob("*.json")))
    for k, r in enumerate(recs):
        saved = json.loads((out / "stroke_paths" / f"{k}.json").read_text())
        assert len(saved["scores_mm2"]) == TINY.episodes()
        assert r["kept"] == (r["nominal_mm2"] < r["before_nominal_mm2"] and
                             r["selection_mm2"] < r["before_selection_mm2"])
        if k:  # each stroke starts from the combination the strokes before it left
            last = recs[k - 1]
            assert r["before_nominal_mm2"] == (last["nominal_mm2"] if last["kept"]
                                               else last["before_nominal_mm2"])
        # a kept stroke follows its path with no policy
        assert (sel["policies"][k] is None and sel["base_paths_mm"][k] == r["base_path_mm"]) \
            if r["kept"] else sel["base_paths_mm"][k] == []
    final = [r for r in recs if r["kept"]]
    assert final  # (on this seed a path is kept: the evaluation below follows it)
    assert sel["best_symmetric_difference_mm2"] == pytest.approx(
        final[-1]["nominal_mm2"] if final else recs[0]["before_nominal_mm2"], abs=1e-3)


def test_the_evaluation_follows_the_kept_paths(searched):
    out, sel = searched
    c = load_contour("H")
    nominal = multipoint.cut_with_run(c, out, "mdrlt1", trials=1, seed=0,
                                      config=VARIED.nominal())
    assert nominal.trials[0].symmetric_difference_mm2 == pytest.approx(
        sel["best_symmetric_difference_mm2"], abs=1e-3)


def test_the_phase_resumes_and_searches_again_only_from_another_start(searched, monkeypatch,
                                                                     tmp_path):
    out = tmp_path / "run"
    shutil.copytree(searched[0], out)
    sel = searched[1]
    monkeypatch.setitem(multipoint.PROFILES, "tiny_refined", PROFILE)
    monkeypatch.setattr(stroke_paths, "search_stroke_path",
                        lambda *a: pytest.fail("searched again"))
    again = multipoint.run_search(load_contour("H"), "mdrlt1", out, "tiny_refined",
                                  config=VARIED, workers=1, quiet=True)
    assert {**again, "resumed_candidates": 0} == sel
    _, tasks, dirs = multipoint.load_run(load_contour("H"), out, "mdrlt1", VARIED)
    other = stroke_paths.Combination(tasks, dirs).with_path(1, [[1.0, 1.0]] * TINY.knots)
    calls = []
    monkeypatch.setattr(stroke_paths, "search_stroke_path", lambda c, combo, k, *a: (
        calls.append(k) or (np.zeros((TINY.knots, 2)), [1e9])))
    stroke_paths.refine(load_contour("H"), other, 1e9, TINY, 0, VARIED, 2, out)
    assert calls == [0, 1]  # another start: its strokes are searched anew


@pytest.mark.parametrize("trial", [0, 3])
def test_a_path_continues_the_strokes_before_it_as_cut_once_bit_for_bit(searched, trial):
    """The path search restores the strokes before its stroke (`combination_prefix`, policies
    and paths included) instead of cutting them again for every path."""
    out, _ = searched
    c = load_contour("H")
    _, tasks, dirs = multipoint.load_run(c, out, "mdrlt1", VARIED)
    combo, policies = stroke_paths.Combination(tasks, dirs), load_policies(dirs)
    config = VARIED if trial else VARIED.nominal()
    start = combination_prefix(c, tasks, policies, 0, trial, config, 1)
    knots = [[1.0, -2.0], [3.0, 0.5]]
    whole = stroke_paths.cut_along(c, combo, policies, 1, knots, 0, trial, config)
    cont = stroke_paths.cut_along(c, combo, policies, 1, knots, 0, trial, config, start)
    assert cont.symmetric_difference_mm2 == whole.symmetric_difference_mm2
    np.testing.assert_array_equal(cont.material_path, whole.material_path)
    assert whole.symmetric_difference_mm2 != stroke_paths.cut_along(
        c, combo, policies, 1, None, 0, trial, config, start).symmetric_difference_mm2


def test_the_bench_replays_a_stored_stroke_search_exactly_with_and_without_the_prefix(
        searched):
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "scripts"))
    import bench_stroke_paths
    got = bench_stroke_paths.replay(searched[0], 1, VARIED, load_contour("H"))
    assert got["equal_on"] and got["equal_off"] and got["episodes"] == TINY.episodes()
    assert 0 < got["prefix_length"] < 1 and got["on_s"] > 0


def test_a_stroke_without_a_policy_follows_its_path():
    c = load_contour("H")
    n = len(split_segments(c))
    task = replace(TARGETS, pinch_mm=(60.0, 50.0), segment=0)
    tasks = [replace(task, segment=k, base_path_mm=((0.0, 0.0), (0.0, -6.0)))
             for k in range(n)]
    none = cut_combination(c, tasks, [None] * n, 0, 0)
    held = cut_combination(c, tasks, [HoldBase()] * n, 0, 0)
    still = cut_combination(c, [replace(t, base_path_mm=()) for t in tasks], [None] * n, 0, 0)
    assert none.symmetric_difference_mm2 == held.symmetric_difference_mm2
    assert none.symmetric_difference_mm2 != still.symmetric_difference_mm2


def test_the_profile_records_the_phase_needs_target_offsets_and_counts_its_episodes():
    assert "stroke_paths" not in record(PROFILES["paths"])  # runs recorded before it resume
    assert record(PROFILES["refined"])["stroke_paths"]["knots"] == 4
    c = load_contour("H")  # 2 strokes
    for m in ("mdrlt1", "mdrlt2"):
        more = method_cost(c, m, 1, 0, "refined")["episodes"] - \
            method_cost(c, m, 1, 0, "paths")["episodes"]
        assert more == 2 * (PathSearch().episodes() + 5) + 5  # per stroke, and the start
    assert method_cost(c, "sdrlt", 1, 0, "refined") == method_cost(c, "sdrlt", 1, 0, "paths")
    with pytest.raises(ValueError, match="target-offset"):
        replace(PROFILE, discrete=True)


def reproduce_reusing(tmp_path, monkeypatch, old: SearchProfile, new: SearchProfile, methods,
                      config=SMALL, between=lambda: None) -> tuple[Path, Path, dict]:
    """H reproduced (1 trial, 1 worker, 2 baseline candidates) with the profile `old`, then,
    after `between()`, with `new` reusing that folder: both folders and `new`'s result per
    method."""
    for name, prof in (("tiny_old", old), ("tiny_new", new)):
        monkeypatch.setitem(multipoint.PROFILES, name, prof)
        monkeypatch.setitem(registry.BASELINE_CANDIDATES, name, 2)
    monkeypatch.setenv("MDRLT_CACHE", str(tmp_path / "cache"))
    a, b = tmp_path / "old", tmp_path / "new"
    kw = dict(trials=1, workers=1, config=config, quiet=True, methods=tuple(methods))
    experiments.reproduce([load_contour("H")], a, profile="tiny_old", **kw)
    between()
    experiments.reproduce([load_contour("H")], b, profile="tiny_new", reuse=[a], **kw)
    return a, b, {m: json.loads(experiments.method_path(b, "H", m).read_text()) for m in methods}


def test_every_method_but_the_multi_point_ones_is_reused_and_their_candidates_are(
        tmp_path, monkeypatch):
    old, new, res = reproduce_reusing(tmp_path, monkeypatch, replace(PROFILE, stroke_paths=None),
                                      PROFILE, ("sfp", "sdrlt", "mdrlt1"))
    assert res["sfp"]["reused_from"] == res["sdrlt"]["reused_from"] == str(old)
    assert "reused_from" not in res["mdrlt1"] and res["mdrlt1"]["candidates_from"] == str(old)
    assert (experiments.search_path(new, "H", "mdrlt1") / "stroke_paths" / "0.json").is_file()
