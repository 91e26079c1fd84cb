"""The `mdrlt` command line. Bad input exits with code 2 and one line naming the problem;
Ctrl-C exits 130 and SIGTERM 143, with one line, keeping the work that finished."""

from __future__ import annotations

import argparse
import codecs
import json
import math
import os
import signal
import sys
import typing
import warnings
from collections import Counter
from dataclasses import replace
from pathlib import Path

from mdrlt.errors import MdrltError
from mdrlt.registry import (ALGORITHMS, DEFAULT_CANDIDATES,
                            DEFAULT_PROFILE, HELP, LEARNED, METHODS, PROFILES, REWARDS,
                            baseline_candidates, method_cost)
from mdrlt.rundir import (check_out_dir, check_out_file, check_path, check_reproduction,
                          check_search_run)

MAX_TRIALS = 10_000
MAX_CANDIDATES = 1_000
MAX_WORKERS = 256
LONG_EPISODES = 50  #: jobs of this many episodes or more say so before they start


def _num(v) -> str:
    """A number as people write it: 4294967295, 0.01, nan."""
    return str(int(v)) if math.isfinite(v) and v == int(v) else f"{v:g}"


def _in(lo, hi=math.inf, open_lo=False):
    """A check that a number lies in [lo, hi] ((lo, hi] if open_lo), and what it says."""
    what = (f"above {_num(lo)}" if open_lo else f"at least {_num(lo)}") + \
        (f" and at most {_num(hi)}" if hi < math.inf else "")
    return (lambda v: math.isfinite(v) and (v > lo if open_lo else v >= lo) and v <= hi), what


#: every numeric option's range: argparse dest -> (check, what it must be); fps: see below
RANGES = dict(seed=_in(0, 2**32 - 1), trials=_in(1, MAX_TRIALS),
              candidates=_in(1, MAX_CANDIDATES), iterations=_in(1), batch=_in(1),
              workers=_in(1, MAX_WORKERS), segment=_in(0), step_size=_in(0, open_lo=True),
              gamma=_in(0, 1, open_lo=True))


def check_ranges(args):
    """MdrltError naming the first numeric option out of its range."""
    ranges = dict(RANGES)
    if hasattr(args, "fps"):  # only where rendering (its module loads the GL)
        from mdrlt.render import MAX_FPS
        ranges["fps"] = _in(0, MAX_FPS, open_lo=True)
    for dest, (ok, what) in ranges.items():
        v = getattr(args, dest, None)
        if v is not None and not ok(v):
            raise MdrltError(f"--{dest.replace('_', '-')} must be {what}, got {_num(v)}")


def _path(text: str) -> str:
    """argparse's type of every path argument: one the system can look up (no name too long,
    no loop of links), so that no check after parsing trips over it."""
    try:
        check_path(text, "")
    except MdrltError as e:
        raise argparse.ArgumentTypeError(str(e).strip()) from None
    return text


def _xy(p) -> str:
    """A point (mm) as "(58.333, 50)"."""
    return "none" if p is None else "(" + ", ".join(f"{round(v, 3):g}" for v in p) + ")"


def _say_cost(args, what: str, cost: Counter):
    """Before a long job (training, or LONG_EPISODES episodes or more): what it will run
    (upper bounds), on stdout, so that stderr holds nothing but progress and errors."""
    n, p = cost["episodes"], cost["policies"]
    parts = [f"{n} episodes"] * bool(n) + [
        f"{p} TRPO polic{'y' if p == 1 else 'ies'} trained ({cost['steps']} environment "
        "steps)"] * bool(p)
    if (p or n >= LONG_EPISODES) and not args.json:
        print(f"{what}: at most {', '.join(parts)}", flush=True)


