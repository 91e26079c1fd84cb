"""The `mdrlt` command line. Bad input exits with code 2 and one line naming the problem."""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import replace

from mdrlt.errors import MdrltError


def _load(spec: str):
    from mdrlt.contours import load_contour
    return load_contour(spec)


def cmd_contours_list(args) -> int:
    from mdrlt.contours import describe, get_testbed, split_segments
    rows = []
    for name, c in get_testbed().items():
        rows.append(dict(name=name, kind="closed" if c.closed else "open",
                         length_mm=round(c.length_mm, 1), segments=len(split_segments(c)),
                         description=describe(name)))
    if args.json:
        print(json.dumps(rows, indent=1))
    else:
        for r in rows:
            print(f"{r['name']:>2}  {r['kind']:<6}  {r['length_mm']:6.1f} mm  "
                  f"{r['segments']} segments  {r['description']}")
    return 0


def cmd_contours_show(args) -> int:
    from mdrlt.config import Config
    from mdrlt.contours import joint_points, split_segments
    from mdrlt.methods import choose_order
    c = _load(args.contour)
    segs = split_segments(c)
    joints = joint_points(c, segs)
    info = dict(contour=c.name, closed=c.closed, length_mm=round(c.length_mm, 2),
                ideal_area_mm2=round(c.ideal_region().area, 2),
                segments=[dict(index=s.index, points=len(s.points),
                               x_range_mm=[round(float(s.points[:, 0].min()), 2),
                                           round(float(s.points[:, 0].max()), 2)])
                          for s in segs],
                joint_points_mm=[[round(float(x), 2), round(float(y), 2)] for x, y in joints])
    if not args.no_order:
        plan, tried = choose_order(c, Config(), quiet=args.json)
        info["order"] = list(plan.order)
        info["reversed"] = plan.reverse
        info["order_ntb_mm2"] = round(min(s for _, s in tried), 2)
    if args.png:
        from mdrlt.plots import show_contour
        shown = show_contour(c, args.png, order=info.get("order"))
        info["png"] = shown["png"]
        info["candidates_mm"] = shown["candidates_mm"]
    if args.json:
        print(json.dumps(info))
    else:
        for k, v in info.items():
            print(f"{k}: {v}")
    return 0


def _config(args):
    from mdrlt.config import Config
    cfg = Config()
    return replace(cfg, sim=replace(cfg.sim, tools=getattr(args, "tools", "kinematic")))


def cmd_cut(args) -> int:
    from mdrlt.methods import run_baseline
    c = _load(args.contour)
    if args.trials < 1:
        raise MdrltError(f"--trials must be at least 1, got {args.trials}")
    if args.method in LEARNED:
        if not args.run:
            raise MdrltError(f"--method {args.method} needs --run DIR (from `mdrlt search`)")
        from mdrlt.search.multipoint import cut_with_run
        run = cut_with_run(c, args.run, args.method, args.trials, args.seed, _config(args))
    else:
        run = run_baseline(c, args.method, trials=args.trials, seed=args.seed,
                           config=_config(args), candidates=args.candidates, quiet=args.json)
    out = run.to_json()
    if args.video:
        out["video"] = _render(c, args.method, args.video, run.plan, args, seed=args.seed)
    if args.json:
        print(json.dumps(out))
    else:
        print(f"{out['contour']} {out['method']}: order {out['order']}"
              f"{' reversed' if out['reversed'] else ''}, pinch point {out['pinch_point']}")
        for i, t in enumerate(out["trials"]):
            print(f"  trial {i}: {t['symmetric_difference_mm2']:8.1f} mm²  lattice "
                  f"{t['lattice_score']:4d}  pieces {t['pieces']}  "
                  f"{'UNSTABLE' if t['unstable'] else ''}")
        print(f"  mean {out['mean_symmetric_difference_mm2']:.1f} mm² ± "
              f"{out['std_symmetric_difference_mm2']:.1f}")
    return 0


