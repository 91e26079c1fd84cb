"""A pull path: an SDRLT finalist searches target offsets that change over its episode (knots
spread over its trajectory points), then learns a residual pull around them; an action of 0
follows the path, the search is seeded and resumable, and the evaluation cuts the same path."""

import json
from dataclasses import replace

import numpy as np
import pytest

from mdrlt.contours import load_contour
from mdrlt.envs.suite import make_environment
from mdrlt.registry import PROFILES, PathSearch, method_cost
from mdrlt.rundir import record
from mdrlt.search import multipoint
from mdrlt.search.jobs import CandidateJob, HoldBase, base_path, best_base_path, candidate_score
from tests.test_learning import LINE, SMALL, TARGETS

TINY = PathSearch(knots=2, rounds=1, samples=3, elite=2)


def _held(cfg, steps=None):
    """The gripper's displacement after each action of 0, for `steps` or the whole episode."""
    env = make_environment(LINE, cfg=cfg)
    env.reset()
    out, last = [], False
    while not last and len(out) != steps:
        last = env.step(np.zeros(2)).last()
        out.append(env.physics.gripper_displacement_mm()[:2].copy())
    return np.array(out)


def test_an_action_of_zero_follows_the_path_and_a_constant_path_is_the_base_offset():
    constant = _held(replace(TARGETS, base_path_mm=((3.0, -2.0),) * 3), 8)
    offset = _held(replace(TARGETS, base_offset_mm=(3.0, -2.0)), 8)
    np.testing.assert_array_equal(constant, offset)
    ramp = _held(replace(TARGETS, base_path_mm=((0.0, 0.0), (0.0, 6.0))))
    y = ramp[:, 1]
    assert np.all(np.diff(y) >= -1e-12) and y[-1] > 5.5  # it rises along the path to 6 mm
    assert np.all(np.abs(np.diff(y)) <= 1.0 + 1e-9)  # approached at move_mm per action


def test_the_path_search_starts_from_the_base_offset_and_keeps_the_best_it_cut(tmp_path):
    job = CandidateJob(LINE, replace(TARGETS, base_offset_mm=(2.0, 0.0)), None, str(tmp_path),
                       0, 0)
    best, scores = best_base_path(job, TINY, SMALL)
    assert len(scores) == TINY.episodes() and len(best) == TINY.knots
    assert scores[0] == candidate_score(job, HoldBase(), SMALL, 0)[0]  # the offset held
    on_path = replace(job, task=replace(job.task, base_path_mm=best))
    assert candidate_score(on_path, HoldBase(), SMALL, 0)[0] == pytest.approx(min(scores))
    assert all(abs(v) <= TARGETS.offset_mm for k in best for v in k)
    assert best_base_path(job, TINY, SMALL) == (best, scores)  # seeded: the same again
    assert len(set(scores)) > 1  # the paths change the cut


def test_a_finalist_with_a_path_is_gated_against_holding_still_not_its_path(tmp_path):
    """The untrained start a trained finalist must beat is holding still, as before paths
    (a stroke with no policy in a combination follows its path: `LearnedController`)."""
    path = ((0.0, 0.0), (0.0, -6.0))
    job = CandidateJob(LINE, replace(TARGETS, base_path_mm=path), None, str(tmp_path), 0, 0)
    still = candidate_score(replace(job, task=TARGETS), None, SMALL, 0)
    assert candidate_score(job, None, SMALL, 0) == still
    assert candidate_score(job, HoldBase(), SMALL, 0) != still  # the path cuts otherwise
    from mdrlt.search.jobs import selection_scores
    got = selection_scores(job, HoldBase(), None, SMALL, 1)
    assert got["untrained_selection_mm2"] == still[0]