def _order_episodes(contour, config) -> int:
    """Episodes' worth of the cutting-order search (exhaustive or beam; none once cached)."""
    from mdrlt.contours import split_segments
    from mdrlt.methods import _order_cache, order_search_cost, order_search_kind
    kind = order_search_kind(len(split_segments(contour)))
    if _order_cache(contour, config).exists():
        return 0
    return int(round(order_search_cost(contour, kind)["episodes"]))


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
    png = _png_path(args.png) if args.png else None
    if not args.no_order:
        _say_cost(args, f"{c.name}: cutting order", Counter(episodes=_order_episodes(c, Config())))
        plan, tried = choose_order(c, Config(), quiet=args.json)
        info["order"] = list(plan.order)
        info["reversed"] = plan.reverse
        info["order_ntb_mm2"] = round(min(s for _, s in tried), 2)
    if png:
        from mdrlt.plots import show_contour
        shown = show_contour(c, png, order=info.get("order"))
        info["png"] = shown["png"]
        info["candidates_mm"] = shown["candidates_mm"]
    print(json.dumps(info) if args.json else _show_text(info))
    return 0


def _png_path(path) -> Path:
    """--png's file: `.png` added where there is no suffix (as matplotlib does)."""
    p = Path(path)
    if not p.is_dir() and p.suffix == "":
        p = p.with_name(p.name + ".png")
    if p.suffix.lower() != ".png" and not p.is_dir():
        raise MdrltError(f"--png {p}: name a .png file")
    return check_out_file(p, "--png")


def _show_text(info: dict) -> str:
    """`contours show` for people."""
    lines = [f"contour {info['contour']}: {'closed' if info['closed'] else 'open'}, "
             f"{info['length_mm']:g} mm long, ideal area {info['ideal_area_mm2']:g} mm²",
             f"segments: {len(info['segments'])}"]
    lines += [f"  {s['index']}: {s['points']} points, x from {s['x_range_mm'][0]:g} to "
              f"{s['x_range_mm'][1]:g} mm" for s in info["segments"]]
    lines.append("joint points (mm): " + (", ".join(map(_xy, info["joint_points_mm"]))
                                          or "none"))
    if "order" in info:
        lines.append(f"cutting order: {' '.join(map(str, info['order']))}"
                     f"{' reversed' if info['reversed'] else ''} "
                     f"(NTB {info['order_ntb_mm2']:g} mm²)")
    if "png" in info:
        lines.append(f"pinch candidates (mm): {', '.join(map(_xy, info['candidates_mm']))}")
        lines.append(f"wrote {info['png']}")
    return "\n".join(lines)


def _config(args):
    """The default Config with the command's --tools and --regrasp-s."""
    from mdrlt.config import Config
    cfg = Config()
    tools, regrasp = getattr(args, "tools", "kinematic"), getattr(args, "regrasp_s", None)
    if regrasp is not None and tools == "arm":
        raise MdrltError("--regrasp-s is for kinematic tools: the arm tools take their own "
                         "travel time")
    cfg = replace(cfg, sim=replace(cfg.sim, tools=tools))  # arm tools: regrasp held at 0
    return cfg if regrasp is None else replace(cfg, cut=replace(cfg.cut, regrasp_s=regrasp))


def _needs_run(args):
    """A learned method's search directory, checked."""
    if args.method in LEARNED:
        if not getattr(args, "run", None):
            raise MdrltError(f"--method {args.method} needs --run DIR (from `mdrlt search`)")
        check_search_run(args.run)


def cmd_cut(args) -> int:
    from mdrlt.methods import run_baseline
    c = _load(args.contour)
    _needs_run(args)
    if args.video:
        check_out_file(args.video, "--video")
    cost = method_cost(c, args.method, args.trials, args.candidates, None)
    if args.method not in LEARNED:
        cost["episodes"] += _order_episodes(c, _config(args))
    _say_cost(args, f"{c.name} {args.method}", cost)
    if args.method in LEARNED:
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
              f"{' reversed' if out['reversed'] else ''}, pinch point {_xy(out['pinch_point'])}")
        for i, t in enumerate(out["trials"]):
            print(f"  trial {i}: {t['symmetric_difference_mm2']:8.1f} mm²  lattice "
                  f"{t['lattice_score']:4d}  pieces {t['pieces']}  "
                  f"{'UNSTABLE' if t['unstable'] else ''}")
        print(f"  mean {out['mean_symmetric_difference_mm2']:.1f} mm² ± "
              f"{out['std_symmetric_difference_mm2']:.1f}")
    return 0


