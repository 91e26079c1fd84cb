"""Why learned tension loses to holding still, and what fixes it: an ablation over training
settings, each row on the same shapes, at SFP's pinch point, against SFP on the same trials.

Per shape: the cutting order (NTB search) and SFP's pinch point (best of `--candidates`,
nominal sheet), SFP cut over `--trials` varied trials. Per row and training seed: one policy
trained there (whole contour), evaluated on the same trials with sampled actions and with the
most likely action. Rows are named settings (ROWS below); one JSON line per (row, shape, seed)
is appended to `--out` (resumable; policies are kept under `--runs`), then a summary per row:
mean policy / SFP ratio, shapes where the policy beats SFP, final policy entropy.

Usage: python scripts/ablate_learning.py --rows seed stay2 --contours A H anchors/pts_3 \\
           [--seeds 0 1 2] [--trials 10] [--out docs/learning.jsonl]
"""

from __future__ import annotations

import argparse
import json
from dataclasses import replace
from pathlib import Path

import numpy as np
from shapes import JsonLines, cli, contour_paths, sfp_plan

from mdrlt.config import Config
from mdrlt.contours import load_contour
from mdrlt.episode import Episode
from mdrlt.envs.suite import TensionTaskConfig
from mdrlt.methods import evaluate
from mdrlt.policies import hold_still
from mdrlt.registry import PROFILES
from mdrlt.search.jobs import (CandidateJob, HoldBase, base_offset, beats_start,
                              candidate_score, selection_scores)
from mdrlt.sim.simulator import CuttingSim
from mdrlt.train import TrainConfig, evaluate_policy, load_policy, read_progress, train_policy

#: the default profile's ("ranked") training and action model (target offsets within 8 mm)
RANKED = {f: getattr(PROFILES["ranked"].train_config(), f) for f in (
    "iterations", "batch", "step_size", "log_std_init", "use_sde", "sde_sample_freq", "keep",
    "still_start")}
TARGET8 = PROFILES["ranked"].action_model()
#: row name -> (TrainConfig changes, TensionTaskConfig changes, train on varied sheets)
ROWS = {
    "seed": ({}, {}, False),  # the seed's settings: 20 x 500 steps, KL 0.01, 1 mm moves
    "kl0.05": (dict(step_size=0.05), {}, False),
    "stay2": (dict(stay_bias=2.0), {}, False),
    "stay4": (dict(stay_bias=4.0), {}, False),
    "move0.25": ({}, dict(move_mm=0.25), False),
    "stay2_move0.5": (dict(stay_bias=2.0), dict(move_mm=0.5), False),
    "stay2_kl0.05": (dict(stay_bias=2.0, step_size=0.05), {}, False),
    "stay2_varied": (dict(stay_bias=2.0), {}, True),
    # continuous target offsets (+-8 mm) from a hold-still mean, std ~1.8 mm
    "target8": (dict(log_std_init=-1.5), dict(discrete=False, offset_mm=8.0), False),
    "target8_kl0.05": (dict(log_std_init=-1.5, step_size=0.05),
                       dict(discrete=False, offset_mm=8.0), False),
    "target8_std0.08": (dict(log_std_init=-2.5), dict(discrete=False, offset_mm=8.0), False),
    "target8_varied": (dict(log_std_init=-1.5), dict(discrete=False, offset_mm=8.0), True),
    # target8, keeping the checkpoint (iteration 0 = holding still) that cuts the nominal
    # sheet best; its last checkpoint is target8's policy (the same training)
    "target8_best": (dict(log_std_init=-1.5, keep="best"), dict(discrete=False, offset_mm=8.0),
                     False),
    # state-dependent exploration (gSDE): noise redrawn every 25 steps (a held, state-shaped
    # offset rather than step-by-step jitter)
    "target8_sde": (dict(log_std_init=-3.0, use_sde=True, sde_sample_freq=25, keep="best"),
                    dict(discrete=False, offset_mm=8.0), False),
    # the default profile's training ("ranked"): target8_sde from an exactly-still mean,
    # 10 x 500 steps
    "ranked": (RANKED, TARGET8, False),
    # the default profile's training with one change each
    "ranked_varied": (RANKED, TARGET8, True),
    "ranked_kl0.03": ({**RANKED, "step_size": 0.03}, TARGET8, False),
    "ranked_std2": ({**RANKED, "log_std_init": -2.0}, TARGET8, False),
    # checks on the algorithm, the budget and the reward (issue 12's candidates 4 and 8)
    "ranked_ppo": ({**RANKED, "algorithm": "ppo"}, TARGET8, False),  # SB3 PPO, equal steps
    "ranked_budget20": ({**RANKED, "iterations": 20}, TARGET8, False),  # 10,000 steps
    "ranked_final": (RANKED, {**TARGET8, "reward": "final"}, False),  # the seed's reward
}
#: rows whose policy learns a residual pull around the constant offset (of this grid, mm) that
#: cuts the nominal sheet best (`search.jobs.best_base_offset`; the "residual" profile's)
BASED = {"ranked_residual": PROFILES["residual"].base_offsets()}
ROWS["ranked_residual"] = (RANKED, TARGET8, False)
#: rows whose policy is kept only where it beats holding still on the mean of this many
#: varied selection trials (the search's finalist rule, `SearchProfile.selection_trials`)
GATED = {row: PROFILES["ranked"].selection_trials for row in ROWS if row.startswith("ranked")}


