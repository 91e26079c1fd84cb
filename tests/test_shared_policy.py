"""Exact resume of training, and the pieces of the shared (pinch-conditioned) policy: the
site observation, the task pool, fine-tuning from given weights."""

import json
from dataclasses import replace

import numpy as np
import pytest

from mdrlt.envs.pool import MIN_SCALE_MM2, TaskPool, TaskPoolEnv
from mdrlt.errors import MdrltError
from mdrlt.search.jobs import cuts_with
from mdrlt.train import TrainConfig, load_policy, train_policy
from tests.test_learning import LINE, PINCH, TARGETS

SITE = replace(TARGETS, site_obs=True)
TINY = TrainConfig(iterations=3, batch=60, log_std_init=-1.5, n_envs=1)


def weights(path) -> dict:
    return {k: v.numpy() for k, v in load_policy(path).policy.state_dict().items()}


def assert_same_weights(a, b):
    wa, wb = weights(a), weights(b)
    assert wa.keys() == wb.keys()
    for k in wa:
        np.testing.assert_array_equal(wa[k], wb[k], err_msg=k)


@pytest.mark.parametrize("n_envs", [1, 2])
def test_resumed_training_equals_uninterrupted_bit_for_bit(tmp_path, n_envs):
    cfg = replace(TINY, n_envs=n_envs)
    train_policy(LINE, TARGETS, cfg, tmp_path / "whole", quiet=True)
    train_policy(LINE, TARGETS, cfg, tmp_path / "cut", quiet=True)
    run = tmp_path / "cut"
    for name in ("checkpoints/iter_0003.zip", "checkpoints/iter_0002.zip", "policy.zip"):
        (run / name).unlink()  # as if killed during iteration 2
    summary = train_policy(LINE, TARGETS, cfg, run, quiet=True)
    assert summary["resumed_from_iteration"] == 1
    assert_same_weights(tmp_path / "whole", run)


def test_site_observation_says_where_the_gripper_holds():
    from mdrlt.envs.gym_env import PatternCuttingEnv
    plain, site = (PatternCuttingEnv(LINE, **vars(t)) for t in (TARGETS, SITE))
    assert site.observation_space.shape[0] == plain.observation_space.shape[0] + 5
    obs, _ = site.reset(seed=0)
    blade = site.episode.blade_mm
    np.testing.assert_allclose(obs[-5:-3], (np.array(PINCH) - blade) / 100.0, atol=1e-6)
    assert obs[-1] == 0.0  # no fixed pin


def test_pool_draws_tasks_seeded_and_scales_rewards_to_hold_still():
    other = replace(SITE, pinch_mm=(60.0, 40.0))
    pool = TaskPool(((LINE, SITE), (LINE, other)))
    draws = []
    for _ in range(2):
        env = pool.make_env()
        env.reset(seed=5)
        draws.append([env.reset()[1]["task"] for _ in range(6)])
    assert draws[0] == draws[1] and set(draws[0]) == {0, 1}
    env = TaskPoolEnv(((LINE, SITE),))
    env.reset(seed=0)
    ret, done, info = 0.0, False, {}
    while not done:
        _, r, done, _, info = env.step(np.zeros(2))
        ret += r
    hold = env.hold_still_score(0)  # holding still: minus 100 % of it (at least the floor)
    assert np.isclose(ret, -100.0 * hold / max(hold, MIN_SCALE_MM2))
    assert np.isclose(info["score_mm2"], env.hold_still_score(0))  # info stays in mm²


def test_relative_rewards_return_what_a_pull_gains_over_holding_still():
    other = replace(SITE, pinch_mm=(60.0, 40.0))
    env = TaskPoolEnv(((LINE, SITE), (LINE, other)), relative=True)
    env.reset(seed=1)
    pull, gains = np.array([0.5, -0.5]), []
    for act in (np.zeros(2), pull, np.zeros(2), pull):
        _, info = env.reset()  # a random seed: nominal sheets, the same episode
        ret, done = 0.0, False
        while not done:
            _, r, done, _, step = env.step(act)
            ret += r
        i, hold = info["task"], env.hold_still_score(info["task"])
        gain = hold - env.score(i, lambda obs: pull) if act.any() else 0.0
        assert np.isclose(ret, 100.0 * gain / max(hold, MIN_SCALE_MM2), atol=1e-9)
        assert np.isclose(step["score_mm2"], hold - gain)
        gains.append(gain)
    assert any(abs(g) > 1e-3 for g in gains)  # the pull changes the cut