def _render(contour, method, out_path, plan=None, args=None, seed=0, camera="top", fps=30.0,
            size="640x480") -> dict:
    """Render one trial of a method (a learned one from args.run) to an MP4 and a PNG."""
    from mdrlt.render import check_gl, parse_size, render_method
    check_gl()
    controller = None
    config = _config(args)
    if method in LEARNED:
        from mdrlt.search.jobs import LearnedController, load_policies
        from mdrlt.search.multipoint import load_run
        plan, tasks, dirs = load_run(contour, args.run, method, config)
        controller = LearnedController(tasks, load_policies(dirs))
    info = render_method(contour, method, out_path, camera=camera, fps=fps,
                         size=parse_size(size), seed=seed, config=config, plan=plan,
                         controller=controller)
    return dict(path=str(info["path"]), png=str(info["png"]), frames=info["frames"])


def cmd_render(args) -> int:
    c = _load(args.contour)
    _needs_run(args)
    check_out_file(args.out, "--out")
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
    prof = PROFILES[args.profile] if args.profile else None
    task = TensionTaskConfig(pinch_mm=_pinch(args, c), segment=args.segment, config=config,
                             reward=args.reward, **(prof.action_model() if prof else {}))
    given = {k: getattr(args, k) for k in ("iterations", "batch", "step_size", "gamma",
                                           "algorithm") if getattr(args, k) is not None}
    if args.workers:
        given["n_envs"] = args.workers
    cfg = prof.train_config(args.seed, **given) if prof else TrainConfig(seed=args.seed, **given)
    out = check_out_dir(args.out)
    from mdrlt.envs.suite import TensionTask
    TensionTask(c, task)  # checks the segment and pinch before any work starts
    grid = prof.base_offsets() if prof else ()
    path = prof.base_path if prof and args.segment is None else None  # SDRLT's finalists
    _say_cost(args, f"{c.name} {cfg.algorithm.upper()}", Counter(
        episodes=max(len(grid) - 1, 0) + (path.episodes() if path else 0), policies=1,
        steps=cfg.iterations * cfg.batch))
    if grid or path:  # like the profile's finalists: a residual pull around the best base
        from mdrlt.search.jobs import CandidateJob, searched_base
        task = searched_base(CandidateJob(c, task, cfg, str(out), args.seed, 0, base_grid=grid,
                                          base_search=prof.base_search, base_path=path), out)
    summary = train_policy(c, task, cfg, args.out, quiet=args.json, overwrite=args.overwrite)
    print(json.dumps(summary) if args.json else
          f"policy: {summary['policy']}  ({summary['iterations']} iterations, mean score "
          f"{summary['first_mean_score_mm2']} -> {summary['last_mean_score_mm2']} mm²)")
    return 0


def cmd_search(args) -> int:
    from mdrlt.experiments import profile_settings
    from mdrlt.rundir import claim, contour_settings
    from mdrlt.search.multipoint import run_search
    c = _load(args.contour)
    out = check_out_dir(args.out)
    config = _config(args)
    claim({out: contour_settings(c, variant=args.variant, seed=args.seed,
                                 profile=profile_settings(args.profile),
                                 config=config.to_dict())}, args.overwrite)
    cost = method_cost(c, args.variant, 0, 0, args.profile)
    cost["episodes"] += _order_episodes(c, config)
    _say_cost(args, f"{c.name} {args.variant} search ({args.profile})", cost)
    sel = run_search(c, args.variant, args.out, profile=args.profile, seed=args.seed,
                     config=config, workers=args.workers, executor=args.executor,
                     ray_address=args.ray_address, quiet=args.json)
    print(json.dumps(sel) if args.json else
          f"pinch points {', '.join(map(_xy, sel['pinch_points']))}, fixed pins "
          f"{', '.join(map(_xy, sel['fixed_pins'])) or 'none'}: "
          f"{sel['best_symmetric_difference_mm2']} mm² ({sel['candidates_trained']} candidates, "
          f"{sel['combinations_evaluated']} combinations); cut with: mdrlt cut {args.contour} "
          f"--method {args.variant} --run {args.out}")
    return 0


