"""Environments: the dm_control suite domain (`mdrlt.envs.suite`, also `mdrlt.suite`) and its
Gymnasium adapter, registered as "mdrlt/PatternCutting-v0" (and
"mdrlt/PatternCuttingContinuous-v0") by `import mdrlt`."""

from mdrlt import _gl, _gym  # noqa: F401  (again: `mdrlt` may be shadowed by a folder)
from mdrlt.envs.gym_env import PatternCuttingEnv

_gym.register()

__all__ = ["PatternCuttingEnv"]
