"""The tensioning MDP as a dm_control suite, spelled as dm_control spells it:
`from mdrlt import suite; env = suite.load("contour_a", pinch_mm=(50, 60))`; `suite.ALL_TASKS`.
See `mdrlt.envs.suite` for the MDP."""

from mdrlt.envs.suite import (ALL_TASKS, SUITE, Physics, TensionTask, TensionTaskConfig,
                              flatten_observation, load, make_environment)

__all__ = ["ALL_TASKS", "SUITE", "Physics", "TensionTask", "TensionTaskConfig",
           "flatten_observation", "load", "make_environment"]
