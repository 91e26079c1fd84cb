"""mdrlt: physics-based surgical pattern cutting with multi-point deep-RL tensioning."""

import ctypes.util
import os

__version__ = "0.1.0"

# Headless by default: offscreen rendering through EGL where the library exists (dm_control
# otherwise tries GLFW, which needs a display). Set MUJOCO_GL yourself to choose another.
if "MUJOCO_GL" not in os.environ and ctypes.util.find_library("EGL"):
    os.environ["MUJOCO_GL"] = "egl"
# A MUJOCO_GL whose library is missing makes `import mujoco` itself crash; import it without GL
# so that rendering (mdrlt.render.check_gl) can say what is wrong in one line instead.
_lib = {"egl": "EGL", "osmesa": "OSMesa"}.get(os.environ.get("MUJOCO_GL", "").strip().lower())
if _lib and not ctypes.util.find_library(_lib):
    _gl, os.environ["MUJOCO_GL"] = os.environ["MUJOCO_GL"], "disable"
    import mujoco  # noqa: F401,E402
    import dm_control._render  # noqa: F401,E402  (it picks its GL backend at import, too)
    os.environ["MUJOCO_GL"] = _gl
