"""Offscreen videos and pictures of cutting episodes (MuJoCo's OpenGL renderer, headless).

The GL backend is the one `MUJOCO_GL` names: `egl` (the default; a GPU's driver or Mesa's
EGL, which renders in software where there is no GPU) or, as the fallback where no EGL
library is installed, `osmesa` (Mesa's software renderer; needs libOSMesa, e.g. the Debian
package libosmesa6, and PyOpenGL). Without either, rendering raises `MdrltError` naming
`MUJOCO_GL`. Frames are taken every 1/fps of simulated time from the start of the
cut (after the sheet settled) and written as H.264 MP4 by imageio-ffmpeg; the last one is also
saved as a PNG.

Overlays, drawn on the current (deformed) sheet: the ideal contour, the actual cut so far
(`Episode.material_path`, rest coordinates mapped onto the triangles that held them), the
segment being cut, the fixed pinch points and the gripper's pinch point. Removed triangles
have the transparent "cut" material, so what lies under the sheet shows through.
"""

from __future__ import annotations

import ctypes.util
import importlib
import os
import queue
import threading
from pathlib import Path
from typing import Callable, Sequence

from mdrlt._gl import LIBRARIES as _GL_LIBRARIES  # (sets the GL defaults before mujoco loads)

import imageio.v3 as iio  # noqa: E402
import imageio_ffmpeg  # noqa: E402
import mujoco  # noqa: E402
import numpy as np  # noqa: E402
import shapely  # noqa: E402
from scipy.spatial import cKDTree  # noqa: E402

from mdrlt.errors import MdrltError  # noqa: E402
from mdrlt.sim.sheet import SheetMesh  # noqa: E402
from mdrlt.sim.simulator import CuttingSim  # noqa: E402

CAMERAS = ("top", "oblique")
#: overlay name -> RGBA
COLOURS = {
    "ideal contour": (0.10, 0.75, 0.25, 1.0),
    "actual cut": (0.90, 0.10, 0.15, 1.0),
    "segment being cut": (1.00, 0.65, 0.00, 1.0),
    "fixed pins": (0.60, 0.20, 0.85, 1.0),
    "gripper pinch": (0.10, 0.45, 1.00, 1.0),
}
_BACKENDS = {b: f"mujoco.{b}" for b in _GL_LIBRARIES}  # headless ones: their modules
_LIFT_M = 0.0008  # overlays float this far above the sheet's surface
_PIN_RADIUS_M = 0.002
_LINE_PX = (2.0, 4.0)  # contour / cut, segment being cut
_SIMPLIFY_MM = 0.25  # overlay polylines keep this close to the original
_MAX_LINE_MM = 5.0  # and their lines no longer than this (about a mesh spacing)
_X264 = ["-preset", "ultrafast", "-crf", "23", "-threads", "1"]  # cheap on the CPU, looks fine
MAX_FPS = 240.0  #: frames per second of simulated time, at most
MAX_SIDE = 4096  #: pixels per side of one camera's view, at most
_EYE = np.eye(3).ravel()
_ZERO = np.zeros(3)


# ------------------------------------------------------------------------- GL
def gl_backend() -> str:
    """The backend `MUJOCO_GL` names, set to "egl" where unset or empty."""
    os.environ["MUJOCO_GL"] = os.environ.get("MUJOCO_GL", "").strip().lower() or "egl"
    return os.environ["MUJOCO_GL"]


def _gl_error(backend: str, why: object) -> MdrltError:
    why = " ".join(str(why).split()) or type(why).__name__
    return MdrltError(f"offscreen rendering failed with MUJOCO_GL={backend} ({why}); set "
                      "MUJOCO_GL=egl (GPU or Mesa EGL) or MUJOCO_GL=osmesa (software, libOSMesa)")


def gl_context(width: int, height: int):
    """A current offscreen GL context of the `MUJOCO_GL` backend; MdrltError if none."""
    backend = gl_backend()
    if backend not in _BACKENDS:
        raise _gl_error(backend, "not a headless backend")
    if not ctypes.util.find_library(_GL_LIBRARIES[backend]):
        raise _gl_error(backend, f"lib{_GL_LIBRARIES[backend]} not found")
    try:
        ctx = importlib.import_module(_BACKENDS[backend]).GLContext(width, height)
        ctx.make_current()
    except Exception as e:  # ImportError, GLError, RuntimeError ... all mean "no GL here"
        raise _gl_error(backend, e) from e
    return ctx


