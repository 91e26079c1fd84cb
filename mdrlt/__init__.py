"""mdrlt: physics-based surgical pattern cutting with multi-point deep-RL tensioning.

`import mdrlt` is light (no MuJoCo, no torch): it sets headless GL defaults and registers the
Gymnasium ids "mdrlt/PatternCutting-v0" and "mdrlt/PatternCuttingContinuous-v0". The dm_control
suite: `from mdrlt import suite; suite.load("contour_a")`.
"""

__version__ = "0.1.0"

from mdrlt import _gl, _gym  # noqa: E402,F401

_gym.register()
