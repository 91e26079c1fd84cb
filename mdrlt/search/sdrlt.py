"""SDRLT (Berkeley, ICRA 2017): one TRPO policy per sampled pinch point, keep the best.

Run directory: `manifest.json` (settings, seeds, versions, git commit, the cutting plan, the
candidates), `candidates/NN/` (a training run each, plus `result.json` once scored) and
`selection.json` (the best candidate). Rerunning the same command skips scored candidates.
"""

from __future__ import annotations

import json
import subprocess
from dataclasses import asdict, replace
from pathlib import Path

import numpy as np
from tqdm.auto import tqdm

from mdrlt.config import Config, TrialVariation
from mdrlt.contours import Contour
from mdrlt.envs.suite import TensionTaskConfig
from mdrlt.errors import MdrltError
from mdrlt.methods import MethodRun, choose_order
from mdrlt.policies import sample_pinch_candidates
from mdrlt.sim.simulator import CuttingSim
from mdrlt.train import TrainConfig, _write_json, evaluate_policy, load_policy, train_policy

#: search sizes: `paper` is the seed's (Berkeley: 30 candidates; TRPO 20 x 500)
PROFILES = {
    "quick": dict(candidates=3, iterations=3, batch=200),
    "paper": dict(candidates=30, iterations=20, batch=500),
}


def versions() -> dict:
    import mujoco
    import sb3_contrib
    import stable_baselines3
    import torch

    import mdrlt
    try:
        commit = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True,
                                cwd=Path(__file__).parent, timeout=5).stdout.strip() or None
    except (OSError, subprocess.SubprocessError):
        commit = None
    return dict(mdrlt=mdrlt.__version__, mujoco=mujoco.__version__, torch=torch.__version__,
                stable_baselines3=stable_baselines3.__version__,
                sb3_contrib=sb3_contrib.__version__, git_commit=commit)


def _nominal(config: Config) -> Config:
    return replace(config, variation=TrialVariation.none())


def run_sdrlt(contour: Contour, out_dir, profile: str = "quick", seed: int = 0,
              config: Config | None = None, n_envs: int | None = None,
              quiet: bool = False) -> dict:
    """Search a pinch point for contour by SDRLT; resumable. Returns the selection."""
    if profile not in PROFILES:
        raise MdrltError(f"unknown profile {profile!r}; choose from {', '.join(PROFILES)}")
    config = config or Config()
    prof = PROFILES[profile]
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    manifest_path = out / "manifest.json"
    plan, _ = choose_order(contour, config, quiet=quiet)
    mesh = CuttingSim(_nominal(config)).mesh
    cands = sample_pinch_candidates(contour, mesh, prof["candidates"],
                                    np.random.default_rng(seed))
    train_kw = dict(iterations=prof["iterations"], batch=prof["batch"], seed=seed)
    if n_envs:
        train_kw["n_envs"] = n_envs
    train = TrainConfig(**train_kw)
    manifest = dict(variant="sdrlt", contour=contour.name,
                    contour_points=np.round(contour.points, 6).tolist(), closed=contour.closed,
                    profile=profile, seed=seed, config=config.to_dict(),
                    train={k: v for k, v in asdict(train).items() if k != "n_envs"},
                    order=list(plan.order), reversed=plan.reverse,
                    candidates=[list(p) for p in cands], versions=versions())
    if manifest_path.exists():
        old = json.loads(manifest_path.read_text())
        keys = ("contour_points", "profile", "seed", "config", "train", "candidates")
        if any(old.get(k) != json.loads(json.dumps(manifest[k])) for k in keys):
            raise MdrltError(f"{out}: holds a search with other settings; use another --out")
    else:
        _write_json(manifest_path, manifest)

    results, resumed = [], 0
    for i, p in enumerate(tqdm(cands, desc=f"{contour.name}: SDRLT candidates", disable=quiet)):
        cdir = out / "candidates" / f"{i:02d}"
        done = cdir / "result.json"
        if done.exists():
            results.append(json.loads(done.read_text()))
            resumed += 1
            continue
        task = candidate_task(p, plan.order, plan.reverse, config)
        summary = train_policy(contour, task, train, cdir, quiet=True)
        nominal = replace(task, config=_nominal(config))
        score = evaluate_policy(load_policy(cdir), contour, nominal, 1, seed)[0]
        res = dict(index=i, pinch_mm=list(p), symmetric_difference_mm2=score.symmetric_difference_mm2,
                   unstable=score.unstable, training=summary)
        _write_json(done, res)
        results.append(res)
    ok = [r for r in results if not r["unstable"]] or results
    best = min(ok, key=lambda r: r["symmetric_difference_mm2"])
    selection = dict(variant="sdrlt", contour=contour.name, pinch_mm=best["pinch_mm"],
                     candidate=best["index"], policy=f"candidates/{best['index']:02d}/policy.zip",
                     order=list(plan.order), reversed=plan.reverse,
                     best_symmetric_difference_mm2=round(best["symmetric_difference_mm2"], 3),
                     candidates_trained=len(results), resumed_candidates=resumed)
    _write_json(out / "selection.json", selection)
    return selection


def candidate_task(pinch, order, reverse, config: Config) -> TensionTaskConfig:
    """The whole-contour tensioning task of one SDRLT candidate."""
    return TensionTaskConfig(pinch_mm=(float(pinch[0]), float(pinch[1])), order=tuple(order),
                             reverse=bool(reverse), config=config)


def cut_with_run(contour: Contour, run_dir, trials: int, seed: int,
                 config: Config | None = None) -> MethodRun:
    """Evaluate a finished SDRLT run's selected policy over seeded trials."""
    from mdrlt.episode import CutPlan
    run = Path(run_dir)
    sel_path = run / "selection.json"
    if not sel_path.is_file():
        raise MdrltError(f"{run}: no selection.json; run `mdrlt search` into it first")
    try:
        sel = json.loads(sel_path.read_text())
        pinch, order, rev = sel["pinch_mm"], tuple(sel["order"]), bool(sel["reversed"])
    except (ValueError, KeyError, TypeError):
        raise MdrltError(f"{sel_path}: not a valid selection file") from None
    if sel.get("contour") != contour.name:
        raise MdrltError(f"{run}: was searched for contour {sel.get('contour')!r}, "
                         f"not {contour.name!r}")
    config = config or Config()
    policy = load_policy(run / sel["policy"])
    results = evaluate_policy(policy, contour, candidate_task(pinch, order, rev, config),
                              trials, seed)
    return MethodRun(contour, "sdrlt", seed, CutPlan(order, rev).with_pinch(pinch), results)
