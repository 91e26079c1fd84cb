"""ThreadedVecEnv: the same transitions as stepping the environments one after the other."""

import threading

import numpy as np
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.vec_env import DummyVecEnv

from mdrlt.config import Config, SheetConfig
from mdrlt.envs import PatternCuttingEnv
from mdrlt.envs.threaded import ThreadedVecEnv

SMALL = Config(sheet=SheetConfig(vertices=(9, 9)))  # with trial variation: every reset differs
PINCHES = [(60.0, 50.0), (40.0, 55.0), (55.0, 40.0)]


class ThreadRecorder(PatternCuttingEnv):
    """Records the threads it is stepped in."""

    def step(self, action):
        self.threads.add(threading.get_ident())
        return super().step(action)


def factories():
    def make(i):
        def fn():
            env = ThreadRecorder("H", pinch_mm=PINCHES[i], config=SMALL)
            env.threads = set()
            return Monitor(env, info_keywords=("score_mm2",))
        return fn
    return [make(i) for i in range(len(PINCHES))]


def rollout(venv, actions):
    venv.seed(7)
    out = [(venv.reset(), None, None, None)]
    for a in actions:
        out.append(venv.step(a))
    return out


def test_threads_give_the_transitions_of_sequential_stepping_for_the_same_seeds():
    actions = np.random.default_rng(0).integers(5, size=(70, len(PINCHES)))  # > 1 episode each
    seq = rollout(DummyVecEnv(factories()), actions)
    threaded = ThreadedVecEnv(factories())
    par = rollout(threaded, actions)
    assert sum(d.sum() for _, _, d, _ in seq[1:]) >= len(PINCHES)  # auto-resets were crossed
    for (o1, r1, d1, i1), (o2, r2, d2, i2) in zip(seq, par):
        assert np.array_equal(o1, o2)
        assert np.array_equal(r1, r2) and np.array_equal(d1, d2)
        for a, b in zip(i1 or [], i2 or []):
            assert a.keys() == b.keys()
            assert np.array_equal(a.get("terminal_observation"), b.get("terminal_observation"))
            assert a.get("score_mm2") == b.get("score_mm2")
    assert threaded.env_method("get_wrapper_attr", "task")[1].cfg.pinch_mm == PINCHES[1]
    threads = threaded.get_attr("threads")
    assert threads[0] == {threading.get_ident()} and threading.get_ident() not in threads[1]
    threaded.close()