def check_gl() -> str:
    """Raise MdrltError naming MUJOCO_GL unless an offscreen context can be made; the backend."""
    gl_context(16, 16).free()
    return gl_backend()


def parse_size(text: str) -> tuple[int, int]:
    """ "640x480" -> (640, 480); even sizes from 16 to MAX_SIDE px (H.264 needs even sides)."""
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise MdrltError(f"--size must look like 640x480, got {text!r}") from None
    if not (16 <= w <= MAX_SIDE and 16 <= h <= MAX_SIDE) or w % 2 or h % 2:
        raise MdrltError(f"--size needs even width and height from 16 to {MAX_SIDE}, "
                         f"got {text!r}")
    return w, h


# ------------------------------------------------------------- sheet mapping
class SheetPoints:
    """Rest-frame points (mm) placed on the current, deformed sheet through a nearby intact
    rest triangle (its affine map, so a point in the kerf follows the material beside it),
    preferring triangles marked `preferred` (one side of the cut, so lines don't zigzag between
    pieces that came apart). Points with no intact triangle near (the material around them is
    gone) stay where they were at rest, in the sheet plane; NaN points stay NaN."""

    def __init__(self, mesh: SheetMesh, centres: cKDTree, points_mm: np.ndarray, k: int = 32,
                 reach_mm: float | None = None):
        """centres: the rest triangles' centroids; candidates are the k nearest within
        `reach_mm` (default: three mesh spacings)."""
        self.mesh = mesh
        self.pts = np.asarray(points_mm, float).reshape(-1, 2)
        self.ok = np.flatnonzero(np.isfinite(self.pts).all(axis=1))
        if reach_mm is None:
            reach_mm = 3.0 * float(np.linalg.norm(mesh.rest_mm[1] - mesh.rest_mm[0]))
        _, cand = centres.query(self.pts[self.ok], k=min(k, mesh.n_elem),
                                distance_upper_bound=reach_mm)
        self.cand = cand.reshape(len(self.ok), -1)
        self.near = self.cand < mesh.n_elem  # cKDTree marks "none within reach" with n
        self.cand[~self.near] = 0

    def world(self, xpos_m: np.ndarray, intact: np.ndarray, preferred: np.ndarray,
              lift_m: float = _LIFT_M) -> np.ndarray:
        """(P, 3) positions (m) on the sheet whose vertices are at `xpos_m`, lifted along the
        upward normal of the triangle used."""
        out = np.column_stack([self.pts / 1000.0, lift_m + 0.0 * self.pts[:, 0]])  # NaN: NaN
        rank = (intact.astype(np.int8) + (intact & preferred))[self.cand] * self.near
        rows = np.flatnonzero(rank.max(axis=1) > 0)
        tri = self.cand[rows, rank[rows].argmax(axis=1)]
        v = self.mesh.elem[tri]
        r = self.mesh.rest_mm[v]  # (P, 3, 2)
        edges = np.stack([r[:, 1] - r[:, 0], r[:, 2] - r[:, 0]], axis=2)
        l12 = np.linalg.solve(edges, (self.pts[self.ok[rows]] - r[:, 0])[..., None])[..., 0]
        lam = np.column_stack([1 - l12.sum(axis=1), l12])
        x = xpos_m[v]  # (P, 3, 3)
        nrm = np.cross(x[:, 1] - x[:, 0], x[:, 2] - x[:, 0])
        nrm *= np.where(nrm[:, 2:] < 0, -1.0, 1.0) / np.maximum(
            np.linalg.norm(nrm, axis=1, keepdims=True), 1e-12)
        out[self.ok[rows]] = np.einsum("pk,pkd->pd", lam, x) + lift_m * nrm
        return out

    def segments(self, xpos_m: np.ndarray, intact: np.ndarray, preferred: np.ndarray,
                 lift_m: float = _LIFT_M, stretch: float = 1.5, slack_mm: float = 1.0):
        """(S, 2, 3) end points (m) of the polyline's pieces that lie on the sheet and are not
        torn: one stretched beyond `stretch` x its rest length + `slack_mm` spans two pieces."""
        w = self.world(xpos_m, intact, preferred, lift_m)
        a, b = w[:-1], w[1:]
        rest = np.linalg.norm(np.diff(self.pts, axis=0), axis=1)
        with np.errstate(invalid="ignore"):
            ok = np.linalg.norm(b - a, axis=1) * 1000.0 <= stretch * rest + slack_mm
        return np.stack([a[ok], b[ok]], axis=1)