def test_the_path_is_kept_beside_the_run_and_searched_again_only_for_other_settings(
        tmp_path, monkeypatch):
    out = tmp_path / "train"
    job = CandidateJob(LINE, TARGETS, None, str(out), 0, 0, base_path=TINY)
    first = base_path(job, out)
    saved = json.loads((tmp_path / "train_path.json").read_text())
    assert saved["base_path_mm"] == [list(k) for k in first] and saved["start_mm"] == [0, 0]
    from mdrlt.search import jobs
    monkeypatch.setattr(jobs, "best_base_path", lambda *a: pytest.fail("searched again"))
    assert base_path(job, out) == first
    monkeypatch.undo()
    other = base_path(replace(job, base_path=replace(TINY, samples=2)), out)
    assert len(json.loads((tmp_path / "train_path.json").read_text())["scores_mm2"]) == 3
    assert len(other) == TINY.knots


def test_the_paths_profile_records_its_search_and_counts_its_episodes():
    assert "base_path" not in record(PROFILES["pull3"])  # runs recorded before it resume
    assert record(PROFILES["paths"])["base_path"]["knots"] == 4
    assert "base_path_mm" not in record(TARGETS)
    c = load_contour("H")
    more = method_cost(c, "sdrlt", 1, 0, "paths")["episodes"] - \
        method_cost(c, "sdrlt", 1, 0, "pull3")["episodes"]
    assert more == 3 * PathSearch().episodes()  # SDRLT's 3 finalists
    assert method_cost(c, "mdrlt1", 1, 0, "paths") == method_cost(c, "mdrlt1", 1, 0, "pull3")


@pytest.mark.parametrize("variant", ["sdrlt", "mdrlt1"])
def test_a_path_search_records_the_paths_its_evaluation_follows(tmp_path, monkeypatch, variant):
    prof = multipoint.SearchProfile(m_two=2, m_more=2, sdrlt_candidates=2, iterations=1,
                                    batch=40, max_combinations=4, discrete=False, offset_mm=8.0,
                                    log_std_init=-3.0, still_start=True, finalists=1,
                                    keep="best", base_grid=2, base_path=TINY)
    monkeypatch.setitem(multipoint.PROFILES, "tiny_path", prof)
    c, out = load_contour("H"), tmp_path / "run"
    sel = multipoint.run_search(c, variant, out, "tiny_path", config=SMALL, workers=1,
                                quiet=True)
    found = sorted(out.glob("candidates/*/train_path.json"))
    assert len(found) == (1 if variant == "sdrlt" else 0)  # SDRLT's finalists only
    for path, policy in zip(sel["base_paths_mm"], sel["policies"]):
        # a refused finalist holds still; a multi-point one learns around its offset
        assert len(path) == (TINY.knots if policy and variant == "sdrlt" else 0)
    _, tasks, _ = multipoint.load_run(c, out, variant, SMALL)
    n = 1 if variant == "sdrlt" else len(tasks)
    assert [[list(k) for k in t.base_path_mm] for t in tasks[:n]] == sel["base_paths_mm"]
    nominal = multipoint.cut_with_run(c, out, variant, trials=1, seed=0, config=SMALL.nominal())
    assert nominal.trials[0].symmetric_difference_mm2 == pytest.approx(
        sel["best_symmetric_difference_mm2"], abs=1e-3)  # the evaluation follows the same paths


def test_train_with_the_paths_profile_searches_a_path_from_its_base_offset(tmp_path,
                                                                          monkeypatch):
    from mdrlt.cli import main
    monkeypatch.setitem(PROFILES, "paths", replace(PROFILES["paths"], base_grid=2,
                                                   base_path=TINY))
    out = tmp_path / "t"
    assert main(["train", "H", "--pinch", "60", "50", "--profile", "paths", "--iterations",
                 "1", "--batch", "40", "--out", str(out), "--json"]) == 0
    base = json.loads((tmp_path / "t_base.json").read_text())
    path = json.loads((tmp_path / "t_path.json").read_text())
    assert path["start_mm"] == base["base_offset_mm"] and len(path["scores_mm2"]) == 4
    task = json.loads((out / "config.json").read_text())["task"]
    assert task["base_path_mm"] == path["base_path_mm"]
