"""`ThreadedVecEnv`: an SB3 VecEnv stepping its environments in threads of one process.

MuJoCo's `mj_step` releases the GIL, so sheets step in parallel without SubprocVecEnv's
processes and pickling. Each environment is a one-env `DummyVecEnv` ("shard"), so auto-reset,
`terminal_observation` and seeding are SB3's own; the calling thread steps the first shard and a
pool of threads the others. Transitions equal `DummyVecEnv`'s for the same seeds (tests check
it). Environments must not share mutable state.
"""

from __future__ import annotations

from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from copy import deepcopy

import gymnasium as gym
import numpy as np
from stable_baselines3.common.vec_env import DummyVecEnv
from stable_baselines3.common.vec_env.base_vec_env import VecEnvObs, VecEnvStepReturn


class ThreadedVecEnv(DummyVecEnv):
    """Like `DummyVecEnv` (whose attribute and method access it keeps), but `step` and
    `reset` run the environments concurrently, one thread each."""

    def __init__(self, env_fns: list[Callable[[], gym.Env]]):
        super().__init__(env_fns)
        self._shards = [DummyVecEnv([lambda e=env: e]) for env in self.envs]
        self._pool = ThreadPoolExecutor(max(1, self.num_envs - 1), thread_name_prefix="env")

    def _map(self, fn: Callable[[int], object]) -> list:
        """[fn(i) for every env]: env 0 in this thread, the others in the pool."""
        futures = [self._pool.submit(fn, i) for i in range(1, self.num_envs)]
        return [fn(0)] + [f.result() for f in futures]

    def _gather(self, i: int, shard: DummyVecEnv):
        for key in self.keys:
            self.buf_obs[key][i] = shard.buf_obs[key][0]
        self.reset_infos[i] = shard.reset_infos[0]

    def step_wait(self) -> VecEnvStepReturn:
        steps = self._map(lambda i: self._shards[i].step(self.actions[i:i + 1]))
        for i, (_, rew, done, infos) in enumerate(steps):
            self.buf_rews[i], self.buf_dones[i], self.buf_infos[i] = rew[0], done[0], infos[0]
            self._gather(i, self._shards[i])
        return (self._obs_from_buf(), np.copy(self.buf_rews), np.copy(self.buf_dones),
                deepcopy(self.buf_infos))

    def reset(self) -> VecEnvObs:
        for shard, seed, options in zip(self._shards, self._seeds, self._options):
            if seed is not None:
                shard.seed(seed)
            shard.set_options(options)
        self._map(lambda i: self._shards[i].reset())
        for i, shard in enumerate(self._shards):
            self._gather(i, shard)
        self._reset_seeds()
        self._reset_options()
        return self._obs_from_buf()

    def close(self) -> None:
        self._pool.shutdown()
        super().close()