def _simplified(points_mm, tol_mm: float = _SIMPLIFY_MM, max_jump_mm: float = np.inf,
                max_len_mm: float = _MAX_LINE_MM):
    """The polyline simplified (Douglas-Peucker) piece by piece, a NaN row after each piece;
    pieces end at NaN points and at jumps beyond `max_jump_mm`. Fewer points, fewer geoms
    (each costs the software GL ~30 µs); lines stay shorter than `max_len_mm`, so that they
    follow the deformed sheet."""
    pts = np.asarray(points_mm, float).reshape(-1, 2)
    ok = np.isfinite(pts).all(axis=1)
    with np.errstate(invalid="ignore"):
        jump = np.r_[False, np.linalg.norm(np.diff(pts, axis=0), axis=1) > max_jump_mm]
    piece = np.cumsum(~ok | jump)
    out = [np.zeros((0, 2))]
    for k in np.unique(piece[ok]):
        run = pts[ok & (piece == k)]
        if len(run) > 1:
            line = shapely.segmentize(shapely.simplify(shapely.linestrings(run), tol_mm),
                                      max_len_mm)
            out += [shapely.get_coordinates(line), np.full((1, 2), np.nan)]
    return np.vstack(out)


# ------------------------------------------------------------------ renderer
class EpisodeRecorder:
    """Renders a `CuttingSim` (and an episode's overlays) from one camera or both side by side.

    size is (width, height) of one camera's view; a frame is (height, width * cameras, 3).
    samples: multisample anti-aliasing (4 is smoother, ~2.5 x slower in software GL).
    No shadows: removed triangles would still cast them (and a shadow map costs 0.1 s to set up).
    """

    def __init__(self, sim: CuttingSim, camera: str = "top", size: tuple[int, int] = (640, 480),
                 overlays: bool = True, text: bool = True, samples: int = 0,
                 label: str = "", max_geom: int = 5000):
        if camera not in (*CAMERAS, "both"):
            raise MdrltError(f"unknown camera {camera!r}; choose from top, oblique, both")
        self.sim, self.overlays, self.text, self.label = sim, overlays, text, label
        self.cameras = CAMERAS if camera == "both" else (camera,)
        self.width, self.height = size
        full = (self.width * len(self.cameras), self.height)
        self._gl = gl_context(*full)
        g, q = sim.model.vis.global_, sim.model.vis.quality
        saved = g.offwidth, g.offheight, q.offsamples, q.shadowsize
        try:  # the context's buffers are made from these (visual-only) settings: just what we need
            g.offwidth, g.offheight, q.offsamples, q.shadowsize = *full, samples, 16
            from OpenGL import GL  # after gl_context: PyOpenGL's platform is the backend's
            self._flush = GL.glFlush
            self._con = mujoco.MjrContext(sim.model, mujoco.mjtFontScale.mjFONTSCALE_100)
            mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN, self._con)
        except Exception as e:
            self._gl.free()
            raise _gl_error(gl_backend(), e) from e
        finally:
            g.offwidth, g.offheight, q.offsamples, q.shadowsize = saved
        self.scene = mujoco.MjvScene(sim.model, maxgeom=max_geom)
        self.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = 0
        self.option = mujoco.MjvOption()
        self.option.flags[mujoco.mjtVisFlag.mjVIS_FLEXEDGE] = 0  # edges of removed triangles too
        self._cams = []
        for name in self.cameras:
            cam = mujoco.MjvCamera()
            cam.type, cam.fixedcamid = mujoco.mjtCamera.mjCAMERA_FIXED, sim.model.camera(name).id
            self._cams.append(cam)
        self._rect = mujoco.MjrRect(0, 0, *full)
        self._pixels = np.empty((full[1], full[0], 3), np.uint8)
        self._legend = self._draw_legend() if overlays and text else None
        self._episode = None
        self.frames = 0
        mesh = sim.mesh
        self._centres = mesh.rest_mm[mesh.elem].mean(axis=1)  # of the rest triangles (mm)
        self._tree = cKDTree(self._centres)

    def close(self):
        if self._gl is not None:
            self._gl.make_current()
            self._con.free()
            self._gl.free()
            self._gl = None

    def __enter__(self) -> "EpisodeRecorder":
        return self

    def __exit__(self, *exc):
        self.close()

    # --------------------------------------------------------------- overlays
    def _watch(self, episode):
        """Tie the episode's fixed geometry (contour, segments) to the sheet once."""
        if episode is self._episode:
            return
        self._outside = ~shapely.contains_xy(episode.contour.ideal_region(), *self._centres.T)
        self._segments = [self._on_sheet(_simplified(s.points)) for s in episode.segments]
        self._episode = episode

    def _on_sheet(self, points_mm) -> SheetPoints:
        return SheetPoints(self.sim.mesh, self._tree, points_mm)

    def _add(self, gtype: int, rgba, size=_ZERO, pos=_ZERO) -> mujoco.MjvGeom | None:
        s = self.scene
        if s.ngeom >= s.maxgeom:
            return None
        g = s.geoms[s.ngeom]
        mujoco.mjv_initGeom(g, gtype, size, pos, _EYE, np.asarray(rgba, np.float32))
        g.category = mujoco.mjtCatBit.mjCAT_DECOR
        s.ngeom += 1
        return g

    def _lines(self, segments: np.ndarray, rgba, width_px: float):
        for a, b in segments:
            g = self._add(mujoco.mjtGeom.mjGEOM_LINE, rgba)
            if g is None:
                return
            mujoco.mjv_connector(g, mujoco.mjtGeom.mjGEOM_LINE, width_px, a, b)

    def _draw_overlays(self, episode):
        self._watch(episode)
        sim = self.sim
        xpos = sim.vertex_positions_mm() / 1000.0
        side = (sim.cut.intact, self._outside)  # lines sit on the sheet outside the region
        current = None if episode.done else episode.plan.order[episode.stroke]
        for k, seg in enumerate(self._segments):  # the ideal contour is its segments
            name, width = ("segment being cut", 1) if k == current else ("ideal contour", 0)
            self._lines(seg.segments(xpos, *side), COLOURS[name], _LINE_PX[width])
        cut = _simplified(episode.material_path(), max_jump_mm=4 * episode.config.cut.step_mm)
        if len(cut) > 1:
            self._lines(self._on_sheet(cut).segments(xpos, *side, 2 * _LIFT_M),
                        COLOURS["actual cut"], _LINE_PX[0])
        size = np.full(3, _PIN_RADIUS_M)
        for v in sim.fixed_pins:
            self._add(mujoco.mjtGeom.mjGEOM_SPHERE, COLOURS["fixed pins"], size, xpos[v])
        if sim.gripper_vertex >= 0:
            self._add(mujoco.mjtGeom.mjGEOM_SPHERE, COLOURS["gripper pinch"], size,
                      xpos[sim.gripper_vertex])

    def _draw_legend(self):
        """The colour legend's pixels on black, once, cropped to (box, pixels, mask): text
        costs software GL ~1 ms a frame, pasting it ~20 µs."""
        mujoco.mjr_rectangle(mujoco.MjrRect(0, 0, self.width, self.height), 0, 0, 0, 1)
        step = 1.25 * self._con.charHeight / self.height  # mjr_text: relative to the viewport
        for k, (name, rgba) in enumerate(reversed(COLOURS.items())):
            mujoco.mjr_text(mujoco.mjtFont.mjFONT_NORMAL, name, self._con, 0.015,
                            0.02 + step * k, *rgba[:3])
        mujoco.mjr_readPixels(self._pixels, None, self._rect, self._con)
        mask = self._pixels[::-1, :self.width].max(axis=2) > 48
        rows, cols = np.flatnonzero(mask.any(axis=1)), np.flatnonzero(mask.any(axis=0))
        if not len(rows):
            return None
        box = slice(rows[0], rows[-1] + 1), slice(cols[0], cols[-1] + 1)
        return box, self._pixels[::-1, :self.width][box].copy(), mask[box]

    def _draw_title(self, episode, viewport: mujoco.MjrRect):
        stroke = min(episode.stroke + 1, len(episode.trajectory))
        mujoco.mjr_overlay(mujoco.mjtFont.mjFONT_NORMAL, mujoco.mjtGridPos.mjGRID_TOPLEFT,
                           viewport, f"{self.label}  {episode.contour.name}  stroke {stroke}/"
                           f"{len(episode.trajectory)}".lstrip(), f"t = {self.sim.time_s:.2f} s",
                           self._con)

    # ---------------------------------------------------------------- frames
    def submit(self, episode=None):
        """Draw the current state; the GL goes on rendering it in the background (software GL
        on other cores, or the GPU) while the caller steps the physics, until `read`."""
        if episode is not None and episode.sim is not self.sim:
            raise ValueError("the episode runs on another CuttingSim than this recorder's")
        m, d = self.sim.model, self.sim.data
        self._gl.make_current()
        mujoco.mjv_updateScene(m, d, self.option, None, self._cams[0],
                               mujoco.mjtCatBit.mjCAT_ALL, self.scene)
        if self.overlays and episode is not None:
            self._draw_overlays(episode)
        for k, cam in enumerate(self._cams):
            if k:
                mujoco.mjv_updateCamera(m, d, cam, self.scene)
            viewport = mujoco.MjrRect(k * self.width, 0, self.width, self.height)
            mujoco.mjr_render(viewport, self.scene, self._con)
            if self.text and episode is not None:
                self._draw_title(episode, viewport)
        self._flush()

    def read(self) -> np.ndarray:
        """The frame `submit` drew, RGB (a view that the next `read` overwrites)."""
        mujoco.mjr_readPixels(self._pixels, None, self._rect, self._con)
        frame = self._pixels[::-1]
        if self._legend is not None:
            (rows, cols), pixels, mask = self._legend
            for k in range(len(self.cameras)):
                x0 = k * self.width
                frame[rows, x0 + cols.start:x0 + cols.stop][mask] = pixels[mask]
        return frame

    def render(self, episode=None) -> np.ndarray:
        """The current state as an RGB frame (a view that the next call overwrites)."""
        self.submit(episode)
        return self.read()

    def record(self, episode, controller=None, fps: float = 30.0,
               sink: Callable[[np.ndarray], None] | None = None):
        """Run the episode to its end with `controller`, handing `sink` a frame every 1/fps of
        simulated time (from now) and one of the final state; returns the EpisodeResult.
        A frame is read back when the next one is due, so that rendering overlaps the
        physics; `frames` counts them."""
        check_fps(fps)
        sink = sink or (lambda frame: None)
        t0, n = self.sim.time_s, 0

        def capture():
            nonlocal n
            if n:
                sink(self.read())
            self.submit(episode)
            n += 1

        def watching(ep):
            while self.sim.time_s >= t0 + n / fps - 1e-9:
                capture()
            return None if controller is None else controller(ep)

        result = episode.run(watching)
        if self.sim.time_s > t0 + (n - 1) / fps + 1e-9:
            capture()
        sink(self.read())
        self.frames = n
        return result