def cmd_reproduce(args) -> int:
    from mdrlt.experiments import (finished_methods, reproduce, reproduce_cost,
                                   resolve_contours, run_settings)
    contours = resolve_contours(args.contours)
    methods = tuple(dict.fromkeys(("ntb", *args.methods)))
    for folder in args.reuse:
        finished_methods(folder)  # a reproduction folder, or a clear error
    cands = baseline_candidates(args.profile)
    config = _config(args)
    settings = {c.name: run_settings(c, args.trials, args.seed, args.profile, config)
                for c in contours}
    each = {(c.name, m): reproduce_cost(c, m, args.trials, cands, args.profile,
                                        settings[c.name], args.reuse)
            for c in contours for m in methods}
    orders = {c.name: _order_episodes(c, config) for c in contours}
    per_method = {m: sum((each[c.name, m] for c in contours), Counter()) for m in methods}
    per_contour = {c.name: sum((each[c.name, m] for m in methods),
                               Counter(episodes=orders[c.name])) for c in contours}
    order = sum(orders.values())
    cost = sum(per_method.values(), Counter(episodes=order))
    if args.dry_run:  # upper bounds, nothing run or written
        from mdrlt.contours import split_segments
        work = lambda p: {k: p[k] for k in ("episodes", "policies", "steps")}  # noqa: E731
        print(json.dumps(dict(contours=len(contours), profile=args.profile, trials=args.trials,
                              order_search_episodes=order, **work(cost),
                              methods={m: work(p) for m, p in per_method.items()},
                              per_contour={c.name: dict(segments=len(split_segments(c)),
                                                        **work(per_contour[c.name]))
                                           for c in contours})))
        return 0
    out = check_out_dir(args.out)
    for folder in args.reuse:
        if Path(folder).resolve() == out.resolve():
            raise MdrltError(f"--reuse {folder}: is the --out folder (rerunning resumes it)")
    check_reproduction(out, settings[contours[0].name], args.overwrite)
    _say_cost(args, f"reproduce: {len(contours)} contours x {len(methods)} methods", cost)
    summary = reproduce(contours, out, methods=methods, trials=args.trials, config=config,
                        seed=args.seed, profile=args.profile, workers=args.workers,
                        executor=args.executor, ray_address=args.ray_address, quiet=args.json,
                        overwrite=args.overwrite, reuse=args.reuse)
    if args.json:
        print(json.dumps(summary["overall"]))
        return 0
    print((out / "table1.md").read_text())
    for m, o in summary["overall"].items():
        print(f"{m:>7}: improvement over NTB {o['mean_improvement_over_ntb']:+.3f}, "
              f"spread {o['mean_spread_mm2']:.1f} mm², best on {o['best_on']}")
    results = [r for by in finished_methods(out, methods).values() for r in by.values()]
    for key, what in (("reused_from", "results"),
                      ("candidates_from", "results' trained candidates")):
        for folder, n in Counter(r[key] for r in results if key in r).items():
            print(f"reused {n} {what} from {folder}")
    for f in ("table1.csv", "table1.md", "fig8.png", "fig9.png", "summary.json"):
        print(f"wrote {out / f}")
    if args.video:
        from mdrlt.experiments import method_path, search_path
        from mdrlt.rundir import finished
        first, method = contours[0], summary["contours"][contours[0].name]["best"]
        method = (finished(method_path(out, first.name, method)) or {}).get("same_as", method)
        args.run = search_path(out, first.name, method)
        info = _render(first, method, out / f"{first.name}_{method}.mp4", None, args,
                       seed=args.seed)
        print(f"wrote {info['path']} (the best method on {first.name})")
    return 0


class _Parser(argparse.ArgumentParser):
    """argparse's errors on one line too (exit 2)."""

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {' '.join(message.split())} (see --help)\n")