LEARNED = ("sdrlt", "mdrlt1", "mdrlt2")


def _render(contour, method, out_path, plan=None, args=None, seed=0, camera="top", fps=30.0,
            size="640x480") -> dict:
    """Render one trial of a method (a learned one from args.run) to an MP4 and a PNG."""
    from mdrlt.render import check_gl, parse_size, render_method
    check_gl()
    controller = None
    config = _config(args)
    if method in LEARNED:
        from mdrlt.search.jobs import LearnedController
        from mdrlt.search.multipoint import load_run
        from mdrlt.train import load_policy
        if not getattr(args, "run", None):
            raise MdrltError(f"--method {method} needs --run DIR (from `mdrlt search`)")
        plan, tasks, dirs = load_run(contour, args.run, method, config)
        controller = LearnedController(tasks, [load_policy(d) for d in dirs])
    info = render_method(contour, method, out_path, camera=camera, fps=fps,
                         size=parse_size(size), seed=seed, config=config, plan=plan,
                         controller=controller)
    return dict(path=str(info["path"]), png=str(info["png"]), frames=info["frames"])


def cmd_render(args) -> int:
    c = _load(args.contour)
    info = _render(c, args.method, args.out, None, args, seed=args.seed, camera=args.camera,
                   fps=args.fps, size=args.size)
    print(json.dumps(info) if args.json else f"wrote {info['path']} and {info['png']} "
                                               f"({info['frames']} frames)")
    return 0


def _pinch(args, contour):
    x, y = args.pinch
    w, h = contour.sheet_mm
    if not (0 <= x <= w and 0 <= y <= h):
        raise MdrltError(f"--pinch ({x:g}, {y:g}) mm is off the {w:g} x {h:g} mm sheet")
    return (x, y)


def cmd_train(args) -> int:
    from mdrlt.config import Config
    from mdrlt.envs.suite import TensionTaskConfig
    from mdrlt.train import TrainConfig, train_policy
    c = _load(args.contour)
    config = Config() if args.vary else Config().nominal()
    task = TensionTaskConfig(pinch_mm=_pinch(args, c), segment=args.segment, config=config)
    kw = dict(iterations=args.iterations, batch=args.batch, step_size=args.step_size,
              gamma=args.gamma, seed=args.seed)
    if args.workers:
        kw["n_envs"] = args.workers
    for k in ("iterations", "batch"):
        if kw[k] < 1:
            raise MdrltError(f"--{k} must be at least 1")
    from mdrlt.envs.suite import TensionTask
    TensionTask(c, task)  # checks the segment and pinch before any work starts
    summary = train_policy(c, task, TrainConfig(**kw), args.out, quiet=args.json)
    print(json.dumps(summary) if args.json else
          f"policy: {summary['policy']}  ({summary['iterations']} iterations, mean score "
          f"{summary['first_mean_score_mm2']} -> {summary['last_mean_score_mm2']} mm²)")
    return 0


def cmd_search(args) -> int:
    c = _load(args.contour)
    if args.workers is not None and args.workers < 1:
        raise MdrltError(f"--workers must be at least 1, got {args.workers}")
    from mdrlt.search.multipoint import run_search
    sel = run_search(c, args.variant, args.out, profile=args.profile, seed=args.seed,
                     workers=args.workers, executor=args.executor, ray_address=args.ray_address,
                     quiet=args.json)
    print(json.dumps(sel) if args.json else
          f"pinch points {sel['pinch_points']}, fixed pins {sel['fixed_pins']}: "
          f"{sel['best_symmetric_difference_mm2']} mm² ({sel['candidates_trained']} candidates, "
          f"{sel['combinations_evaluated']} combinations); cut with: mdrlt cut {args.contour} "
          f"--method {args.variant} --run {args.out}")
    return 0