def shape_setup(path: str, cfg: Config, args):
    c = load_contour(path)
    sim = CuttingSim(cfg.nominal())
    plan = sfp_plan(c, cfg, args.candidates, args.seed, sim)
    sfp = evaluate(c, plan, hold_still, cfg, args.trials, args.seed, sim)
    return c, plan, [r.symmetric_difference_mm2 for r in sfp]


def run_row(row: str, seed: int, c, plan, sfp: list[float], cfg: Config, args) -> dict:
    train_kw, task_kw, varied = ROWS[row]
    task = TensionTaskConfig(pinch_mm=plan.pinch_for(0), order=plan.order, reverse=plan.reverse,
                             config=cfg if varied else cfg.nominal(), **task_kw)
    tcfg = replace(TrainConfig(seed=seed), **train_kw)
    if args.iterations:
        tcfg = replace(tcfg, iterations=args.iterations)
    out = args.runs / row / c.name / f"seed{seed}"
    base = {}
    if row in BASED:  # searched on the nominal sheet, kept beside the run (resumable)
        job = CandidateJob(c, task, tcfg, str(out), args.seed, 0, base_grid=BASED[row])
        task = replace(task, base_offset_mm=base_offset(job, out))
        steps = len(np.vstack(Episode(c, plan, cfg.nominal()).strokes)) / task.points_per_action
        base = dict(base_offset_mm=list(task.base_offset_mm),
                    base_search_env_steps=int(round(steps * (len(BASED[row]) - 1))))
    train_policy(c, task, tcfg, out, quiet=True)
    ev_task = replace(task, config=cfg)
    gate = {}
    if row in GATED:  # the search's finalist rule; selection trials: never evaluation trials
        job, policy = CandidateJob(c, task, None, str(out), args.seed, 0), load_policy(out)
        nominal = {k: dict(zip(("score_mm2", "unstable"),
                               candidate_score(job, pol, cfg.nominal(), 0)))
                   for k, pol in (("trained", policy), ("still", None))}
        sel = selection_scores(job, policy, None, cfg, GATED[row])
        gate = dict(selection_mm2=sel["selection_mm2"],
                    hold_selection_mm2=sel["untrained_selection_mm2"],
                    selection_trials_mm2=sel["selection_trials_mm2"],
                    hold_selection_trials_mm2=sel["untrained_selection_trials_mm2"],
                    kept=beats_start({**nominal["trained"], **sel}, nominal["still"]))
    modes = [("most_likely", out, True)] + ([] if args.most_likely_only else
                                            [("sampled", out, False)])
    if tcfg.keep == "best":  # the last checkpoint too (the same training's "last" policy)
        modes.append(("last_most_likely", out / "checkpoints" / f"iter_{tcfg.iterations:04d}.zip",
                      True))
    scores = {}
    for mode, path, det in modes:
        if mode == "most_likely" and gate and not gate["kept"]:
            scores[mode] = sfp  # the gate kept holding still: SFP's own trials
            continue
        res = evaluate_policy(load_policy(path), c, ev_task, args.trials, args.seed,
                              deterministic=det)
        scores[mode] = [r.symmetric_difference_mm2 for r in res]
    if base:  # the searched offset alone, held as the untrained policy holds it
        res = evaluate_policy(HoldBase(), c, ev_task, args.trials, args.seed)
        scores["base_only"] = [r.symmetric_difference_mm2 for r in res]
    prog = read_progress(out)
    return dict(shape=f"{row}/{c.name}/{seed}", row=row, contour=c.name, closed=c.closed,
                seed=seed, sfp_mm2=round(float(np.mean(sfp)), 3),
                sfp_std=round(float(np.std(sfp)), 3),
                **{f"{m}_mm2": round(float(np.mean(v)), 3) for m, v in scores.items()},
                **{f"{m}_std": round(float(np.std(v)), 3) for m, v in scores.items()},
                **gate, **base, entropy=[float(r["entropy"]) for r in prog if "entropy" in r],
                nominal_mm2=[float(r["nominal_score_mm2"]) for r in prog
                             if r.get("nominal_score_mm2")],
                train_wall_s=round(sum(float(r["wall_s"]) for r in prog), 1))