def _overwrite(parser):
    parser.add_argument("--overwrite", action="store_true",
                        help="start over where --out holds a run of other settings")


def _contour(parser):
    parser.add_argument("contour", type=_path,
                        help="testbed name (A-N) or a .json / Berkeley .npz file")


def _choices_help(names) -> str:
    """'ntb: no gripper; sfp: ...' from the registry."""
    return "; ".join(f"{m}: {HELP[m]}" for m in names)


def build_parser() -> argparse.ArgumentParser:
    from mdrlt.config import SimConfig
    tools = typing.get_args(typing.get_type_hints(SimConfig)["tools"])
    p = _Parser(prog="mdrlt", description=__doc__.splitlines()[0].rstrip("."))
    from mdrlt import __version__
    p.add_argument("--version", action="version", version=f"mdrlt {__version__}")
    sub = p.add_subparsers(dest="command", required=True)

    con = sub.add_parser("contours", help="the contour testbed and contour files")
    csub = con.add_subparsers(dest="contours_command", required=True)
    ls = csub.add_parser("list", help="list the built-in testbed A-N")
    ls.add_argument("--json", action="store_true")
    ls.set_defaults(func=cmd_contours_list)
    show = csub.add_parser("show", help="segments, joint areas and cutting order of a contour")
    _contour(show)
    show.add_argument("--png", type=_path, help="also draw it to this PNG file")
    show.add_argument("--no-order", action="store_true",
                      help="skip the cutting-order search (it simulates every order)")
    show.add_argument("--json", action="store_true", help="print one JSON object")
    show.set_defaults(func=cmd_contours_show)

    cut = sub.add_parser("cut", help="cut a contour with a method over seeded trials")
    _contour(cut)
    cut.add_argument("--method", default=METHODS[0], choices=METHODS,
                     help=_choices_help(METHODS) + "; learned methods read a search run (--run)")
    cut.add_argument("--run", type=_path, help="search run directory (for learned methods)")
    cut.add_argument("--tools", default=SimConfig.tools, choices=tools,
                     help="kinematic: mocap tools (fast, default); arm: dVRK-like PSMs drive "
                          "the scissor and the gripper")
    _regrasp(cut)
    cut.add_argument("--trials", type=int, default=10,
                     help=f"varied trials (default 10, at most {MAX_TRIALS})")
    cut.add_argument("--seed", type=int, default=0)
    cut.add_argument("--candidates", type=int, default=DEFAULT_CANDIDATES,
                     help=f"pinch-point candidates sfp/stp choose from (default "
                          f"{DEFAULT_CANDIDATES})")
    cut.add_argument("--video", metavar="OUT.mp4", type=_path,
                     help="also render trial 0 to this MP4 (and its last frame as a PNG)")
    cut.add_argument("--json", action="store_true", help="print one JSON object, no progress")
    cut.set_defaults(func=cmd_cut)

    rn = sub.add_parser("render", help="an offscreen MP4 (and PNG) of one cutting episode")
    _contour(rn)
    rn.add_argument("--method", default=METHODS[0], choices=METHODS)
    rn.add_argument("--run", type=_path, help="search run directory (for learned methods)")
    rn.add_argument("--out", required=True, type=_path, help="the MP4 to write")
    rn.add_argument("--camera", default="top", choices=["top", "oblique", "both"])
    rn.add_argument("--fps", type=float, default=30.0)
    rn.add_argument("--size", default="640x480", help="WIDTHxHEIGHT per camera view")
    rn.add_argument("--seed", type=int, default=0)
    rn.add_argument("--tools", default=SimConfig.tools, choices=tools)
    rn.add_argument("--json", action="store_true")
    rn.set_defaults(func=cmd_render)

    tr = sub.add_parser("train", help="train one pinch point's TRPO (or PPO) tensioning policy")
    _contour(tr)
    tr.add_argument("--pinch", type=float, nargs=2, required=True, metavar=("X", "Y"),
                    help="pinch point in mm (sheet frame)")
    tr.add_argument("--segment", type=int, help="learn on this segment only (cutting order)")
    tr.add_argument("--profile", choices=list(PROFILES),
                    help="train like this search profile's policies (action model, TRPO "
                         "settings, residual's base offset search beside --out; e.g. "
                         f"{DEFAULT_PROFILE}, the searches' default); default: the seed's MDP "
                         "(5-way 1 mm moves) and settings")
    d = PROFILES["paper"]  # the seed's settings, TrainConfig's defaults
    tr.add_argument("--iterations", type=int,
                    help=f"default: the profile's, else the seed's {d.iterations}")
    tr.add_argument("--batch", type=int, help="environment steps per iteration (default: the "
                                              f"profile's, else the seed's {d.batch})")
    tr.add_argument("--step-size", type=float,
                    help=f"TRPO KL bound (default: the profile's, else the seed's {d.step_size})")
    tr.add_argument("--gamma", type=float, help="discount (default: the seed's 1)")
    tr.add_argument("--algorithm", choices=ALGORITHMS,
                    help="trpo (default, the seed's) or ppo (SB3's, a check at equal steps)")
    tr.add_argument("--reward", default=REWARDS[0], choices=REWARDS,
                    help="dense (default): minus each step's deviation area; final: the "
                         "seed's, minus the score on the last step (the same return)")
    tr.add_argument("--workers", type=int, help="environment processes (default: the cores)")
    tr.add_argument("--seed", type=int, default=0)
    tr.add_argument("--vary", action="store_true",
                    help="train on varied sheets (default: the nominal sheet, like the seed)")
    tr.add_argument("--out", required=True, type=_path, help="run directory (rerun to resume)")
    _overwrite(tr)
    tr.add_argument("--json", action="store_true")
    tr.set_defaults(func=cmd_train)

    se = sub.add_parser("search", help="search pinch points and train their policies")
    _contour(se)
    se.add_argument("--variant", default=LEARNED[-1], choices=LEARNED,
                    help=_choices_help(LEARNED) + f" (default {LEARNED[-1]})")
    se.add_argument("--profile", default=DEFAULT_PROFILE, choices=list(PROFILES),
                    help="quick: small, for trying and CI; ranked: candidates ranked "
                    "holding still, a policy trained for the best of each stroke; regrasp: "
                    "the same, its policy a residual pull around a searched offset; residual: "
                    "regrasp, and a later stroke may keep the pinch point before it; pins: "
                    "residual, and MDRLT-2 welds only the fixed pins that help a nominal NTB "
                    "cut (its setup phase's pin test); pins30: pins with 30 candidates for SFP, "
                    "STP and SDRLT, as Berkeley's; pull3: pins30, and SDRLT trains a pull for "
                    "its 3 best held-still candidates, keeping the one that cuts its selection "
                    "trials best; paths: pull3, and each SDRLT finalist first searches a pull "
                    "path that changes over its cut, its policy a residual pull around it; "
                    "refined: paths, and a multi-point search then refines its chosen "
                    "combination stroke by stroke with pull paths searched on the whole "
                    "contour; pathstart: refined, where an SDRLT finalist's untrained start "
                    "is its path (its policy must beat the path; refused, it cuts along the "
                    "path where that beats holding still); basestart: pathstart, where a "
                    "multi-point finalist's untrained start is its searched offset alike; "
                    "shared: pull3 with "
                    "candidates scored by the shared pinch-conditioned policy and finalists "
                    "fine-tuned from it; trained: one "
                    "policy per candidate; paper: the seed's settings (docs/learning.md; "
                    f"default {DEFAULT_PROFILE})")
    se.add_argument("--workers", type=int, help="parallel jobs (default: the cores)")
    se.add_argument("--executor", default="local", choices=["local", "ray"])
    se.add_argument("--ray-address", help="an existing Ray cluster (default: start one here)")
    se.add_argument("--seed", type=int, default=0)
    se.add_argument("--out", required=True, type=_path, help="run directory (rerun to resume)")
    _overwrite(se)
    se.add_argument("--json", action="store_true")
    _regrasp(se)
    se.set_defaults(func=cmd_search)

    rp = sub.add_parser("reproduce", help="the seed's evaluation: Table 1, Fig. 8, Fig. 9")
    rp.add_argument("--contours", nargs="+", default=["testbed"], type=_path,
                    help="`testbed`, a folder of .json/.npz files, or names/files")
    rp.add_argument("--methods", nargs="+", default=list(METHODS), choices=METHODS)
    _regrasp(rp)
    rp.add_argument("--trials", type=int, default=10)
    rp.add_argument("--seed", type=int, default=0)
    rp.add_argument("--profile", default=DEFAULT_PROFILE, choices=list(PROFILES))
    rp.add_argument("--workers", type=int,
                    help="processes (default: the cores); with several contours each runs "
                         "whole contours, the longest first, with the same results as one")
    rp.add_argument("--executor", default="local", choices=["local", "ray"])
    rp.add_argument("--ray-address", help="an existing Ray cluster (default: start one here)")
    rp.add_argument("--out", required=True, type=_path,
                    help="output directory (rerun to resume)")
    _overwrite(rp)
    rp.add_argument("--reuse", nargs="+", default=[], type=_path, metavar="DIR",
                    help="reproduction folders to copy results from instead of running them, "
                         "where their settings differ only in what the method ignores (SDRLT "
                         "and the baselines never regrasp: --regrasp-s); MDRLT-1/2 take their "
                         "trained candidates and run only the evaluation phase and trials")
    rp.add_argument("--video", action="store_true", help="also render the first contour's cut")
    rp.add_argument("--dry-run", action="store_true",
                    help="only print (JSON) what it would run at most: episodes, policies "
                         "trained, environment steps, per method and per contour (with its "
                         "segments); nothing is run or written")
    rp.add_argument("--json", action="store_true", help="print the overall numbers as JSON")
    rp.set_defaults(func=cmd_reproduce)
    return p


