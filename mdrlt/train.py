"""TRPO training (sb3-contrib; SB3 PPO as a check) of one pinch point's tensioning policy,
resumable.

A run directory holds `config.json`, `checkpoints/iter_NNNN.zip` (one per iteration),
`progress.csv` (iteration, timesteps, mean_return, mean_score_mm2, wall_s), TensorBoard logs in
`tb/`, and the final `policy.zip` (with `keep="best"`: the best checkpoint on the nominal
sheet, `checkpoints/iter_0000.zip` being the untrained start, scores in `nominal_scores.json`). Rerunning the same command resumes from the last readable
checkpoint; other settings are refused (`mdrlt.rundir.claim`; config.json is the record).

Resume is exact: every iteration starts from fresh episodes with random states seeded by
(seed, iteration) (torch, NumPy, Python, the envs), so an iteration depends only on the
checkpoint before it (the weights and the value optimizer's state) and a run interrupted at any
moment and resumed ends with the same policy, bit for bit, as one that was not. An episode still
running when an iteration's batch is full is cut off there (its last value bootstraps the rest).
"""

from __future__ import annotations

import csv
import hashlib
import json
import os
import shutil
import signal
import time
import zipfile
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import ClassVar

import numpy as np

from mdrlt.contours import Contour
from mdrlt.envs.pool import MIN_SCALE_MM2, TaskPool
from mdrlt.envs.suite import TensionTaskConfig
from mdrlt.errors import MdrltError
from mdrlt.registry import ALGORITHMS, MOST_LIKELY_ACTION
from mdrlt.rundir import claim, contour_settings, finished, record, write_json as _write_json


@dataclass(frozen=True)
class TrainConfig:
    """TRPO settings; the defaults are the seed's (20 iterations x 500 steps, KL 0.01, gamma 1)."""

    iterations: int = 20
    batch: int = 500  #: environment steps per iteration, over all workers
    step_size: float = 0.01  #: TRPO's KL bound (sb3-contrib `target_kl`)
    gamma: float = 1.0
    gae_lambda: float = 1.0  #: 1: advantages are Monte-Carlo returns minus the value baseline
    net_arch: tuple[int, ...] = (32, 32)  #: tanh MLP, like the Berkeley runs
    #: initial logit of "stay" over the four moves (discrete actions): 0 starts uniform, like
    #: the seed; b > 0 starts near holding still (p(stay) = e^b / (e^b + 4)), so that TRPO's
    #: small KL steps refine SFP instead of having to learn to stand still
    stay_bias: float = 0.0
    #: continuous actions: initial log standard deviation of the Gaussian policy (SB3: 0)
    log_std_init: float = 0.0
    #: continuous target offsets: start with the policy's mean exactly 0 (holding still;
    #: SB3's initial output layer gives offsets of a few tenths of a mm)
    still_start: bool = False
    #: continuous actions: state-dependent exploration (gSDE): the noise is a function of the
    #: observation, redrawn every `sde_sample_freq` steps (-1: once per batch), so that a
    #: sample holds a consistent offset instead of jittering step by step
    use_sde: bool = False
    sde_sample_freq: int = -1
    #: which weights `policy.zip` holds: "last" (the final iteration's) or "best": the
    #: checkpoint, from the starting weights (iteration 0) on, whose most likely action scores
    #: best on the task's nominal episode (one extra episode per iteration; selection on the
    #: training sheet, never on evaluation trials). A start that holds still is then never
    #: replaced by a policy that cuts worse on the nominal sheet.
    keep: str = "last"
    #: "trpo" (sb3-contrib, the seed's) or "ppo" (SB3, a check at equal environment steps:
    #: its defaults, 10 epochs of 5 minibatches per batch, learning rate 3e-4, clip 0.2;
    #: `step_size` is TRPO's only)
    algorithm: str = "trpo"
    n_envs: int = field(default_factory=lambda: max(1, min(2, os.cpu_count() or 1)))
    vec_env: str = "threads"  #: how several envs step: "threads" (one process) or "subproc"
    seed: int = 0
    #: recorded by run directories only where not this (`mdrlt.rundir.record`)
    LATER_FIELDS: ClassVar[dict[str, object]] = {"algorithm": "trpo"}