def summarize(rows: list[dict]) -> dict:
    out = {}
    for name in dict.fromkeys(r["row"] for r in rows):
        rs = [r for r in rows if r["row"] == name]
        s = {}
        for mode in ("sampled", "most_likely", "last_most_likely", "base_only"):
            if any(f"{mode}_mm2" not in r for r in rs):
                continue
            ratio = [r[f"{mode}_mm2"] / r["sfp_mm2"] for r in rs]
            per_shape = {}
            for r in rs:
                per_shape.setdefault(r["contour"], []).append(r[f"{mode}_mm2"] / r["sfp_mm2"])
            s[mode] = dict(mean_ratio_to_sfp=round(float(np.mean(ratio)), 3),
                           policies_better=int(sum(x < 1 for x in ratio)), policies=len(ratio),
                           shapes_better=int(sum(np.mean(v) < 1 for v in per_shape.values())),
                           shapes=len(per_shape))
        s["final_entropy"] = round(float(np.mean([r["entropy"][-1] for r in rs if r["entropy"]])), 3)
        s["train_wall_s_median"] = float(np.median([r["train_wall_s"] for r in rs]))
        out[name] = s
    return out


def markdown(rows: list[dict]) -> str:
    """Per-row table: policy / SFP ratios (most likely and sampled), per shape and overall; a
    gated row's refusals, a keep-best row's last checkpoint, the median training time."""
    shapes = list(dict.fromkeys(r["contour"] for r in rows))
    head = ("| row | " + " | ".join(shapes) + " | mean ratio (most likely) | policies better | "
            "mean ratio (sampled) | gate refused | last checkpoint | training (s, median) | "
            "final entropy |")
    lines = [head, "|" + " --- |" * (len(shapes) + 8)]
    summ = summarize(rows)
    for name, s in summ.items():
        cells = []
        for c in shapes:
            rs = [r for r in rows if r["row"] == name and r["contour"] == c]
            cells.append(" / ".join(f"{r['most_likely_mm2'] / r['sfp_mm2']:.2f}" for r in rs) or "–")
        none = dict(mean_ratio_to_sfp="–")
        ml, sm, last = s["most_likely"], s.get("sampled", none), s.get("last_most_likely", none)
        kept = [r["kept"] for r in rows if r["row"] == name and "kept" in r]
        lines.append(f"| {name} | " + " | ".join(cells) + f" | {ml['mean_ratio_to_sfp']} | "
                     f"{ml['policies_better']}/{ml['policies']} | {sm['mean_ratio_to_sfp']} | "
                     f"{kept.count(False) if kept else '–'} | {last['mean_ratio_to_sfp']} | "
                     f"{s['train_wall_s_median']:.0f} | {s['final_entropy']} |")
    return "\n".join(lines)


