"""A residual pull: a finalist searches the constant offset it holds best, then learns around
it; the offset is held by an action of 0, recorded, and cut again by the evaluation."""

import json
from dataclasses import replace

import numpy as np
import pytest

from mdrlt.contours import load_contour
from mdrlt.envs.suite import make_environment
from mdrlt.registry import PROFILES
from mdrlt.rundir import record
from mdrlt.search import multipoint
from mdrlt.search.jobs import CandidateJob, HoldBase, best_base_offset, candidate_score
from tests.test_learning import LINE, SMALL, TARGETS

GRID = ((0.0, 0.0), (-4.0, 0.0), (4.0, 0.0), (0.0, 4.0))


def test_an_action_of_zero_holds_the_base_offset():
    env = make_environment(LINE, cfg=replace(TARGETS, base_offset_mm=(3.0, -2.0)))
    env.reset()
    for _ in range(6):  # approached at move_mm (1 mm) per action
        env.step(np.zeros(2))
    np.testing.assert_allclose(env.physics.gripper_displacement_mm()[:2], (3.0, -2.0),
                               atol=1e-9)
    env.step(np.array([0.25, 0.0]))  # a residual of 2 mm along x
    np.testing.assert_allclose(env.physics.gripper_displacement_mm()[:2], (4.0, -2.0),
                               atol=1e-9)


def test_the_base_offset_is_the_grid_offset_that_cuts_best_holding_still_first(tmp_path):
    job = CandidateJob(LINE, TARGETS, None, str(tmp_path), 0, 0)
    best, scores = best_base_offset(job, GRID, SMALL)
    assert list(scores) == list(GRID) and best == min(scores, key=scores.get)
    assert scores[(0.0, 0.0)] == candidate_score(job, None, SMALL, 0)[0]  # holding still
    pulled = replace(job, task=replace(TARGETS, base_offset_mm=(4.0, 0.0)))
    assert scores[(4.0, 0.0)] == candidate_score(pulled, HoldBase(), SMALL, 0)[0]
    assert len(set(scores.values())) > 1  # the pulls change the cut
    tied, _ = best_base_offset(job, ((0.0, 0.0), (0.0, 0.0)), SMALL)
    assert tied == (0.0, 0.0)


def test_profiles_record_new_fields_only_where_set():
    assert "base_grid" not in record(PROFILES["ranked"])  # runs recorded before them resume
    assert record(PROFILES["residual"])["base_grid"] == 5
    grid = PROFILES["residual"].base_offsets()
    assert grid[0] == (0.0, 0.0) and len(grid) == 25 and max(map(max, grid)) == 4.0
    assert "base_offset_mm" not in record(TARGETS)


@pytest.mark.parametrize("variant", ["sdrlt", "mdrlt1"])
def test_a_residual_search_records_the_base_offsets_its_evaluation_holds(tmp_path, monkeypatch,
                                                                         variant):
    prof = multipoint.SearchProfile(m_two=2, m_more=2, sdrlt_candidates=2, iterations=1,
                                    batch=40, max_combinations=4, discrete=False, offset_mm=8.0,
                                    log_std_init=-3.0, still_start=True, finalists=1,
                                    keep="best", base_grid=3, base_radius_mm=4.0)
    monkeypatch.setitem(multipoint.PROFILES, "tiny_residual", prof)
    c, out = load_contour("H"), tmp_path / "run"
    sel = multipoint.run_search(c, variant, out, "tiny_residual", config=SMALL, workers=1,
                                quiet=True)
    bases = [json.loads(p.read_text()) for p in sorted(out.glob("candidates/*/train_base.json"))]
    assert len(bases) == (1 if variant == "sdrlt" else sel["segments"])
    for b in bases:
        assert len(b["scores_mm2"]) == 9 and b["base_offset_mm"] == \
            b["grid"][int(np.argmin(b["scores_mm2"]))]
    for base, policy in zip(sel["base_offsets_mm"], sel["policies"]):
        assert policy is not None or base == [0.0, 0.0]  # a refused finalist holds still
    _, tasks, _ = multipoint.load_run(c, out, variant, SMALL)
    n = 1 if variant == "sdrlt" else len(tasks)
    assert [list(t.base_offset_mm) for t in tasks[:n]] == sel["base_offsets_mm"]
    again = multipoint.run_search(c, variant, out, "tiny_residual", config=SMALL, workers=1,
                                  quiet=True)  # resumed: the same selection
    assert again["best_symmetric_difference_mm2"] == sel["best_symmetric_difference_mm2"]
    nominal = multipoint.cut_with_run(c, out, variant, trials=1, seed=0, config=SMALL.nominal())
    assert nominal.trials[0].symmetric_difference_mm2 == pytest.approx(
        sel["best_symmetric_difference_mm2"], abs=1e-3)  # the evaluation holds the same pulls


