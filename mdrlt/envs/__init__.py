"""Environments: the dm_control suite domain (`mdrlt.envs.suite`) and its Gymnasium adapter,
registered as "mdrlt/PatternCutting-v0" (and "mdrlt/PatternCuttingContinuous-v0")."""

import gymnasium

from mdrlt.envs.gym_env import PatternCuttingEnv

for _id, _kw in (("mdrlt/PatternCutting-v0", {}),
                 ("mdrlt/PatternCuttingContinuous-v0", {"discrete": False})):
    if _id not in gymnasium.registry:
        gymnasium.register(id=_id, entry_point="mdrlt.envs.gym_env:PatternCuttingEnv", kwargs=_kw)

__all__ = ["PatternCuttingEnv"]