def test_fine_tuning_starts_from_the_given_weights(tmp_path):
    pool = TaskPool(((LINE, SITE),))
    base = tmp_path / "shared"
    train_policy(pool, None, replace(TINY, iterations=1), base, quiet=True)
    zero = replace(TINY, iterations=0)
    start = train_policy(pool, None, zero, tmp_path / "start", quiet=True, init_policy=base)
    assert start["iterations"] == 0
    assert_same_weights(base, tmp_path / "start")
    with pytest.raises(MdrltError, match="init_policy_sha256"):  # other starting weights
        train_policy(pool, None, zero, tmp_path / "start", quiet=True)


def test_a_pool_keeps_the_checkpoint_best_in_percent_of_holding_still(tmp_path):
    import json
    tasks = ((LINE, SITE), (LINE, replace(SITE, pinch_mm=(60.0, 40.0))))
    cfg = replace(TINY, iterations=2, keep="best", still_start=True)
    train_policy(TaskPool(tasks), None, cfg, tmp_path, quiet=True)
    scores = json.loads((tmp_path / "nominal_scores.json").read_text())
    nominal = TaskPoolEnv([(c, replace(t, config=t.config.nominal())) for c, t in tasks])
    holds = [nominal.hold_still_score(i) for i in range(2)]
    # the still start scores each task's own hold, each in percent of it (at least the floor)
    assert np.isclose(scores["0"], np.mean([100 * h / max(h, MIN_SCALE_MM2) for h in holds]))
    best = min(scores, key=lambda k: (scores[k], int(k)))
    assert_same_weights(tmp_path / f"checkpoints/iter_{int(best):04d}.zip", tmp_path)


@pytest.fixture(scope="module")
def tiny_shared(tmp_path_factory):
    """A shared policy trained for one short iteration on the small sheet's contour H."""
    from mdrlt.config import Config, SheetConfig
    from mdrlt.contours import load_contour
    from mdrlt.shared import pretraining_pool
    small = Config(sheet=SheetConfig(vertices=(13, 13)))
    pool = pretraining_pool([load_contour("H")], small, whole=1, per_segment=1)
    out = tmp_path_factory.mktemp("shared")
    train_policy(pool, None, TrainConfig(iterations=1, batch=60, log_std_init=-1.5, n_envs=1),
                 out, quiet=True)
    return small, out / "policy.zip"


@pytest.mark.parametrize("variant", ["sdrlt", "mdrlt2"])
def test_shared_search_scores_every_candidate_and_fine_tunes_the_finalists(
        tmp_path, monkeypatch, tiny_shared, variant):
    from mdrlt.contours import load_contour
    from mdrlt.search import multipoint
    small, policy = tiny_shared
    prof = multipoint.SearchProfile(m_two=3, m_more=2, sdrlt_candidates=3, iterations=1,
                                    batch=40, max_combinations=4, discrete=False, offset_mm=8.0,
                                    policy="shared", finalists=1, selection_trials=1,
                                    shared_policy=str(policy))
    monkeypatch.setitem(multipoint.PROFILES, "tiny_shared", prof)
    c = load_contour("H")
    sel = multipoint.run_search(c, variant, tmp_path / "run", "tiny_shared", config=small,
                                workers=1, quiet=True)
    strokes = 1 if variant == "sdrlt" else sel["segments"]
    assert sel["policy"] == "shared" and sel["candidates_trained"] == strokes
    assert sel["candidates_scored"] >= sel["candidates_trained"]
    runs = tmp_path / "run" / "candidates"
    candidates = list(runs.glob("?_??"))
    assert len(candidates) == sel["candidates_scored"]
    for d in candidates:  # every candidate cut with the shared policy and held still
        assert (d / "result.json").is_file() and (d / "still" / "result.json").is_file()
    trained = [*runs.glob("*/finetune/policy.zip"), *runs.glob("*/still/train/policy.zip")]
    assert len(trained) == strokes  # fine-tuned, or trained from its still start
    for d in runs.glob("*/still/train"):  # trained from holding still: pull3's task
        assert not json.loads((d / "config.json").read_text())["task"]["site_obs"]
    for p in sel["policies"]:  # the shared copy, a trained finalist, or holding still
        assert p is None or p == multipoint.SHARED_COPY or p.endswith("train/policy.zip") \
            or p.endswith("finetune/policy.zip")
        assert p is None or (tmp_path / "run" / p).is_file()
        if p and p.endswith("finetune/policy.zip"):  # kept: it beat its start and holding still
            d = (tmp_path / "run" / p).parent
            fine, start = (json.loads((e / "result.json").read_text()) for e in (d, d.parent))
            assert cuts_with(fine, start) == "trained"
    for d in runs.glob("*/finetune"):  # each fine-tune was scored against holding still too
        assert "still_selection_mm2" in json.loads((d / "result.json").read_text())
    assert multipoint.run_search(c, variant, tmp_path / "run", "tiny_shared", config=small,
                                 workers=1, quiet=True)["best_symmetric_difference_mm2"] == \
        sel["best_symmetric_difference_mm2"]
    run = multipoint.cut_with_run(c, tmp_path / "run", variant, trials=1, seed=0, config=small)
    assert np.isfinite(run.trials[0].symmetric_difference_mm2)


