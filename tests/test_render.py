"""Offscreen videos and pictures: the MP4 opens with the expected frames, removed triangles show
what is under the sheet, a missing GL backend fails with one line naming MUJOCO_GL; plots."""

import ctypes.util
import json
import math
import os
import subprocess
import sys

os.environ.setdefault("MUJOCO_GL", "egl")

import imageio.v3 as iio  # noqa: E402
import mujoco  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from mdrlt import render  # noqa: E402
from mdrlt.config import Config, SheetConfig, SimConfig  # noqa: E402
from mdrlt.contours import Contour, get_testbed  # noqa: E402
from mdrlt.episode import CutPlan, Episode  # noqa: E402
from mdrlt.errors import MdrltError  # noqa: E402
from mdrlt.plots import load_progress, plot_training, show_contour  # noqa: E402
from mdrlt.sim.simulator import CuttingSim  # noqa: E402

SMALL = Config(sheet=SheetConfig(vertices=(13, 13)), sim=SimConfig(settle_s=0.3))
SIZE = (160, 120)
LINE = Contour("line", np.array([[50.5, 100.0], [50.5, 0.0]]), closed=False)


def _gl_ok() -> bool:
    try:
        render.check_gl()
        return True
    except MdrltError:
        return False


needs_gl = pytest.mark.skipif(not _gl_ok(), reason="no offscreen GL backend (MUJOCO_GL)")


def _episode(pinch=(30.0, 50.0)) -> Episode:
    return Episode(LINE, CutPlan((0,), False).with_pinch(pinch), SMALL)


def _expected_frames(episode_s: float, fps: float) -> int:
    return math.ceil(episode_s * fps - 1e-6) + 1


@needs_gl
@pytest.mark.parametrize("camera,width", [("top", 160), ("both", 320)])
def test_mp4_has_expected_frames_size_and_content(tmp_path, camera, width):
    ep = _episode()
    t0 = ep.sim.time_s
    info = render.record_episode(ep, None, tmp_path / "cut.mp4", camera=camera, fps=30,
                                 size=SIZE)
    frames = iio.imread(info["path"], index=None)  # (N, H, W, 3)
    assert info["frames"] == len(frames) == _expected_frames(ep.sim.time_s - t0, 30)
    assert frames.shape[1:] == (120, width, 3)
    for f in frames:  # not blank: a bright sheet and a dark floor in every frame
        assert f.std() > 20 and f.max() > 180 and f.min() < 80
    assert not np.array_equal(frames[0], frames[-1])  # something happened
    png = iio.imread(info["png"])
    assert png.shape == (120, width, 3)
    assert np.abs(png.astype(int) - frames[-1]).mean() < 8  # the last frame (after H.264)


def _pixels_of(frame: np.ndarray, overlay: str) -> int:
    colour = np.array(render.COLOURS[overlay][:3]) * 255
    return int((np.abs(frame.astype(int) - colour).max(axis=2) < 40).sum())


@needs_gl
def test_overlays_are_drawn_in_their_colours():
    ep = _episode()
    for _ in range(50):
        ep.step()
    frames = {}
    for overlays in (True, False):
        with render.EpisodeRecorder(ep.sim, "top", SIZE, overlays=overlays, text=False) as rec:
            frames[overlays] = rec.render(ep).copy()
    assert _pixels_of(frames[True], "segment being cut") > 20
    assert _pixels_of(frames[True], "actual cut") > 5
    for name in ("segment being cut", "actual cut"):
        assert _pixels_of(frames[False], name) <= 2
    ep.run()
    with render.EpisodeRecorder(ep.sim, "top", SIZE, text=False) as rec:
        done = rec.render(ep)
    assert _pixels_of(done, "ideal contour") > 20 and _pixels_of(done, "segment being cut") == 0


def _hole_pixels(rec: render.EpisodeRecorder, sim: CuttingSim) -> np.ndarray:
    col, row = render.world_to_pixel(sim.model, sim.data, "top", [0.05, 0.05, 0.0], SIZE)
    c, r = int(round(col)), int(round(row))
    return rec.render().astype(int)[r - 5:r + 6, c - 5:c + 6]


@needs_gl
def test_removed_triangles_show_what_is_under_the_sheet():
    sim = CuttingSim(SMALL)  # flat and still: no physics step needed
    centres = sim.mesh.rest_mm[sim.mesh.elem].mean(axis=1)
    hole = np.flatnonzero((np.abs(centres - 50.0) < 15).all(axis=1))
    with render.EpisodeRecorder(sim, "top", SIZE, overlays=False, text=False) as rec:
        sheet = _hole_pixels(rec, sim)
        sim.cut.remove(hole)
        cut = _hole_pixels(rec, sim)
        for flag in (mujoco.mjtVisFlag.mjVIS_FLEXSKIN, mujoco.mjtVisFlag.mjVIS_FLEXFACE):
            rec.option.flags[flag] = 0  # no sheet at all: what lies under it
        under = _hole_pixels(rec, sim)
    assert np.abs(cut - under).max() <= 2
    assert np.abs(sheet - under).mean(axis=(0, 1)).max() > 60


