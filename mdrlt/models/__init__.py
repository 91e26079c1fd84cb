"""The MJCF models, in MuJoCo Menagerie's layout: `cutting/scene.xml` (the cutting scene's
template) and `psm/` (the dVRK-like PSM: robot files, scene, model card README.md), LICENSE.

They are package data, read through `importlib.resources` as dm_control reads its suite's XML,
so an installed wheel finds them wherever it is installed.
"""

from importlib import resources
from pathlib import Path


def path(*parts: str) -> Path:
    """File system path of a model file or folder, e.g. ``path("psm", "psm_scissor.xml")``."""
    return Path(str(resources.files(__name__).joinpath(*parts)))