def test_blade_frame_offsets_point_away_from_the_blade():
    from mdrlt.envs.gym_env import PatternCuttingEnv
    env = PatternCuttingEnv(LINE, **vars(replace(SITE, offset_frame="blade")))
    env.reset(seed=0)
    e = env.episode
    away = e.grasp_point_mm[:2] - e.blade_mm
    env.step(np.array([1.0, 0.0]))  # "further from the scissor", 1 mm per action
    moved = e.gripper_displacement_mm()[:2]
    np.testing.assert_allclose(moved, away / np.linalg.norm(away) * TARGETS.move_mm, atol=1e-9)
    with pytest.raises(Exception, match="offset_frame"):
        PatternCuttingEnv(LINE, **vars(replace(SITE, offset_frame="polar")))


def test_a_candidate_starts_from_the_better_of_the_shared_policy_and_holding_still():
    from mdrlt.search.multipoint import better_start

    def scored(name, mm2, unstable=False):
        return name, dict(score_mm2=mm2, unstable=unstable)
    assert better_start(scored("shared", 4.0), scored("still", 5.0))[0] == "shared"
    assert better_start(scored("shared", 5.0), scored("still", 5.0))[0] == "still"  # ties
    assert better_start(scored("shared", 1.0, True), scored("still", 9.0))[0] == "still"


def test_a_finalist_that_neither_fine_tune_nor_shared_policy_helps_holds_still(
        tmp_path, monkeypatch):
    """The gate's third way: where holding still cuts the selection trials better than both
    the fine-tuned policy and the shared policy it started from, the finalist holds still, as
    `pull3` holds it (no site observation), scored by its cut held still."""
    from mdrlt.contours import load_contour
    from mdrlt.envs.suite import TensionTaskConfig
    from mdrlt.rundir import write_json
    from mdrlt.search import multipoint
    from mdrlt.search.jobs import CandidateJob
    job = CandidateJob(load_contour("H"), TensionTaskConfig(pinch_mm=(60.0, 50.0), site_obs=True),
                       None, str(tmp_path / "0_00"), 0, 0, init_policy=str(tmp_path / "s.zip"))
    shared = dict(index=0, segment=None, pinch_mm=[60.0, 50.0], score_mm2=40.0, unstable=False)
    (tmp_path / "0_00" / "still").mkdir(parents=True)  # its cut held still, scored already
    write_json(tmp_path / "0_00" / "still" / "result.json", {**shared, "score_mm2": 41.0})

    def fine_tuned(selection, still):
        monkeypatch.setattr(multipoint, "run_jobs", lambda *a, **k: [dict(
            shared, score_mm2=39.0, selection_mm2=selection, untrained_selection_mm2=50.0,
            still_selection_mm2=still)])
        (j, r), = multipoint._train_finalists([[(job, shared)]], 1, TrainConfig(), 5,
                                             ((), "grid", None), None, "local", 1, None, "",
                                             True)[0][0]
        return j, r
    j, r = fine_tuned(selection=52.0, still=45.0)  # both lose to holding still
    assert j.policy is None and not j.task.site_obs and j.out_dir.endswith("still")
    assert r["score_mm2"] == 41.0 and r["selection_mm2"] == 45.0
    j, r = fine_tuned(selection=44.0, still=45.0)  # the fine-tune beats both
    assert j.out_dir.endswith("finetune") and j.task.site_obs and r["selection_mm2"] == 44.0
    j, r = fine_tuned(selection=52.0, still=51.0)  # refused, but the shared policy beats still
    assert j is job and r["selection_mm2"] == 50.0