def per_shape(rows: list[dict], row: str, mode: str = "most_likely") -> str:
    """One row's table, shape by shape: SFP (mean ± trial std), the policies' mean over seeds,
    the ratio, each seed's ratio; then how many shapes are better and which are worse by more
    than SFP's trial spread."""
    rows = [r for r in rows if r["row"] == row]
    shapes = list(dict.fromkeys(r["contour"] for r in rows))
    lines = ["| shape | closed | SFP mm² (± std) | policy, most likely (mean over seeds) | ratio | "
             "per seed |", "| --- | --- | --- | --- | --- | --- |"]
    better, worse, ratios = 0, [], []
    for c in shapes:
        rs = sorted((r for r in rows if r["contour"] == c), key=lambda r: r["seed"])
        sfp, std = rs[0]["sfp_mm2"], rs[0]["sfp_std"]
        ml = float(np.mean([r[f"{mode}_mm2"] for r in rs]))
        ratios.append(ml / sfp)
        better += ml < sfp
        if ml - sfp > std:
            worse.append(c)
        lines.append(f"| {c} | {'yes' if rs[0]['closed'] else 'no'} | {sfp:.1f} ± {std:.1f} | "
                     f"{ml:.1f} | {ml / sfp:.3f} | "
                     + " / ".join(f"{r[f'{mode}_mm2'] / sfp:.2f}" for r in rs) + " |")
    pol = sum(r[f"{mode}_mm2"] < r["sfp_mm2"] for r in rows)
    lines += ["", f"Better than holding still on {better} of {len(shapes)} shapes ({pol} of "
              f"{len(rows)} policies), mean ratio {np.mean(ratios):.3f}; worse by more than "
              f"SFP's trial spread on {len(worse)}: {', '.join(worse) or 'none'}."]
    return "\n".join(lines)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rows", nargs="+", choices=list(ROWS),
                    help="default: seed stay2 (with --markdown: every row in the files)")
    ap.add_argument("--contours", nargs="+", default=["A", "H", "anchors/pts_3", "anchors/pts_17"],
                    help="testbed names, files, or anchors/NAME")
    ap.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    ap.add_argument("--candidates", type=int, default=10)
    ap.add_argument("--trials", type=int, default=10)
    ap.add_argument("--seed", type=int, default=0, help="evaluation trials' seed")
    ap.add_argument("--iterations", type=int, default=None, help="override (smoke tests)")
    ap.add_argument("--markdown", nargs="+", type=Path, default=None,
                    help="only print the markdown table of these JSON-lines files")
    ap.add_argument("--per-shape", metavar="ROW",
                    help="with --markdown: ROW's table shape by shape (seeds averaged)")
    ap.add_argument("--mode", default="most_likely",
                    choices=["most_likely", "sampled", "last_most_likely", "base_only"],
                    help="with --per-shape: which evaluation (last_most_likely: the last "
                         "checkpoint of a keep-best row; base_only: a residual row's searched "
                         "offset held without its policy)")
    ap.add_argument("--anchors-only", action="store_true",
                    help="with --markdown: only the Berkeley anchor shapes (pts_*)")
    ap.add_argument("--most-likely-only", action="store_true",
                    help="skip the evaluation with sampled actions")
    ap.add_argument("--out", type=Path, default=Path("runs/ablation/rows.jsonl"))
    ap.add_argument("--runs", type=Path, default=Path("runs/ablation"))
    args = ap.parse_args()
    if args.markdown:
        rows = [json.loads(line)["row"] for p in args.markdown for line in p.read_text().splitlines()]
        rows = [r for r in rows if not args.anchors_only or r["contour"].startswith("pts_")]
        print(per_shape(rows, args.per_shape, args.mode) if args.per_shape else
              markdown([r for r in rows if not args.rows or r["row"] in args.rows]))
        return
    cfg = Config()
    settings = dict(config=cfg.to_dict(), candidates=args.candidates, trials=args.trials,
                    seed=args.seed, iterations=args.iterations)
    store = JsonLines(args.out, settings)
    rows = []
    for path in contour_paths(args.contours):
        setup = None
        for row in args.rows or ["seed", "stay2"]:
            for seed in args.seeds:
                key = f"{row}/{Path(path).stem}/{seed}"
                rec = store.done.get(key)
                if rec is None:
                    setup = setup or shape_setup(path, cfg, args)
                    rec = run_row(row, seed, *setup, cfg, args)
                    store.add(rec)
                rows.append(rec)
                print(json.dumps({k: v for k, v in rec.items() if k != "entropy"}), flush=True)
    print(json.dumps(dict(settings=settings, summary=summarize(rows))))


if __name__ == "__main__":
    cli(main)
