"""A fingerprint of the code and models that produce simulated results, for cache keys: a cache
entry made by other physics (another commit, an edited model, another MuJoCo) is never reused."""

from __future__ import annotations

import functools
import hashlib
from pathlib import Path

_PACKAGE = Path(__file__).resolve().parent
#: what decides a simulated cut of given contour points (cache keys hold the points, so the
#: file readers and the testbed's definitions are not part of it)
_PHYSICS = ("config.py", "episode.py", "scoring.py", "contours/contour.py",
            "contours/segments.py", "sim/*.py")


@functools.lru_cache(maxsize=1)
def code_fingerprint() -> str:
    """sha256 (16 hex digits) over the MuJoCo version and the sources that decide a simulated
    cut (the physics, the episode loop, contours and scoring) and the MJCF models."""
    import mujoco

    from mdrlt.sim.scene import MODELS_DIR

    h = hashlib.sha256(mujoco.__version__.encode())
    files = [f for part in _PHYSICS for f in sorted(_PACKAGE.glob(part))]
    files += sorted(Path(MODELS_DIR).rglob("*.xml"))
    for f in files:
        h.update(f.name.encode())
        h.update(f.read_bytes())
    return h.hexdigest()[:16]