def test_train_with_the_residual_profile_searches_its_base_offset_first(tmp_path, capsys,
                                                                       monkeypatch):
    from mdrlt.cli import main
    monkeypatch.setitem(PROFILES, "residual", replace(PROFILES["residual"], base_grid=2))
    out = tmp_path / "t"
    assert main(["train", "H", "--pinch", "60", "50", "--profile", "residual", "--iterations",
                 "1", "--batch", "40", "--out", str(out), "--json"]) == 0
    base = json.loads((tmp_path / "t_base.json").read_text())
    assert len(base["grid"]) == 5  # holding still and the 4 corners
    cfg = json.loads((out / "config.json").read_text())
    assert cfg["task"].get("base_offset_mm", [0.0, 0.0]) == base["base_offset_mm"]


def test_lattice_descent_walks_to_the_grids_best_with_fewer_scores():
    from mdrlt.search.jobs import lattice_descent
    grid = PROFILES["residual"].base_offsets()  # 5 x 5, holding still first
    calls = []

    def bowl(o):  # lowest at (4, -2)
        calls.append(o)
        return (o[0] - 4.0) ** 2 + (o[1] + 2.0) ** 2

    scores = lattice_descent(grid, bowl)
    assert min(scores, key=scores.get) == (4.0, -2.0)
    assert len(calls) == len(set(calls)) == len(scores) < len(grid)  # each scored once
    even = replace(PROFILES["residual"], base_grid=4).base_offsets()  # holding still is off it
    far = lattice_descent(even, lambda o: (o[0] - 4.0) ** 2 + (o[1] - 4.0) ** 2)
    assert min(far, key=far.get) == (4.0, 4.0) and len(far) < len(even)
    flat = lattice_descent(grid, lambda o: 1.0)  # no neighbour is lower: it stays
    assert list(flat) == [(0.0, 0.0)] + [o for o in grid if max(map(abs, o)) == 2.0]


def test_a_descent_base_search_scores_a_subset_of_the_grid_with_the_same_episodes(tmp_path):
    grid = ((0.0, 0.0), (-4.0, 0.0), (4.0, 0.0), (0.0, 4.0), (4.0, 4.0), (-4.0, 4.0))
    job = CandidateJob(LINE, TARGETS, None, str(tmp_path), 0, 0)
    _, every = best_base_offset(job, grid, SMALL)
    best, some = best_base_offset(job, grid, SMALL, "descent")
    assert some.items() <= every.items() and (0.0, 0.0) in some
    assert all(some[best] <= every[o] for o in grid if max(abs(o[0] - best[0]),
                                                           abs(o[1] - best[1])) <= 4.0)
    with pytest.raises(ValueError, match="base search"):
        replace(PROFILES["residual"], base_search="random")
    assert "base_search" not in record(PROFILES["residual"])  # runs before it resume


def test_the_replay_reads_recorded_grids_and_skips_descents(tmp_path):
    import sys
    from pathlib import Path
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "scripts"))
    from base_search_replay import replay
    grid = [list(o) for o in PROFILES["residual"].base_offsets()]
    far = [abs(x - 4.0) + abs(y - 4.0) for x, y in grid]  # the grid's best: (4, 4)
    path = tmp_path / "0_00" / "train_base.json"
    path.parent.mkdir()
    path.write_text(json.dumps(dict(grid=grid, base_offset_mm=[4.0, 4.0], scores_mm2=far)))
    # from (0, 0) its 8 neighbours, then (2, 2)'s 5 new ones: 14 of 25
    assert replay(path) == dict(same=True, scored=14, grid=25, still_best=False, lost=0.0)
    path.write_text(json.dumps(dict(grid=grid, search="descent", base_offset_mm=[4.0, 4.0],
                                    scores_mm2=[None] * 25)))
    assert replay(path) is None
