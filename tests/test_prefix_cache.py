"""A segment episode's earlier strokes restored from the prefix cache continue exactly as
strokes cut again: in the episode, the environment and the search's candidate score."""

import numpy as np
import pytest

from mdrlt import branching
from mdrlt.config import Config
from mdrlt.contours import get_testbed
from mdrlt.envs.suite import TensionTaskConfig, make_environment
from mdrlt.episode import CutPlan, Episode
from mdrlt.search.jobs import CandidateJob, candidate_score
from mdrlt.sim.settled import StateCache
from mdrlt.sim.simulator import CuttingSim

VARIED = Config().with_sheet(vertices=(9, 9))  # trial variation on: young, mass, noise
CONTOUR = get_testbed()["I"]  # 3 segments
PLAN = CutPlan((2, 0, 1), False, ((20.0, 30.0),), ((60.0, 55.0),) * 3)


@pytest.fixture
def cache(monkeypatch):
    c = StateCache()
    monkeypatch.setattr(branching, "PREFIXES", c)
    return c


def pulled(ep: Episode, until: int, cache: StateCache):
    """Cut the strokes before `until` through `cache`, then pull the gripper for the rest;
    returns the result and the qpos after every step of the pulled part."""
    branching.cut_prefix(ep, until, cache)
    qpos = []
    while not ep.done:
        ep.move_gripper((1.5 * np.sin(ep.index / 7), -1.0))
        ep.step()
        qpos.append(ep.sim.data.qpos.copy())
    return ep.result(), np.array(qpos)


@pytest.mark.parametrize("trial", [0, 3])
def test_a_restored_prefix_continues_bit_for_bit_as_one_cut_again(trial, cache):
    sim = CuttingSim(VARIED)
    ref, ref_q = pulled(Episode(CONTOUR, PLAN, VARIED, seed=4, trial=trial, sim=sim), 2,
                        StateCache(maxsize=0))
    pulled(Episode(CONTOUR, PLAN, VARIED, seed=4, trial=trial, sim=sim), 2, cache)  # a miss
    assert (cache.hits, cache.misses) == (0, 1)
    got, got_q = pulled(Episode(CONTOUR, PLAN, VARIED, seed=4, trial=trial, sim=sim), 2, cache)
    assert (cache.hits, cache.misses) == (1, 1)
    np.testing.assert_array_equal(got_q, ref_q)
    np.testing.assert_array_equal(got.material_path, ref.material_path)
    assert got.summary() == ref.summary()


def test_prefixes_of_other_trials_pins_or_strokes_are_kept_apart(cache):
    sim = CuttingSim(VARIED)
    for trial, plan, until in [(0, PLAN, 2), (1, PLAN, 2), (0, PLAN, 1),
                               (0, CutPlan(PLAN.order, False, (), PLAN.pinch_points), 2)]:
        branching.cut_prefix(Episode(CONTOUR, plan, VARIED, seed=4, trial=trial, sim=sim),
                             until, cache)
    assert (cache.hits, cache.misses, len(cache)) == (0, 4, 4)


def test_a_prefix_with_a_regrasp_is_restored_bit_for_bit(cache):
    """The pinch point changes after the first stroke: a restored prefix holds the new grasp
    point, its patch and the model fields the regrasp set, exactly as one cut again."""
    plan = CutPlan(PLAN.order, False, (), ((60.0, 55.0), (30.0, 30.0), (30.0, 30.0)))
    first = Episode(CONTOUR, plan, VARIED, seed=4, trial=0)
    branching.cut_prefix(first, 2, StateCache(maxsize=0))
    grasp = first.grasp_point_mm.copy()  # the second grasp, where the sheet hangs then
    assert np.linalg.norm(grasp[:2] - (30.0, 30.0)) < np.linalg.norm(grasp[:2] - (60.0, 55.0))
    ref, ref_q = pulled(Episode(CONTOUR, plan, VARIED, seed=4, trial=0), 2,
                        StateCache(maxsize=0))
    pulled(Episode(CONTOUR, plan, VARIED, seed=4, trial=0), 2, cache)  # a miss
    ep = Episode(CONTOUR, plan, VARIED, seed=4, trial=0)
    branching.cut_prefix(ep, 2, cache)
    np.testing.assert_array_equal(ep.grasp_point_mm, grasp)
    got, got_q = pulled(Episode(CONTOUR, plan, VARIED, seed=4, trial=0), 2, cache)
    assert (cache.hits, cache.misses) == (2, 1)
    np.testing.assert_array_equal(got_q, ref_q)
    assert got.summary() == ref.summary()


def test_a_later_segments_environment_steps_the_same_from_a_cached_prefix(cache, monkeypatch):
    def transitions(maxsize):
        monkeypatch.setattr(branching, "PREFIXES", StateCache(maxsize=maxsize))
        env = make_environment(CONTOUR, cfg=TensionTaskConfig(
            pinch_mm=(60.0, 55.0), segment=2, order=PLAN.order, config=VARIED.nominal()))
        out = []
        for _ in range(2):  # the second reset restores the prefix the first one cut
            ts = env.reset()
            out.append(np.concatenate(list(ts.observation.values())))
            for a in [1, 3, 0, 2, 4] * 3:
                ts = env.step(a)
                out.append(np.concatenate([*ts.observation.values(), [ts.reward]]))
        return out, branching.PREFIXES.hits

    plain, _ = transitions(0)
    cached, hits = transitions(8)
    assert hits == 1
    for a, b in zip(plain, cached, strict=True):
        np.testing.assert_array_equal(a, b)


def test_the_candidate_score_of_a_later_segment_is_the_same_from_the_cache(cache, tmp_path):
    job = CandidateJob(CONTOUR, TensionTaskConfig(pinch_mm=(60.0, 55.0), segment=1,
                                                  order=PLAN.order, config=VARIED),
                       None, str(tmp_path), seed=2, index=0)
    plain = candidate_score(job, None, VARIED, 3)
    assert candidate_score(job, None, VARIED, 3) == plain  # the first filled the cache
    assert cache.hits == 1
    cache.maxsize = 0
    assert candidate_score(job, None, VARIED, 3) == plain