def _regrasp(p):
    from mdrlt.config import CutConfig
    p.add_argument("--regrasp-s", type=_seconds, metavar="S",
                   help="seconds the sheet hangs unheld (fixed pins apart) while the gripper "
                        "moves to the next stroke's pinch point, kinematic tools (default "
                        f"{CutConfig.regrasp_s:g}, our arm model's; 0: at once)")


def _seconds(text: str) -> float:
    v = float(text)
    if not 0.0 <= v <= 60.0:
        raise argparse.ArgumentTypeError(f"{text}: seconds from 0 to 60")
    return v


def _stdout_errors(e: UnicodeEncodeError):
    """What stdout cannot encode: a file name's undecodable bytes (argv's surrogate escapes)
    as they were, anything else as a \\u escape, so that printing never fails."""
    text = e.object[e.start:e.end]
    if all("\udc80" <= c <= "\udcff" for c in text):
        return bytes(ord(c) - 0xDC00 for c in text), e.end
    return text.encode("ascii", "backslashreplace").decode("ascii"), e.end


codecs.register_error("mdrlt.stdout", _stdout_errors)


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised like Ctrl-C so that the same clean-up runs."""


def _terminate(signum, frame):
    raise Terminated()


def main(argv=None) -> int:
    if not sys.warnoptions:  # stderr holds progress and errors; `python -W default` shows more
        warnings.simplefilter("ignore")
    if hasattr(sys.stdout, "reconfigure"):
        sys.stdout.reconfigure(errors="mdrlt.stdout")
    args = build_parser().parse_args(argv)
    previous = signal.signal(signal.SIGTERM, _terminate)
    try:
        check_ranges(args)
        return args.func(args)
    except MdrltError as e:
        print(f"mdrlt: error: {' '.join(str(e).split())}", file=sys.stderr)
        return 2
    except Terminated:
        print("mdrlt: terminated", file=sys.stderr)
        return 143
    except KeyboardInterrupt:
        print("mdrlt: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # the reader left (`| head`): no more output, no traceback
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 141
    finally:
        signal.signal(signal.SIGTERM, previous)


if __name__ == "__main__":
    sys.exit(main())