class VideoWriter:
    """An H.264 MP4 of RGB frames, keeping the last frame for a PNG. A background thread feeds
    imageio-ffmpeg, so that the caller does not wait on the pipe."""

    def __init__(self, path: str | Path, fps: float = 30.0):
        self.path, self.fps, self.frames, self.last = Path(path), fps, 0, None
        self._queue: queue.Queue = queue.Queue(maxsize=8)
        self._thread: threading.Thread | None = None
        self._error: Exception | None = None

    def _feed(self, size: tuple[int, int]):
        try:
            gen = imageio_ffmpeg.write_frames(
                str(self.path), size, fps=self.fps, quality=None, codec="libx264",
                macro_block_size=2, output_params=_X264)
            gen.send(None)
            while (frame := self._queue.get()) is not None:
                gen.send(frame)
            gen.close()
        except Exception as e:
            self._error = e
            while self._queue.get() is not None:  # let the caller finish
                pass

    def __call__(self, frame: np.ndarray):
        if self._thread is None:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self._thread = threading.Thread(target=self._feed, daemon=True,
                                            args=((frame.shape[1], frame.shape[0]),))
            self._thread.start()
        self.last = np.array(frame)  # a copy: renderers reuse their frame buffer
        self._queue.put(self.last)
        self.frames += 1

    def close(self, png: str | Path | None = None) -> Path | None:
        """Finish the MP4; write the last frame to `png` (default: the MP4's name, .png)."""
        if self._thread is not None:
            self._queue.put(None)
            self._thread.join()
            self._thread = None
        if self._error is not None:
            raise MdrltError(f"{self.path}: writing the video failed "
                             f"({' '.join(str(self._error).split())})") from self._error
        if self.last is None:
            return None
        png = Path(png) if png else self.path.with_suffix(".png")
        iio.imwrite(png, self.last, compress_level=1)  # 15 ms instead of 80
        return png


