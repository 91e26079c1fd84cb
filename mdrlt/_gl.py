"""Headless GL defaults, set before anything imports MuJoCo or dm_control (both pick their GL
backend at import). Imported by `mdrlt` and again by the modules that render or simulate, so
that it runs even where `mdrlt` itself was shadowed (a folder named `mdrlt` on the path).

Without a display: offscreen rendering through EGL where the library exists (dm_control
otherwise tries GLFW, which needs a display). Set MUJOCO_GL yourself to choose another.
"""

import ctypes.util
import os

#: the library each headless backend loads
LIBRARIES = {"egl": "EGL", "osmesa": "OSMesa"}

if "MUJOCO_GL" not in os.environ and ctypes.util.find_library("EGL"):
    os.environ["MUJOCO_GL"] = "egl"
# A MUJOCO_GL whose library is missing makes `import mujoco` itself crash; import it without GL
# so that rendering (mdrlt.render.check_gl) can say what is wrong in one line instead.
_lib = LIBRARIES.get(os.environ.get("MUJOCO_GL", "").strip().lower())
if _lib and not ctypes.util.find_library(_lib):
    _gl, os.environ["MUJOCO_GL"] = os.environ["MUJOCO_GL"], "disable"
    import mujoco  # noqa: F401,E402
    import dm_control._render  # noqa: F401,E402  (it picks its GL backend at import, too)
    os.environ["MUJOCO_GL"] = _gl