def _task_json(task: TensionTaskConfig) -> dict:
    return record(task)


_RUN_ONLY = ("n_envs", "vec_env")  # settings that do not change what is learned


def make_vec_env(contour: Contour | TaskPool, task: TensionTaskConfig | None, n_envs: int,
                 seed: int, vec_env: str = "threads"):
    """`n_envs` environments of `task` on `contour` (or of a `TaskPool`, task None); more than
    one step in threads of this process ("threads", `ThreadedVecEnv`), in subprocesses
    ("subproc") or one after the other ("dummy")."""
    from stable_baselines3.common.monitor import Monitor
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

    from mdrlt.envs.gym_env import PatternCuttingEnv
    from mdrlt.envs.threaded import ThreadedVecEnv
    kinds = dict(threads=ThreadedVecEnv, dummy=DummyVecEnv,
                 subproc=lambda fns: SubprocVecEnv(fns, start_method="fork"))
    if vec_env not in kinds:
        raise MdrltError(f"vec_env {vec_env!r}: choose from {', '.join(kinds)}")
    kw = {} if task is None else dict(vars(task))

    parent = os.getpid()

    def factory(i):
        def make():
            if os.getpid() != parent:  # a worker: the parent handles Ctrl-C and closes it
                for sig in (signal.SIGINT, signal.SIGTERM):
                    signal.signal(sig, signal.SIG_IGN)
            env = contour.make_env() if isinstance(contour, TaskPool) else \
                PatternCuttingEnv(contour, **kw)
            env = Monitor(env, info_keywords=("score_mm2",))
            env.reset(seed=seed + i)
            return env
        return make

    fns = [factory(i) for i in range(n_envs)]
    venv = kinds[vec_env](fns) if n_envs > 1 else DummyVecEnv(fns)
    venv.seed(seed)
    return venv


def readable(path: Path) -> bool:
    """Whether `path` is an intact SB3 model file (a zip with its parts, checksums right)."""
    try:
        with zipfile.ZipFile(path) as z:
            return {"data", "policy.pth"} <= set(z.namelist()) and z.testzip() is None
    except (OSError, zipfile.BadZipFile, EOFError):
        return False


def _latest_checkpoint(out: Path) -> tuple[int, Path | None]:
    """The last readable checkpoint (damaged ones are retrained and overwritten)."""
    cps = sorted((out / "checkpoints").glob("iter_*.zip"), reverse=True)
    good = next((p for p in cps if readable(p)), None)
    return (0, None) if good is None else (int(good.stem.split("_")[1]), good)


