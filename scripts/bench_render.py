"""What recording costs: one episode's wall time without and with an MP4 (default 640 x 480,
30 fps, top camera), medians over repeats. Prints one JSON object.

    MUJOCO_GL=egl python scripts/bench_render.py [--contour A] [--method stp] [--repeats 3]

The plan is fixed (segments in order, the gripper at --pinch), so the numbers measure the
episode, not the setup phase. "with" includes making the GL context and writing MP4 + PNG.
CPU seconds (this process's threads, software GL included, plus ffmpeg) are reported too:
on a machine shared with other jobs they vary less than wall time.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import tempfile
import time

os.environ.setdefault("MUJOCO_GL", "egl")

from mdrlt.config import Config  # noqa: E402
from mdrlt.contours import load_contour, split_segments  # noqa: E402
from mdrlt.episode import CutPlan, Episode  # noqa: E402
from mdrlt.methods import controller_for  # noqa: E402
from mdrlt.render import EpisodeRecorder, check_gl, parse_size, record_episode  # noqa: E402
from mdrlt.sim.simulator import CuttingSim  # noqa: E402


def _gl_renderer(sim: CuttingSim) -> str:
    """The GL_RENDERER string (e.g. llvmpipe = software, or the GPU's name)."""
    from OpenGL import GL
    with EpisodeRecorder(sim, "top", (16, 16)):
        return GL.glGetString(GL.GL_RENDERER).decode()


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--contour", default="A")
    p.add_argument("--method", default="stp", choices=["ntb", "sfp", "stp"])
    p.add_argument("--pinch", type=float, nargs=2, default=(50.0, 50.0), metavar=("X", "Y"))
    p.add_argument("--camera", default="top", choices=["top", "oblique", "both"])
    p.add_argument("--size", default="640x480")
    p.add_argument("--fps", type=float, default=30.0)
    p.add_argument("--samples", type=int, default=0, help="MSAA samples (default 0)")
    p.add_argument("--repeats", type=int, default=3)
    args = p.parse_args(argv)
    backend = check_gl()
    contour, config = load_contour(args.contour), Config()
    plan = CutPlan(tuple(range(len(split_segments(contour)))), False)
    if args.method != "ntb":
        plan = plan.with_pinch(args.pinch)
    controller, size = controller_for(args.method), parse_size(args.size)
    sim = CuttingSim(config)
    out = os.path.join(tempfile.mkdtemp(prefix="mdrlt_bench_"), "episode.mp4")
    frames = 0

    def clocks() -> tuple[float, float]:
        own, kids = (resource.getrusage(w) for w in (resource.RUSAGE_SELF,
                                                     resource.RUSAGE_CHILDREN))
        return time.perf_counter(), own.ru_utime + own.ru_stime + kids.ru_utime + kids.ru_stime

    def plain():
        Episode(contour, plan, config, sim=sim).run(controller)

    def rendered():
        nonlocal frames
        frames = record_episode(Episode(contour, plan, config, sim=sim), controller, out,
                                args.camera, args.fps, size, samples=args.samples)["frames"]

    plain(), rendered()  # warm up (compiled model, ffmpeg binary, GL driver)
    runs: dict[str, list[tuple[float, float]]] = {"plain": [], "rendered": []}
    for _ in range(args.repeats):
        for name, run in (("plain", plain), ("rendered", rendered)):
            t0 = clocks()
            run()
            runs[name].append(tuple(b - a for a, b in zip(t0, clocks())))
    med = {k: [statistics.median(r[i] for r in v) for i in (0, 1)] for k, v in runs.items()}
    print(json.dumps(dict(
        contour=contour.name, method=args.method, camera=args.camera, size=args.size,
        fps=args.fps, samples=args.samples, frames=frames, repeats=args.repeats,
        backend=backend, gl_renderer=_gl_renderer(sim), cpus=os.cpu_count(),
        episode_s=round(med["plain"][0], 3), episode_with_render_s=round(med["rendered"][0], 3),
        ratio=round(med["rendered"][0] / med["plain"][0], 3),
        cpu_s=round(med["plain"][1], 3), cpu_with_render_s=round(med["rendered"][1], 3),
        cpu_ratio=round(med["rendered"][1] / med["plain"][1], 3),
        runs_wall_s={k: [round(r[0], 3) for r in v] for k, v in runs.items()})))


if __name__ == "__main__":
    main()
