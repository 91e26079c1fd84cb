"""The Gymnasium ids, registered by `import mdrlt` with string entry points: registering
imports neither MuJoCo nor torch (they load on `gymnasium.make`)."""

import gymnasium

#: id -> keyword arguments of `mdrlt.envs.gym_env.PatternCuttingEnv`
ENV_IDS = {"mdrlt/PatternCutting-v0": {},
           "mdrlt/PatternCuttingContinuous-v0": {"discrete": False}}


def register() -> None:
    """Register the ids (once)."""
    for env_id, kwargs in ENV_IDS.items():
        if env_id not in gymnasium.registry:
            gymnasium.register(id=env_id, entry_point="mdrlt.envs.gym_env:PatternCuttingEnv",
                               kwargs=kwargs)