def train_policy(contour: Contour | TaskPool, task: TensionTaskConfig | None,
                 cfg: TrainConfig, out_dir, quiet: bool = False, overwrite: bool = False,
                 init_policy=None) -> dict:
    """Train (or resume training) one tensioning policy for `task` on `contour`, or one shared
    policy over a `TaskPool` (task None); returns a summary dict. `init_policy` (a policy
    file with the same spaces) gives the starting weights, for fine-tuning. `overwrite`
    empties a run directory of other settings first."""
    import torch
    from stable_baselines3.common.callbacks import BaseCallback
    from tqdm.auto import tqdm

    from mdrlt.lean_policy import LeanMlpPolicy

    out = Path(out_dir)
    train = {k: v for k, v in record(cfg).items() if k not in _RUN_ONLY}
    if init_policy is not None:
        init_policy = policy_file(init_policy)
        train["init_policy_sha256"] = sha256(init_policy)
    pooled = isinstance(contour, TaskPool)
    meta = (dict(contour.settings(), train=train) if pooled else
            contour_settings(contour, task=_task_json(task), train=train))
    task = contour.tasks[0][1] if pooled else task  # the MDP's shape (the pool's are alike)
    n_envs = max(1, cfg.n_envs)
    if cfg.batch % n_envs:
        raise MdrltError(f"--batch {cfg.batch} must be a multiple of the {n_envs} workers")
    if cfg.keep not in KEEP:
        raise MdrltError(f"keep {cfg.keep!r}: choose from {', '.join(KEEP)}")
    if cfg.algorithm not in ALGORITHMS:
        raise MdrltError(f"algorithm {cfg.algorithm!r}: choose from {', '.join(ALGORITHMS)}")
    if cfg.use_sde and task.discrete:
        raise MdrltError("use_sde needs continuous actions (discrete=False)")
    claim({out: meta}, overwrite, name="config.json")
    if readable(out / "policy.zip") and _latest_checkpoint(out)[0] >= cfg.iterations:
        return _summary(out, resumed_from=cfg.iterations)

    torch.set_num_threads(1)
    venv = make_vec_env(contour, task, n_envs, cfg.seed, cfg.vec_env)
    done, ckpt = _latest_checkpoint(out)
    algo = _algorithm_class(cfg.algorithm)
    bar = tqdm(total=cfg.iterations, initial=done,
               desc=f"{contour.name}: {cfg.algorithm.upper()}", unit="it", disable=quiet)
    try:
        if ckpt is not None:
            model = algo.load(ckpt, env=venv, tensorboard_log=str(out / "tb"))
        else:
            model = algo(LeanMlpPolicy, venv, n_steps=cfg.batch // n_envs, gamma=cfg.gamma,
                         gae_lambda=cfg.gae_lambda, seed=cfg.seed, use_sde=cfg.use_sde,
                         sde_sample_freq=cfg.sde_sample_freq,
                         policy_kwargs=dict(net_arch=list(cfg.net_arch),
                                            activation_fn=torch.nn.Tanh,
                                            **({} if task.discrete else
                                               dict(log_std_init=cfg.log_std_init))),
                         tensorboard_log=str(out / "tb"), device="cpu", verbose=0,
                         **_algorithm_settings(cfg))
            _bias_stay(model, task, cfg.stay_bias)
            if cfg.still_start and not task.discrete:
                with torch.no_grad():
                    model.policy.action_net.weight.zero_()
                    model.policy.action_net.bias.zero_()
            if init_policy is not None:
                model.policy.load_state_dict(load_policy(init_policy).policy.state_dict())
            if cfg.keep == "best":  # the start is a candidate too
                _save_checkpoint(model, out, 0)
        scorer = _NominalScorer(contour, task, out) if cfg.keep == "best" else None

        class Episodes(BaseCallback):
            def _on_step(self) -> bool:
                for info in self.locals["infos"]:
                    if "episode" in info:
                        rows.append((info["episode"]["r"], info.get("score_mm2", np.nan)))
                return True

        for it in range(done + 1, cfg.iterations + 1):
            rows: list = []
            t0 = time.perf_counter()
            _start_iteration(model, cfg.seed, it)
            model.learn(total_timesteps=cfg.batch, reset_num_timesteps=False,
                        callback=Episodes(), tb_log_name=cfg.algorithm, progress_bar=False)
            ret = float(np.mean([r for r, _ in rows])) if rows else float("nan")
            score = float(np.nanmean([s for _, s in rows])) if rows else float("nan")
            row = dict(iteration=it, timesteps=int(model.num_timesteps),
                       mean_return=round(ret, 4), mean_score_mm2=round(score, 4),
                       episodes=len(rows), entropy=round(_entropy(model), 4))
            if scorer is not None:
                row["nominal_score_mm2"] = round(scorer.score(it, model), 4)
            _append_progress(out, dict(row, wall_s=round(time.perf_counter() - t0, 3)))
            _save_checkpoint(model, out, it)
            bar.update()
            bar.set_postfix(score_mm2=f"{score:.1f}")
        tmp = out / ".policy.tmp.zip"
        if scorer is not None:
            shutil.copyfile(out / "checkpoints" / f"iter_{scorer.best():04d}.zip", tmp)
        else:
            model.save(tmp)
        os.replace(tmp, out / "policy.zip")
    finally:
        bar.close()
        venv.close()
    return _summary(out, resumed_from=done)


