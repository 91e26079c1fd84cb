"""mdrlt: physics-based surgical pattern cutting with multi-point deep-RL tensioning."""

import ctypes.util
import os

__version__ = "0.1.0"

# Headless by default: offscreen rendering through EGL where the library exists (dm_control
# otherwise tries GLFW, which needs a display). Set MUJOCO_GL yourself to choose another.
if "MUJOCO_GL" not in os.environ and ctypes.util.find_library("EGL"):
    os.environ["MUJOCO_GL"] = "egl"
