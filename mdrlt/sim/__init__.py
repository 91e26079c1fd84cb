"""MuJoCo only: scene assembly, the gauze sheet and its cutting, pinch points, arms."""

from mdrlt import _gl  # noqa: F401  (GL defaults before mujoco loads, even if `mdrlt` is shadowed)