def test_sheet_points_on_a_flat_sheet_are_the_rest_points():
    sim = CuttingSim(SMALL)
    pts = np.array([[10.0, 20.0], [50.5, 50.5], [np.nan, np.nan], [99.0, 1.0]])
    mesh = sim.mesh
    sp = render.SheetPoints(mesh, render.cKDTree(mesh.rest_mm[mesh.elem].mean(axis=1)), pts)
    intact = np.ones(mesh.n_elem, bool)
    w = sp.world(sim.vertex_positions_mm() / 1000.0, intact, intact, lift_m=0.001)
    assert np.isnan(w[2]).all()
    ok = [0, 1, 3]
    np.testing.assert_allclose(w[ok, :2] * 1000, pts[ok], atol=1e-6)
    np.testing.assert_allclose(w[ok, 2], 0.001, atol=1e-9)
    assert len(sp.segments(sim.vertex_positions_mm() / 1000.0, intact, intact)) == 1


@needs_gl
def test_side_by_side_holds_the_shorter_clip(tmp_path):
    short = Contour("short", np.array([[0.0, 70.0], [30.0, 100.0]]), closed=False)
    eps = [_episode(), Episode(short, CutPlan((0,), False), SMALL)]
    info = render.record_side_by_side(eps, [None, None], tmp_path / "pair.mp4", "top", 30, SIZE,
                                      text=False)
    frames = iio.imread(info["path"], index=None)
    assert frames.shape[1:] == (120, 320, 3) and len(frames) == info["frames"]
    assert len(info["results"]) == 2


def _run_without_gl(backend: str) -> dict:
    code = ("import json\nfrom mdrlt.errors import MdrltError\nfrom mdrlt import render\n"
            "try:\n    render.check_gl()\n    print(json.dumps(None))\n"
            "except MdrltError as e:\n    print(json.dumps(str(e)))\n")
    env = dict(os.environ, MUJOCO_GL=backend)
    env.pop("PYOPENGL_PLATFORM", None)
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                         timeout=60)
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout.strip().splitlines()[-1])


@pytest.mark.skipif(ctypes.util.find_library("OSMesa") is not None, reason="OSMesa is installed")
def test_unusable_backend_fails_with_one_line_naming_mujoco_gl():
    msg = _run_without_gl("osmesa")
    assert msg and "MUJOCO_GL=osmesa" in msg and "\n" not in msg


def test_non_headless_backend_is_refused():
    msg = _run_without_gl("glfw")
    assert msg and "MUJOCO_GL=glfw" in msg and "\n" not in msg


def test_failed_context_creation_is_an_mdrlt_error(monkeypatch):
    monkeypatch.setenv("MUJOCO_GL", "egl")
    monkeypatch.setitem(render._BACKENDS, "egl", "mdrlt._no_such_gl_module")
    with pytest.raises(MdrltError, match="MUJOCO_GL=egl") as e:
        render.EpisodeRecorder(CuttingSim(SMALL), "top", SIZE)
    assert "\n" not in str(e.value)


def test_size_and_camera_are_checked():
    assert render.parse_size("640x480") == (640, 480)
    for bad in ("640", "641x480", "8x8", "axb"):
        with pytest.raises(MdrltError, match="--size"):
            render.parse_size(bad)
    with pytest.raises(MdrltError, match="camera"):
        render.EpisodeRecorder(CuttingSim(SMALL), "side", SIZE)
    with pytest.raises(MdrltError, match=".mp4"):
        render.record_episode(_episode(), None, "out.avi")


# ---------------------------------------------------------------------- plots
def test_training_curves_from_rows_our_csv_sb3_csv_and_run_dir(tmp_path):
    rows = [dict(iteration=i, mean_return=-10.0 + i) for i in range(5)]
    ours = tmp_path / "ours.csv"
    ours.write_text("iteration,mean_return\n" + "".join(f"{i},{-10 + i}\n" for i in range(5)))
    run = tmp_path / "run"
    run.mkdir()
    (run / "progress.csv").write_text(  # SB3 logs some rows without an episode mean
        "time/iterations,rollout/ep_rew_mean,train/loss\n1,,0.5\n2,-8.5,0.4\n3,-7.0,0.3\n")
    for src in (rows, ours):
        it, ret = load_progress(src)
        np.testing.assert_array_equal(it, np.arange(5))
        np.testing.assert_array_equal(ret, np.arange(5) - 10.0)
    it, ret = load_progress(run)
    np.testing.assert_array_equal(it, [2, 3])
    np.testing.assert_array_equal(ret, [-8.5, -7.0])
    png = plot_training({"ours": ours, "sb3": run}, tmp_path / "curves.png")
    assert iio.imread(png).ndim == 3
    with pytest.raises(MdrltError, match="mean_return"):
        load_progress([dict(step=1, reward=2)])
    with pytest.raises(MdrltError, match="no such progress file"):
        load_progress(tmp_path / "empty_dir_that_is_missing")


def test_contour_picture_with_candidates(tmp_path):
    info = show_contour(get_testbed()["A"], tmp_path / "A.png", order=[1, 0], candidates=6,
                        config=SMALL)
    assert len(info["candidates_mm"]) == 6
    assert iio.imread(info["png"]).ndim == 3