def check_fps(fps: float) -> float:
    """fps in (0, MAX_FPS]: a frame is due every 1/fps s, so 0 or less would never end."""
    if not 0 < fps <= MAX_FPS:  # also NaN
        raise MdrltError(f"--fps must be above 0 and at most {MAX_FPS:g}, got {fps:g}")
    return fps


def _check_out(path: str | Path) -> Path:
    path = Path(path)
    if path.suffix.lower() != ".mp4":
        raise MdrltError(f"the video must be an .mp4 file, got {str(path)!r}")
    if path.is_dir():
        raise MdrltError(f"{path}: is a folder; name an .mp4 file")
    return path


def record_episode(episode, controller=None, out_path: str | Path = "episode.mp4",
                   camera: str = "top", fps: float = 30.0, size: tuple[int, int] = (640, 480),
                   overlays: bool = True, text: bool = True, samples: int = 0,
                   label: str = "") -> dict:
    """Run `episode` (from its current state) with `controller` and write an MP4 and a PNG of
    its last frame; returns dict(frames, path, png, size, fps, camera, result)."""
    out = _check_out(out_path)
    writer = VideoWriter(out, fps)
    try:
        with EpisodeRecorder(episode.sim, camera, size, overlays, text, samples, label) as rec:
            result = rec.record(episode, controller, fps, writer)
    finally:
        png = writer.close()  # also what was recorded before an error
    return dict(frames=writer.frames, path=str(out), png=str(png), fps=fps, camera=camera,
                size=[int(writer.last.shape[1]), int(writer.last.shape[0])],
                result=result.summary())


