"""Resets from a cached settled state give the same episodes as settling again."""

from dataclasses import replace

import numpy as np
import pytest

from mdrlt.config import Config, SheetConfig, SimConfig
from mdrlt.contours import load_contour, split_segments
from mdrlt.episode import CutPlan, Episode
from mdrlt.sim import settled
from mdrlt.sim.simulator import CuttingSim

SMALL = Config(sheet=SheetConfig(vertices=(13, 13)))  # with trial variation: young, mass != 1
WELD = replace(SMALL, sim=SimConfig(pinch="weld"))
CONTOUR = load_contour("H")
PLAN = CutPlan(tuple(range(len(split_segments(CONTOUR)))), False)
PLANS = {"ntb": PLAN,
         "pinch": PLAN.with_pinch((60.0, 50.0)),
         "pins_and_pinch": CutPlan(PLAN.order, False, ((20.0, 40.0), (80.0, 60.0)),
                                   PLAN.with_pinch((60.0, 50.0)).pinch_points)}


def pull(episode):
    """A gripper that moves (so the held vertex's servo target changes during the cut)."""
    return (2.0, -1.0)


def cut(plan, sim, trial=1):
    """Run one episode; returns its result and the qpos after every step."""
    e = Episode(CONTOUR, plan, sim.config, seed=5, trial=trial, sim=sim)
    qpos = [sim.data.qpos.copy()]
    while not e.done:
        e.move_gripper(pull(e))
        e.step()
        qpos.append(sim.data.qpos.copy())
    return e.result(), np.array(qpos)


@pytest.fixture
def cache(monkeypatch):
    c = settled.StateCache()
    monkeypatch.setattr(settled, "CACHE", c)
    return c


@pytest.mark.parametrize("name, config", [(name, SMALL) for name in sorted(PLANS)] +
                         [("pins_and_pinch", WELD)])
def test_a_cached_reset_gives_the_same_episode_bit_for_bit(name, config, cache, monkeypatch):
    plan = PLANS[name]
    monkeypatch.setattr(settled, "CACHE", settled.StateCache(maxsize=0))
    ref, ref_q = cut(plan, CuttingSim(config))  # settled by CuttingSim.settle
    monkeypatch.setattr(settled, "CACHE", cache)
    sim = CuttingSim(config)
    cut(plan, sim)  # a miss: settles and caches; the sheet is cut
    assert (cache.hits, cache.misses) == (0, 1)
    got, got_q = cut(plan, sim)  # a hit on the same (cut) sim
    assert (cache.hits, cache.misses) == (1, 1)
    assert np.array_equal(got_q, ref_q)
    assert got.summary() == ref.summary()
    assert np.array_equal(got.material_path, ref.material_path, equal_nan=True)


def test_the_cache_is_shared_by_sims_of_one_config_and_keyed_on_the_set_up(cache):
    plan = PLANS["pins_and_pinch"]
    ref, ref_q = cut(plan, CuttingSim(SMALL))
    _, q = cut(plan, CuttingSim(SMALL))  # another sim: a hit
    assert cache.hits == 1 and np.array_equal(q, ref_q)
    cut(plan, CuttingSim(SMALL), trial=2)  # other young/mass scales
    cut(PLANS["pinch"], CuttingSim(SMALL))  # other pins
    cut(plan.with_pinch((40.0, 50.0)), CuttingSim(SMALL))  # another grasp
    assert (cache.hits, cache.misses, len(cache)) == (1, 4, 4)


def test_the_lru_is_bounded_and_drops_the_least_recently_used():
    c = settled.StateCache(maxsize=2)
    c.put("a", 1)
    c.put("b", 2)
    assert c.get("a") == 1  # "b" is now the least recently used
    c.put("c", 3)
    assert len(c) == 2 and c.get("b") is None and c.get("a") == 1 and c.get("c") == 3


def test_gymnasium_episodes_from_cached_resets_equal_settled_ones(cache, monkeypatch):
    from mdrlt.envs import PatternCuttingEnv

    def episodes(env, n=2):
        rng = np.random.default_rng(0)
        out = []
        for _ in range(n):
            obs, _ = env.reset(seed=1)
            done, steps = False, [np.append(obs, 0.0)]
            while not done:
                obs, reward, done, _, info = env.step(int(rng.integers(5)))
                steps.append(np.append(obs, reward))
            out.append((np.array(steps), info["score_mm2"]))
        return out

    task = dict(pinch_mm=(60.0, 50.0), config=SMALL.nominal())
    monkeypatch.setattr(settled, "CACHE", settled.StateCache(maxsize=0))
    ref = episodes(PatternCuttingEnv("H", **task))
    monkeypatch.setattr(settled, "CACHE", cache)
    got = episodes(PatternCuttingEnv("H", **task))
    assert (cache.misses, cache.hits) == (1, 2)  # the env's construction; both resets
    for (a, s), (b, t) in zip(ref, got):
        assert np.array_equal(a, b) and s == t


def test_arm_driven_tools_settle_by_stepping(cache):
    sim = CuttingSim(replace(SMALL, sim=SimConfig(tools="arm")))  # controller state in Python
    key = settled.setup_key(1.0, 1.0, (), (60.0, 50.0))
    sim.grasp((60.0, 50.0))
    t0 = sim.time_s
    assert not settled.settle(sim, key) and len(cache) == 0
    assert sim.time_s == pytest.approx(t0 + SMALL.sim.settle_s)