KEEP = ("last", "best")


def _algorithm_settings(cfg: TrainConfig) -> dict:
    """The algorithm's own settings (one batch of `cfg.batch` steps per iteration)."""
    if cfg.algorithm == "ppo":  # SB3's defaults: 10 epochs; 5 minibatches per batch
        return dict(batch_size=max(1, cfg.batch // 5), n_epochs=10)
    return dict(batch_size=cfg.batch, target_kl=cfg.step_size)


def _algorithm_class(name: str):
    if name == "ppo":
        from stable_baselines3 import PPO
        return PPO
    from sb3_contrib import TRPO
    return TRPO


def _save_checkpoint(model, out: Path, it: int):
    tmp = out / "checkpoints" / f".iter_{it:04d}.tmp.zip"
    tmp.parent.mkdir(exist_ok=True)
    model.save(tmp)
    os.replace(tmp, out / "checkpoints" / f"iter_{it:04d}.zip")


class _NominalScorer:
    """`keep="best"`: the most likely action's score on the training task's nominal episode
    per iteration, in mm² (a pool's: the mean over its tasks of each task's score in percent
    of holding still, as its rewards are scaled, so that large tasks do not choose for the
    small ones), kept in `nominal_scores.json` so that a resumed run chooses among all its
    checkpoints."""

    def __init__(self, contour, task, out: Path):
        pooled = isinstance(contour, TaskPool)
        tasks = contour.tasks if pooled else ((contour, task),)
        self.env = TaskPool(tuple((c, replace(t, config=t.config.nominal()))
                                  for c, t in tasks), scale_rewards=False).make_env()
        self.scale = [100.0 / max(self.env.hold_still_score(i), MIN_SCALE_MM2) if pooled
                      else 1.0 for i in range(len(tasks))]
        self.path = out / "nominal_scores.json"
        self.scores = {int(k): v for k, v in (finished(self.path) or {}).items()}
        for cp in sorted((out / "checkpoints").glob("iter_*.zip")):  # resumed: any unscored
            if int(cp.stem.split("_")[1]) not in self.scores and readable(cp):
                self.score(int(cp.stem.split("_")[1]), load_policy(cp))

    def score(self, it: int, model) -> float:
        """Iteration `it`'s score (computed with `model`, its weights, unless recorded)."""
        if it not in self.scores:
            act = lambda obs: model.predict(obs, deterministic=True)[0]  # noqa: E731
            self.scores[it] = float(np.mean([self.env.score(i, act) * k
                                             for i, k in enumerate(self.scale)]))
            _write_json(self.path, {str(k): v for k, v in sorted(self.scores.items())})
        return self.scores[it]

    def best(self) -> int:
        """The best iteration (the earliest on ties)."""
        return min(sorted(self.scores), key=lambda k: self.scores[k])


def _start_iteration(model, seed: int, it: int):
    """Seed every random state from (seed, iteration) and start fresh episodes, so that the
    iteration depends only on the weights it starts from (exact resume)."""
    it_seed = int(np.random.SeedSequence([seed, it]).generate_state(1)[0] % 2 ** 31)
    model.set_random_seed(it_seed)  # Python, NumPy, torch, the action space, the envs' seeds
    model._last_obs = model.env.reset()  # noqa: SLF001 (SB3 starts learn() from these)
    model._last_episode_starts = np.ones((model.env.num_envs,), dtype=bool)  # noqa: SLF001


def _entropy(model) -> float:
    """Mean entropy (nats) of the policy's action distribution over the last batch's states."""
    import torch
    obs = model.rollout_buffer.observations.reshape(-1, *model.observation_space.shape)
    with torch.no_grad():
        dist = model.policy.get_distribution(torch.as_tensor(obs, dtype=torch.float32))
        return float(dist.entropy().mean())


def _bias_stay(model, task: TensionTaskConfig, bias: float):
    """Start the categorical policy with logit `bias` on "stay" (action 0)."""
    if bias and task.discrete and task.stay:
        import torch
        with torch.no_grad():
            model.policy.action_net.bias[0] += bias


def _append_progress(out: Path, row: dict):
    path = out / "progress.csv"
    rows = read_progress(out)
    rows = [r for r in rows if int(r["iteration"]) < row["iteration"]] + [row]
    tmp = out / ".progress.tmp.csv"
    with open(tmp, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(row))
        w.writeheader()
        w.writerows(rows)
    os.replace(tmp, path)


def read_progress(out) -> list[dict]:
    path = Path(out) / "progress.csv"
    if not path.exists():
        return []
    with open(path) as f:
        return list(csv.DictReader(f))


def _summary(out: Path, resumed_from: int) -> dict:
    rows = read_progress(out)
    scores = [float(r["mean_score_mm2"]) for r in rows]
    scores = [s for s in scores if np.isfinite(s)]  # an iteration may finish no episode
    return dict(out=str(out), policy=str(out / "policy.zip"), iterations=len(rows),
                resumed_from_iteration=resumed_from,
                first_mean_score_mm2=scores[0] if scores else None,
                last_mean_score_mm2=scores[-1] if scores else None,
                wall_s=round(sum(float(r["wall_s"]) for r in rows), 2))


def policy_file(path) -> Path:
    """The policy file at `path` (a file, or a run directory's policy.zip); a clear error if
    there is none."""
    p = Path(path)
    if p.is_dir():
        p = p / "policy.zip"
    if not p.is_file():
        raise MdrltError(f"{p}: no such policy file")
    return p


def sha256(path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def load_policy(path):
    """A saved TRPO (or PPO) policy; a clear error if the file is missing or unreadable."""
    p = policy_file(path)
    try:
        return _algorithm_class(_saved_algorithm(p)).load(p, device="cpu")
    except Exception as e:  # noqa: BLE001 (zip, pickle, torch errors all mean "unreadable")
        raise MdrltError(f"{p}: not a readable policy file ({type(e).__name__})") from None


def _saved_algorithm(path: Path) -> str:
    """Which algorithm saved an SB3 model file: PPO's saved attributes hold its clip range."""
    with zipfile.ZipFile(path) as z:
        return "ppo" if "clip_range" in json.loads(z.read("data")) else "trpo"


def evaluate_policy(policy, contour: Contour, task: TensionTaskConfig, trials: int, seed: int,
                    deterministic: bool = MOST_LIKELY_ACTION) -> list:
    """Cut the contour `trials` times with the policy; trial t replays the baselines' trial t
    (same sheet variation and scissor noise). Returns `EpisodeResult`s. Actions are the most
    likely ones by default (`registry.MOST_LIKELY_ACTION`); sampled ones are seeded per trial."""
    import torch

    from mdrlt.envs.gym_env import PatternCuttingEnv
    env = PatternCuttingEnv(contour, **vars(task))
    out = []
    for t in range(trials):
        torch.manual_seed(int(np.random.SeedSequence([seed, t]).generate_state(1)[0]))
        obs, _ = env.reset(options={"variation": (seed, t)})
        done = False
        while not done:
            action, _ = policy.predict(obs, deterministic=deterministic)
            obs, _, done, _, _ = env.step(action)
        out.append(env.episode.result())
    return out