def record_side_by_side(episodes: Sequence, controllers: Sequence, out_path: str | Path,
                        camera: str = "oblique", fps: float = 30.0,
                        size: tuple[int, int] = (640, 480), text: bool = True,
                        labels: Sequence[str] | None = None) -> dict:
    """Episodes recorded one after the other (each on its own `sim`), then written side by
    side in one MP4, titled with `labels` (a shorter clip holds its last frame); returns
    dict(frames, path, png, results)."""
    out = _check_out(out_path)
    clips, results = [], []
    labels = labels or [""] * len(episodes)
    for ep, ctl, label in zip(episodes, controllers, labels, strict=True):
        frames: list[np.ndarray] = []
        with EpisodeRecorder(ep.sim, camera, size, True, text, label=label) as rec:
            results.append(rec.record(ep, ctl, fps, lambda f: frames.append(f.copy())).summary())
        clips.append(frames)
    writer = VideoWriter(out, fps)
    for k in range(max(len(c) for c in clips)):
        writer(np.hstack([c[min(k, len(c) - 1)] for c in clips]))
    png = writer.close()
    return dict(frames=writer.frames, path=str(out), png=str(png), results=results)


def render_method(contour, method: str, out_path: str | Path, camera: str = "top",
                  fps: float = 30.0, size: tuple[int, int] = (640, 480), seed: int = 0,
                  trial: int = 0, config=None, plan=None, controller=None,
                  candidates: int | None = None) -> dict:
    """One trial of `method` on `contour` to an MP4 (+ PNG): `mdrlt render`, and `mdrlt cut
    --video` with the run's plan. Without `plan`, the method's setup phase (cutting order,
    pinch point) runs first; `controller` defaults to the method's (pass one for a trained
    policy). Returns record_episode's dict plus the plan."""
    from mdrlt.config import Config
    from mdrlt.episode import Episode
    from mdrlt.methods import DEFAULT_CANDIDATES, controller_for, run_baseline
    _check_out(out_path)
    check_fps(fps)
    check_gl()  # fail before the (long) setup phase
    config = config or Config()
    if controller is None:
        controller = controller_for(method)
    if plan is None:
        plan = run_baseline(contour, method, trials=1, seed=seed, config=config,
                            candidates=candidates or DEFAULT_CANDIDATES).plan
    episode = Episode(contour, plan, config, seed=seed, trial=trial)
    info = record_episode(episode, controller, out_path, camera, fps, size,
                          label=method.upper())
    return dict(info, contour=contour.name, method=method, seed=seed, trial=trial,
                order=list(plan.order), reversed=plan.reverse,
                pinch_point=None if plan.pinch_for(0) is None else list(plan.pinch_for(0)))


def world_to_pixel(model: mujoco.MjModel, data: mujoco.MjData, camera: str,
                   point_m, size: tuple[int, int]) -> tuple[float, float]:
    """Where a world point (m) appears in a camera's (width, height) image: (column, row)."""
    cam = model.camera(camera).id
    rel = data.cam_xmat[cam].reshape(3, 3).T @ (np.asarray(point_m, float) - data.cam_xpos[cam])
    f = 0.5 * size[1] / np.tan(np.radians(model.cam_fovy[cam]) / 2)
    return 0.5 * size[0] + f * rel[0] / -rel[2], 0.5 * size[1] - f * rel[1] / -rel[2]
