"""One environment over many tasks: each episode cuts a (contour, task) drawn from a pool, so
that one policy learns them all (the shared, pinch-conditioned policy of `mdrlt.shared`).

Every task must give the same observation and action spaces (same `TensionTaskConfig` MDP
fields; `site_obs=True` so the policy sees where it holds). Rewards are in percent of the
task's hold-still score (`scale_rewards`; at least MIN_SCALE_MM2, as a segment's score can be
nearly 0): a task whose cut errs by 300 mm² and one that errs by 30 mm² weigh the same in a
batch; `info["score_mm2"]` stays in mm². With `relative` rewards, each step's reward is less
the reward of the same step of the task's hold-still episode: holding still returns 0 on every
task, so that the value baseline need not learn each task's own return before the advantages
say what a pull gained (an action-independent term: the best policy is the same).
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
                 scale_rewards: bool = True, relative: bool = False):
        if not tasks:
            raise MdrltError("a task pool needs at least one (contour, task)")
        self.tasks = list(tasks)
        self.scale_rewards = scale_rewards
        self.relative = relative
        self._envs: dict[int, PatternCuttingEnv] = {}
        self._scale: dict[int, float] = {}
        self._still: dict[int, list[float]] = {}  # hold-still rewards per step (`relative`)
        self._current, self._t = 0, 0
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
        return self._rollout(i, act)[0]

    def _rollout(self, i: int, act=None) -> tuple[float, list[float]]:
        """`score`, and the episode's rewards (unscaled)."""
        env = self._env(i)
        obs, _ = env.reset(seed=0)
        hold = np.zeros(env.action_space.shape) if env.action_space.shape else 0
        done, info, rewards = False, {}, []
        while not done:
            obs, r, done, _, info = env.step(hold if act is None else act(obs))
            rewards.append(float(r))
        return float(info["score_mm2"]), rewards

    def hold_still_score(self, i: int) -> float:
        """Task i's score (mm²) when the gripper holds still (its nominal episode)."""
        return self.score(i)

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        i = int(self.np_random.integers(len(self.tasks)))
        if i not in self._still and (self.scale_rewards or self.relative):
            hold, self._still[i] = self._rollout(i)
            self._scale[i] = 100.0 / max(hold, MIN_SCALE_MM2) if self.scale_rewards else 1.0
        self._current, self._t = i, 0
        obs, info = self._env(i).reset(seed=int(self.np_random.integers(2 ** 31 - 1)),
                                       options=options)
        return obs, {**info, "task": i}

    def step(self, action):
        i = self._current
        obs, reward, terminated, truncated, info = self._envs[i].step(action)
        if self.relative:  # past the hold-still episode's end: nothing to subtract
            reward -= self._still[i][self._t] if self._t < len(self._still[i]) else 0.0
        self._t += 1
        if self.scale_rewards:
            reward *= self._scale[i]
        return obs, reward, terminated, truncated, {**info, "task": i}


@dataclass(frozen=True)
class TaskPool:
    """What a shared policy trains on: (contour, task) pairs, rewards in percent of each
    task's hold-still score (`scale_rewards`), less holding still's (`relative`)."""

    tasks: tuple[tuple[Contour, TensionTaskConfig], ...]
    scale_rewards: bool = True
    name: str = "pool"
    relative: bool = False

    def make_env(self) -> TaskPoolEnv:
        return TaskPoolEnv(self.tasks, self.scale_rewards, self.relative)

    def settings(self) -> dict:
        """The pool as a run's settings record (contours by name and exact shape)."""
        return dict(pool=[dict(contour_settings(c), task=asdict(t)) for c, t in self.tasks],
                    scale_rewards=self.scale_rewards,
                    **({"relative": True} if self.relative else {}))
