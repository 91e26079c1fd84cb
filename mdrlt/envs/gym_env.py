"""Gymnasium adapter of the dm_control tensioning task (same MDP, flat float32 observations)."""

from __future__ import annotations

import gymnasium
import numpy as np
from gymnasium import spaces

from mdrlt.contours import Contour, load_contour


class PatternCuttingEnv(gymnasium.Env):
    """Move the gripper while the scissor cuts a contour (see `mdrlt.envs.suite` for the MDP).

    contour: a testbed name, a contour file or a `Contour`; every other keyword is a field of
    `TensionTaskConfig` (pinch_mm, fixed_pins_mm, segment, order, reverse, discrete, stay, ...).
    `info` at the end of an episode holds `score_mm2` (minus the return) and the cut's result.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 30}

    def __init__(self, contour: str | Contour = "A", render_mode: str | None = None, **task):
        from mdrlt.envs.suite import make_environment
        c = contour if isinstance(contour, Contour) else load_contour(contour)
        self._env = make_environment(c, random=0, **task)
        self.task = self._env.task
        self.render_mode = render_mode
        aspec = self._env.action_spec()
        if self.task.cfg.discrete:
            self.action_space = spaces.Discrete(int(aspec.num_values))
        else:
            self.action_space = spaces.Box(-1.0, 1.0, aspec.shape, np.float32)
        dim = sum(int(np.prod(s.shape)) for s in self._env.observation_spec().values())
        self.observation_space = spaces.Box(-np.inf, np.inf, (dim,), np.float32)
        self._return = 0.0

    @property
    def episode(self):
        return self._env.physics.episode

    def _flat(self, obs) -> np.ndarray:
        from mdrlt.envs.suite import flatten_observation
        return flatten_observation(obs)

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """options={"variation": (seed, trial)} replays a baseline trial's sheet and noise."""
        super().reset(seed=seed)
        if seed is not None:
            self.task._random = np.random.RandomState(seed)  # noqa: SLF001 (dm_control Task)
        if options and "variation" in options:
            self.task.next_variation = tuple(options["variation"])
        ts = self._env.reset()
        self._return = 0.0
        return self._flat(ts.observation), {}

    def step(self, action):
        a = int(action) if self.task.cfg.discrete else np.asarray(action, np.float64)
        ts = self._env.step(a)
        reward = float(ts.reward or 0.0)
        self._return += reward
        info = {}
        terminated = ts.last()
        if terminated:
            info["score_mm2"] = -self._return
            info["unstable"] = bool(self.episode.sim.unstable)
        return self._flat(ts.observation), reward, terminated, False, info

    def render(self):
        if self.render_mode != "rgb_array":
            return None
        return self._env.physics.render(240, 320, camera_id="top")