def cmd_reproduce(args) -> int:
    from mdrlt.experiments import reproduce, resolve_contours
    if args.trials < 1:
        raise MdrltError(f"--trials must be at least 1, got {args.trials}")
    contours = resolve_contours(args.contours)
    summary = reproduce(contours, args.out, methods=tuple(args.methods), trials=args.trials,
                        seed=args.seed, profile=args.profile, workers=args.workers,
                        executor=args.executor, ray_address=args.ray_address, quiet=args.json)
    if args.json:
        print(json.dumps(summary["overall"]))
        return 0
    from pathlib import Path
    out = Path(args.out)
    print((out / "table1.md").read_text())
    for m, o in summary["overall"].items():
        print(f"{m:>7}: improvement over NTB {o['mean_improvement_over_ntb']:+.3f}, "
              f"spread {o['mean_spread_mm2']:.1f} mm², best on {o['best_on']}")
    for f in ("table1.csv", "table1.md", "fig8.png", "fig9.png", "summary.json"):
        print(f"wrote {out / f}")
    if args.video:
        first, method = contours[0], summary["contours"][contours[0].name]["best"]
        args.run = out / "contours" / first.name / f"search_{method}"
        info = _render(first, method, out / f"{first.name}_{method}.mp4", None, args,
                       seed=args.seed)
        print(f"wrote {info['path']} (the best method on {first.name})")
    return 0


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="mdrlt", description=__doc__.splitlines()[0].rstrip("."))
    sub = p.add_subparsers(dest="command", required=True)

    con = sub.add_parser("contours", help="the contour testbed and contour files")
    csub = con.add_subparsers(dest="contours_command", required=True)
    ls = csub.add_parser("list", help="list the built-in testbed A-N")
    ls.add_argument("--json", action="store_true")
    ls.set_defaults(func=cmd_contours_list)
    show = csub.add_parser("show", help="segments, joint areas and cutting order of a contour")
    show.add_argument("contour", help="testbed name (A-N) or a .json / Berkeley .npz file")
    show.add_argument("--png", help="also draw it to this PNG file")
    show.add_argument("--no-order", action="store_true",
                      help="skip the cutting-order search (it simulates every order)")
    show.add_argument("--json", action="store_true", help="print one JSON object")
    show.set_defaults(func=cmd_contours_show)

    cut = sub.add_parser("cut", help="cut a contour with a method over seeded trials")
    cut.add_argument("contour", help="testbed name (A-N) or a .json / Berkeley .npz file")
    cut.add_argument("--method", default="ntb", choices=["ntb", "sfp", "stp", *LEARNED],
                     help="ntb: no gripper; sfp: fixed pinch, no tension; stp: analytic "
                          "tension; sdrlt: the learned policy of a search run (--run)")
    cut.add_argument("--run", help="search run directory (for learned methods)")
    cut.add_argument("--tools", default="kinematic", choices=["kinematic", "arm"],
                     help="kinematic: mocap tools (fast, default); arm: dVRK-like PSMs drive "
                          "the scissor and the gripper")
    cut.add_argument("--trials", type=int, default=10, help="varied trials (default 10)")
    cut.add_argument("--seed", type=int, default=0)
    cut.add_argument("--candidates", type=int, default=10,
                     help="pinch-point candidates sfp/stp choose from (default 10)")
    cut.add_argument("--video", metavar="OUT.mp4",
                     help="also render trial 0 to this MP4 (and its last frame as a PNG)")
    cut.add_argument("--json", action="store_true", help="print one JSON object, no progress")
    cut.set_defaults(func=cmd_cut)

    rn = sub.add_parser("render", help="an offscreen MP4 (and PNG) of one cutting episode")
    rn.add_argument("contour", help="testbed name (A-N) or a .json / Berkeley .npz file")
    rn.add_argument("--method", default="ntb", choices=["ntb", "sfp", "stp", *LEARNED])
    rn.add_argument("--run", help="search run directory (for learned methods)")
    rn.add_argument("--out", required=True, help="the MP4 to write")
    rn.add_argument("--camera", default="top", choices=["top", "oblique", "both"])
    rn.add_argument("--fps", type=float, default=30.0)
    rn.add_argument("--size", default="640x480", help="WIDTHxHEIGHT per camera view")
    rn.add_argument("--seed", type=int, default=0)
    rn.add_argument("--tools", default="kinematic", choices=["kinematic", "arm"])
    rn.add_argument("--json", action="store_true")
    rn.set_defaults(func=cmd_render)

    tr = sub.add_parser("train", help="train one pinch point's TRPO tensioning policy")
    tr.add_argument("contour", help="testbed name (A-N) or a .json / Berkeley .npz file")
    tr.add_argument("--pinch", type=float, nargs=2, required=True, metavar=("X", "Y"),
                    help="pinch point in mm (sheet frame)")
    tr.add_argument("--segment", type=int, help="learn on this segment only (cutting order)")
    tr.add_argument("--iterations", type=int, default=20)
    tr.add_argument("--batch", type=int, default=500, help="environment steps per iteration")
    tr.add_argument("--step-size", type=float, default=0.01, help="TRPO KL bound")
    tr.add_argument("--gamma", type=float, default=1.0)
    tr.add_argument("--workers", type=int, help="environment processes (default: the cores)")
    tr.add_argument("--seed", type=int, default=0)
    tr.add_argument("--vary", action="store_true",
                    help="train on varied sheets (default: the nominal sheet, like the seed)")
    tr.add_argument("--out", required=True, help="run directory (rerun to resume)")
    tr.add_argument("--json", action="store_true")
    tr.set_defaults(func=cmd_train)

    se = sub.add_parser("search", help="search pinch points and train their policies")
    se.add_argument("contour", help="testbed name (A-N) or a .json / Berkeley .npz file")
    se.add_argument("--variant", default="mdrlt2", choices=list(LEARNED),
                    help="sdrlt: one pinch point; mdrlt1: one per segment; mdrlt2: plus "
                         "fixed pins at the joints (default)")
    se.add_argument("--profile", default="quick", choices=["quick", "paper"],
                    help="quick: small, for trying and CI; paper: the seed's settings")
    se.add_argument("--workers", type=int, help="parallel jobs (default: the cores)")
    se.add_argument("--executor", default="local", choices=["local", "ray"])
    se.add_argument("--ray-address", help="an existing Ray cluster (default: start one here)")
    se.add_argument("--seed", type=int, default=0)
    se.add_argument("--out", required=True, help="run directory (rerun to resume)")
    se.add_argument("--json", action="store_true")
    se.set_defaults(func=cmd_search)

    from mdrlt.experiments import METHODS
    rp = sub.add_parser("reproduce", help="the seed's evaluation: Table 1, Fig. 8, Fig. 9")
    rp.add_argument("--contours", nargs="+", default=["testbed"],
                    help="`testbed`, a folder of .json/.npz files, or names/files")
    rp.add_argument("--methods", nargs="+", default=list(METHODS), choices=list(METHODS))
    rp.add_argument("--trials", type=int, default=10)
    rp.add_argument("--seed", type=int, default=0)
    rp.add_argument("--profile", default="quick", choices=["quick", "paper"])
    rp.add_argument("--workers", type=int, help="parallel jobs (default: the cores)")
    rp.add_argument("--executor", default="local", choices=["local", "ray"])
    rp.add_argument("--ray-address", help="an existing Ray cluster (default: start one here)")
    rp.add_argument("--out", required=True, help="output directory (rerun to resume)")
    rp.add_argument("--video", action="store_true", help="also render the first contour's cut")
    rp.add_argument("--json", action="store_true", help="print the overall numbers as JSON")
    rp.set_defaults(func=cmd_reproduce)
    return p


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except MdrltError as e:
        print(f"mdrlt: error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("mdrlt: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
