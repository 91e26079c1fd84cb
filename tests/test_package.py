"""The package as people install it: the wheel and the sdist carry the MJCF models; the wheel,
installed into a fresh virtual environment, cuts, makes the Gymnasium env and loads the suite
from a folder that is not the checkout."""

import json
import os
import shutil
import subprocess
import sys
import sysconfig
import tarfile
import zipfile
from pathlib import Path

import mujoco
import pytest

import mdrlt
from mdrlt import models

ROOT = Path(__file__).resolve().parents[1]
MODEL_FILES = ("LICENSE", "cutting/scene.xml", "psm/README.md", "psm/psm.xml",
               "psm/psm_scissor.xml", "psm/psm_grasper.xml", "psm/scene.xml",
               "psm/tool_scissor.xml", "psm/tool_grasper.xml")


@pytest.fixture(scope="module")
def dist(tmp_path_factory) -> Path:
    """The wheel and the sdist of the working tree (built from a copy, so the checkout stays
    clean; no network: setuptools from this environment)."""
    tmp = tmp_path_factory.mktemp("dist")
    src = tmp / "src"
    shutil.copytree(ROOT, src, ignore=shutil.ignore_patterns(
        ".git", ".venv", "runs", "out", "build", "dist", "*.egg-info", "__pycache__",
        ".pytest_cache", "*.mp4"))
    code = ("from setuptools import build_meta as b; "
            f"b.build_wheel({str(tmp)!r}); b.build_sdist({str(tmp)!r})")
    subprocess.run([sys.executable, "-c", code], cwd=src, check=True, capture_output=True,
                   timeout=300)
    return tmp


def test_models_are_package_resources():
    assert models.path("cutting", "scene.xml").is_file()
    assert models.path() == Path(mdrlt.__file__).parent / "models"
    for tool in ("scissor", "grasper"):
        m = mujoco.MjModel.from_xml_path(str(models.path("psm", f"psm_{tool}.xml")))
        d = mujoco.MjData(m)
        mujoco.mj_resetDataKeyframe(m, d, m.key("home").id)
        assert d.qpos[2] == pytest.approx(0.12) and d.ctrl[-1] == pytest.approx(0.6)


def test_wheel_and_sdist_contain_the_models(dist):
    wheel = zipfile.ZipFile(next(dist.glob("*.whl"))).namelist()
    sdist = tarfile.open(next(dist.glob("*.tar.gz"))).getnames()
    for f in MODEL_FILES:
        assert f"mdrlt/models/{f}" in wheel
        assert any(n.endswith(f"/mdrlt/models/{f}") for n in sdist), f
    for f in ("shared_offset8.zip", "shared_offset8.json"):  # the pretrained shared policy
        assert f"mdrlt/policies/pretrained/{f}" in wheel
        assert any(n.endswith(f"/mdrlt/policies/pretrained/{f}") for n in sdist), f


def test_installed_wheel_works_outside_the_checkout(dist, tmp_path):
    """A fresh venv with only the wheel installed (its dependencies are this environment's,
    through a .pth file, so nothing is downloaded and torch stays the CPU build)."""
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True,
                   timeout=120)
    py = venv / "bin" / "python"
    site = subprocess.run([py, "-c", "import sysconfig; print(sysconfig.get_path('purelib'))"],
                          capture_output=True, text=True, check=True).stdout.strip()
    Path(site, "deps.pth").write_text(sysconfig.get_path("purelib") + "\n")
    env = dict(os.environ, MDRLT_CACHE=str(tmp_path / "cache"), MUJOCO_GL="egl")
    env.pop("PYTHONPATH", None)  # a checkout on it would pass for the installed package
    subprocess.run([sys.executable, "-m", "pip", "--python", str(py), "install", "-q",
                    "--no-deps", "--no-index", str(next(dist.glob("*.whl")))], check=True,
                   env=env, timeout=300)
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    run = dict(cwd=elsewhere, env=env, capture_output=True, text=True, timeout=300)
    cut = subprocess.run([venv / "bin" / "mdrlt", "cut", "H", "--method", "ntb", "--trials", "1",
                          "--json"], **run)
    assert cut.returncode == 0, cut.stderr
    assert json.loads(cut.stdout)["trials"][0]["symmetric_difference_mm2"] > 0
    code = """
import json, gymnasium, mdrlt
from mdrlt import models, suite
from mdrlt.config import Config, SheetConfig
small = dict(config=Config(sheet=SheetConfig(vertices=(13, 13))), pinch_mm=(60.0, 50.0))
obs, _ = gymnasium.make("mdrlt/PatternCutting-v0", contour="H", **small).reset(seed=0)
ts = suite.load("contour_h", **small).reset()
from mdrlt.shared import pretrained_policy
from mdrlt.train import load_policy
load_policy(pretrained_policy())
print(json.dumps(dict(package=mdrlt.__file__, models=str(models.path()), obs=len(obs),
                      suite=sorted(ts.observation), shared=str(pretrained_policy()))))
"""
    r = subprocess.run([py, "-c", code], **run)
    assert r.returncode == 0, r.stderr
    info = json.loads(r.stdout.splitlines()[-1])
    assert info["package"].startswith(site) and info["models"].startswith(site)
    assert info["shared"].startswith(site)
    assert info["obs"] > 0 and "fiducials" in info["suite"]
