"""One environment over many tasks: each episode cuts a (contour, task) drawn from a pool, so
that one policy learns them all (the shared, pinch-conditioned policy of `mdrlt.shared`).

Every task must give the same observation and action spaces (same `TensionTaskConfig` MDP
fields; `site_obs=True` so the policy sees where it holds). Rewards are in percent of the
task's hold-still score (`scale_rewards`; at least MIN_SCALE_MM2, as a segment's score can be
nearly 0): a task whose cut errs by 300 mm² and one that errs by 30 mm² weigh the same in a
batch; `info["score_mm2"]` stays in mm².
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict, dataclass

import gymnasium
import numpy as np

from mdrlt.contours import Contour
from mdrlt.envs.gym_env import PatternCuttingEnv
from mdrlt.envs.suite import TensionTaskConfig
from mdrlt.errors import MdrltError
from mdrlt.rundir import contour_settings

#: the smallest hold-still score (mm²) rewards are scaled to (a segment that its neighbours
#: already cut well scores ~1 mm²: scaled to it, a 10 mm² slip would outweigh a whole contour)
MIN_SCALE_MM2 = 25.0


class TaskPoolEnv(gymnasium.Env):
    """Episodes of tasks drawn uniformly (seeded) from `tasks`; environments are built when a
    task is first drawn."""

    metadata = {"render_modes": []}

    def __init__(self, tasks: Sequence[tuple[Contour, TensionTaskConfig]],
                 scale_rewards: bool = True):
        if not tasks:
            raise MdrltError("a task pool needs at least one (contour, task)")
        self.tasks = list(tasks)
        self.scale_rewards = scale_rewards
        self._envs: dict[int, PatternCuttingEnv] = {}
        self._scale: dict[int, float] = {}
        self._current = 0
        first = self._env(0)
        self.observation_space, self.action_space = first.observation_space, first.action_space

    def _env(self, i: int) -> PatternCuttingEnv:
        if i not in self._envs:
            contour, task = self.tasks[i]
            env = PatternCuttingEnv(contour, **vars(task))
            if self._envs and (env.observation_space.shape != self.observation_space.shape
                               or env.action_space != self.action_space):
                raise MdrltError(f"task {i} ({contour.name}) has other spaces than task 0")
            self._envs[i] = env
        return self._envs[i]

    def score(self, i: int, act=None) -> float:
        """Task i's score (mm²) over one episode (seed 0) where `act(obs)` picks the actions;
        None holds the gripper still (action 0)."""
        env = self._env(i)
        obs, _ = env.reset(seed=0)
        hold = np.zeros(env.action_space.shape) if env.action_space.shape else 0
        done, info = False, {}
        while not done:
            obs, _, done, _, info = env.step(hold if act is None else act(obs))
        return float(info["score_mm2"])

    def hold_still_score(self, i: int) -> float:
        """Task i's score (mm²) when the gripper holds still (its nominal episode)."""
        return self.score(i)

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        i = int(self.np_random.integers(len(self.tasks)))
        if self.scale_rewards and i not in self._scale:
            self._scale[i] = 100.0 / max(self.hold_still_score(i), MIN_SCALE_MM2)
        self._current = i
        obs, info = self._env(i).reset(seed=int(self.np_random.integers(2 ** 31 - 1)),
                                       options=options)
        return obs, {**info, "task": i}

    def step(self, action):
        obs, reward, terminated, truncated, info = self._envs[self._current].step(action)
        if self.scale_rewards:
            reward *= self._scale[self._current]
        return obs, reward, terminated, truncated, {**info, "task": self._current}


@dataclass(frozen=True)
class TaskPool:
    """What a shared policy trains on: (contour, task) pairs, rewards in percent of each
    task's hold-still score (`scale_rewards`)."""

    tasks: tuple[tuple[Contour, TensionTaskConfig], ...]
    scale_rewards: bool = True
    name: str = "pool"

    def make_env(self) -> TaskPoolEnv:
        return TaskPoolEnv(self.tasks, self.scale_rewards)

    def settings(self) -> dict:
        """The pool as a run's settings record (contours by name and exact shape)."""
        return dict(pool=[dict(contour_settings(c), task=asdict(t)) for c, t in self.tasks],
                    scale_rewards=self.scale_rewards)
