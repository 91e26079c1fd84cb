"""The searches' units of work, picklable for process pools and Ray: train and score one
candidate pinch point; cut a contour with one learned policy per stroke."""

from __future__ import annotations

from dataclasses import asdict, dataclass, replace
from pathlib import Path

import numpy as np

from mdrlt.branching import Snapshot, restore, snapshot
from mdrlt.config import Config
from mdrlt.contours import Contour
from mdrlt.envs.suite import TensionTask, TensionTaskConfig, cut_before_segment, \
    flatten_observation, task_plan
from mdrlt.episode import Episode, EpisodeResult
from mdrlt.registry import (MOST_LIKELY_ACTION, SELECTION_TRIAL0, PathSearch, check_base_search,
                            ranking_score)
from mdrlt.rundir import finished, write_json
from mdrlt.train import TrainConfig, load_policy, readable, train_policy


def nominal(config: Config) -> Config:
    return config.nominal()


@dataclass(frozen=True)
class CandidateJob:
    """One candidate pinch point: train its policy (`train`; from `init_policy`'s weights if
    given, else from scratch) or, with `train` None, score `init_policy` as it is (None:
    holding still, where every policy trained from scratch starts). With `selection_trials`,
    a trained policy and its untrained start are also scored on that many varied selection
    trials of `selection_config` (`SELECTION_TRIAL0` on, never an evaluation trial)."""

    contour: Contour
    task: TensionTaskConfig
    train: TrainConfig | None
    out_dir: str
    seed: int
    index: int
    init_policy: str | None = None
    selection_trials: int = 0
    selection_config: Config | None = None
    #: with `train`: offsets (mm) to search the task's base offset on before training
    #: (`best_base_offset`; () keeps the task's), every one of them ("grid") or by steepest
    #: descent from holding still ("descent", `lattice_descent`)
    base_grid: tuple = ()
    base_search: str = "grid"
    #: with `train`: then a pull path to search from the base offset (`best_base_path`)
    base_path: PathSearch | None = None
    #: with `base_path` and selection trials: the policy's untrained start is its path (held
    #: by `HoldBase`, where a still-start policy begins), not holding still (`path_start`)
    path_start: bool = False
    #: with `base_grid` and selection trials: ... is its base offset where that is not holding
    #: still (`SearchProfile.offset_start`)
    offset_start: bool = False

    @property
    def policy(self) -> Path | None:
        """Where the candidate's policy is (or will be); None: it holds still."""
        if self.train is not None:
            return Path(self.out_dir) / "policy.zip"
        return None if self.init_policy is None else Path(self.init_policy)


def load_policies(paths) -> list:
    """The policies at `paths` (None: holding still, no policy)."""
    return [None if p is None else load_policy(p) for p in paths]


def run_candidate(job: CandidateJob) -> dict:
    """Train the candidate's policy (resuming) unless it only scores a given one, score it on a
    nominal episode (and on selection trials, if asked), write `result.json` atomically; a
    candidate already scored (its result and policy intact) is returned as it is.
    Fine-tuning rewards are those of the shared policy's pretraining (`SharedMdp`)."""
    out = Path(job.out_dir)
    done = out / "result.json"
    if (res := finished(done)) is not None and (job.policy is None or readable(job.policy)):
        if needs_path_start(job, res):  # trained under the earlier rule: add its path's scores
            res = with_path_start(replace(job, task=searched_base(job, out)), res)
            write_json(done, res)
        return {**res, "resumed": True}
    summary = None
    out.mkdir(parents=True, exist_ok=True)
    if job.train is not None:
        job = replace(job, task=searched_base(job, out))
        from mdrlt.shared import SharedMdp  # (mdrlt.shared imports the searches' pieces)
        on = (SharedMdp().pool(((job.contour, job.task),)), None) if job.init_policy else \
            (job.contour, job.task)
        summary = train_policy(*on, job.train, out, quiet=True, init_policy=job.init_policy)
    policy, = load_policies([job.policy])
    score, unstable = candidate_score(job, policy, nominal(job.task.config), 0)
    res = dict(index=job.index, segment=job.task.segment, pinch_mm=list(job.task.pinch_mm),
               score_mm2=score, unstable=unstable, training=summary)
    if job.base_grid:
        res["base_offset_mm"] = list(job.task.base_offset_mm)
    if job.base_path:
        res["base_path_mm"] = [list(k) for k in job.task.base_path_mm]
    if job.train is not None and job.selection_trials:
        start, = load_policies([job.init_policy])
        res.update(selection_scores(job, policy, start, job.selection_config,
                                    job.selection_trials))
        if needs_path_start(job, res):
            res = with_path_start(job, res)
    write_json(done, res)
    return {**res, "resumed": False}


class HoldBase:
    """A policy whose most likely action is 0: with target-offset actions it holds the task's
    base offset (approached at `move_mm` per action, as a policy starting there does)."""

    def predict(self, obs, deterministic: bool = True):
        return np.zeros(2, np.float32), None


def lattice_descent(grid, score) -> dict:
    """Steepest descent on a square grid of offsets from its first point (which may lie off
    the grid, like holding still on an even grid): move to the best of its neighbours (within
    one grid spacing, both ways) while that scores lower, the first in grid order on ties;
    returns {offset: score} of the points it scored."""
    grid = [(float(x), float(y)) for x, y in grid]
    xs = sorted({o[0] for o in grid[1:]} | {o[1] for o in grid[1:]})
    step = min((b - a for a, b in zip(xs, xs[1:])), default=0.0)
    scores = {grid[0]: score(grid[0])}
    here = grid[0]
    while True:
        near = [o for o in grid if o != here and
                max(abs(o[0] - here[0]), abs(o[1] - here[1])) <= step * (1 + 1e-9)]
        for o in near:
            if o not in scores:
                scores[o] = score(o)
        if not near:
            return scores
        best = grid_best({o: scores[o] for o in near}, grid)
        if scores[best] >= scores[here]:
            return scores
        here = best


def grid_best(scores: dict, grid) -> tuple[float, float]:
    """The lowest-scoring offset of `scores`, the first in `grid`'s order on ties."""
    order = [(float(x), float(y)) for x, y in grid]
    return min(scores, key=lambda o: (scores[o], order.index(o)))


def best_base_offset(job: CandidateJob, grid, config: Config, search: str = "grid") \
        -> tuple[tuple[float, float], dict]:
    """The offset of `grid` that, held by `HoldBase`, cuts the candidate's episode of `config`
    (trial 0) best, among every offset of the grid ("grid") or those `lattice_descent` scores
    ("descent"); the first on ties (grids list holding still first), and the scores."""
    def held(o):
        still = o == (0.0, 0.0)
        task = replace(job.task, base_offset_mm=o)
        s, unstable = candidate_score(replace(job, task=task), None if still else HoldBase(),
                                      config, 0)
        return ranking_score(s, unstable)

    check_base_search(search)
    grid = [(float(x), float(y)) for x, y in grid]
    scores = lattice_descent(grid, held) if search == "descent" else {o: held(o) for o in grid}
    return grid_best(scores, grid), scores


def base_offset(job: CandidateJob, out: Path) -> tuple[float, float]:
    """The job's base offset, searched on its nominal episode (kept beside its training run,
    in `<out>_base.json`, with the score of every offset of the grid it scored, null where
    a descent did not score it)."""
    path = out.with_name(f"{out.name}_base.json")
    grid = [list(o) for o in job.base_grid]
    if (res := finished(path)) is None or res.get("grid") != grid or \
            res.get("search", "grid") != job.base_search:
        best, scores = best_base_offset(job, job.base_grid, nominal(job.task.config),
                                        job.base_search)
        res = dict(grid=grid, search=job.base_search, base_offset_mm=list(best),
                   scores_mm2=[scores.get((float(x), float(y))) for x, y in grid])
        path.parent.mkdir(parents=True, exist_ok=True)
        write_json(path, res)
    return tuple(res["base_offset_mm"])


def searched_base(job: CandidateJob, out: Path) -> TensionTaskConfig:
    """The job's task with the base its policy learns around: the offset of its `base_grid`
    (`base_offset`), then the path of its `base_path` search from there (`base_path`)."""
    task = job.task
    if job.base_grid:
        task = replace(task, base_offset_mm=base_offset(job, out))
    if job.base_path:
        task = replace(task, base_path_mm=base_path(replace(job, task=task), out))
    return task


def cross_entropy_path(score, start: np.ndarray, search: PathSearch, limit_mm: float,
                       rng: np.random.Generator) -> tuple[np.ndarray, list[float]]:
    """The cross-entropy method over paths (knots x 2, mm, each within +-`limit_mm`) from
    `start`: `search.rounds` rounds of `search.samples` paths drawn around the mean (first
    `start`, std `search.std_mm`), each refitted to its best `search.elite`; the lowest
    `score`d path cut (`start` where none is lower) and every score, `start`'s first."""
    mean, std = start, np.full_like(start, search.std_mm)
    best, scores = start, [score(start)]
    for _ in range(search.rounds):
        paths = np.clip(mean + std * rng.standard_normal((search.samples, *mean.shape)),
                        -limit_mm, limit_mm)
        got = [score(p) for p in paths]
        if min(got) < min(scores):
            best = paths[int(np.argmin(got))]
        scores += got
        elite = paths[np.argsort(got, kind="stable")[:search.elite]]
        mean, std = elite.mean(0), np.maximum(elite.std(0), search.min_std_mm)
    return best, scores


def best_base_path(job: CandidateJob, search: PathSearch, config: Config) \
        -> tuple[tuple[tuple[float, float], ...], list[float]]:
    """The path of target offsets that, held by `HoldBase`, cuts the candidate's episode of
    `config` (trial 0) best: `cross_entropy_path` from the task's base offset held
    throughout, seeded by the job's seed, index and segment; the best path cut (the start
    where none cut better) and every score, the start's first."""
    def held(knots) -> float:
        task = replace(job.task, base_path_mm=tuple((float(x), float(y)) for x, y in knots))
        return ranking_score(*candidate_score(replace(job, task=task), HoldBase(), config, 0))

    rng = np.random.default_rng([job.seed, job.index, 0 if job.task.segment is None
                                 else job.task.segment + 1])
    start = np.tile(np.asarray(job.task.base_offset_mm, float), (search.knots, 1))
    best, scores = cross_entropy_path(held, start, search, job.task.offset_mm, rng)
    return tuple((float(x), float(y)) for x, y in np.round(best, 6)), scores


def base_path(job: CandidateJob, out: Path) -> tuple[tuple[float, float], ...]:
    """The job's pull path, searched on its nominal episode from its base offset (kept
    beside its training run, in `<out>_path.json`, with every path's score)."""
    path = out.with_name(f"{out.name}_path.json")
    settings = dict(search=asdict(job.base_path), start_mm=list(job.task.base_offset_mm))
    if (res := finished(path)) is None or any(res.get(k) != v for k, v in settings.items()):
        best, scores = best_base_path(job, job.base_path, nominal(job.task.config))
        res = dict(**settings, base_path_mm=[list(k) for k in best], scores_mm2=scores)
        path.parent.mkdir(parents=True, exist_ok=True)
        write_json(path, res)
    return tuple(tuple(k) for k in res["base_path_mm"])


def selection_scores(job: CandidateJob, policy, start, config: Config, trials: int) -> dict:
    """Mean scores (mm²) of a trained `policy`, of its untrained `start` (None: holding
    still) and, where the start is a policy, of holding still (`still_...`), over `trials`
    varied selection trials of `config`, numbered from `SELECTION_TRIAL0` (never an
    evaluation trial), and each trial's (`..._trials_mm2`)."""
    out = {}
    runs = [("", policy), ("untrained_", start)] + ([("still_", None)] if start is not None else [])
    for k, pol in runs:
        out.update(_on_selection_trials(job, pol, config, trials, k))
    return out


def _on_selection_trials(job: CandidateJob, policy, config: Config, trials: int,
                         prefix: str) -> dict:
    """`policy`'s mean score (mm²) and each trial's over the selection trials, as
    `{prefix}selection_mm2` and `{prefix}selection_trials_mm2`."""
    scores = [candidate_score(job, policy, config, SELECTION_TRIAL0 + t)[0]
              for t in range(trials)]
    return {f"{prefix}selection_mm2": float(np.mean(scores)),
            f"{prefix}selection_trials_mm2": [float(v) for v in scores]}


def needs_path_start(job: CandidateJob, res: dict) -> bool:
    """Whether a trained finalist starts from its base, not holding still (its path with
    `path_start`, its offset with `offset_start`), and its result still lacks that start's
    scores."""
    base = (job.path_start and res.get("base_path_mm")) or \
        (job.offset_start and any(res.get("base_offset_mm") or ()))
    return bool(base and job.train is not None and job.selection_trials and
                "path_score_mm2" not in res)


def with_path_start(job: CandidateJob, res: dict) -> dict:
    """A finalist's result (`job.task` holding its base: path, or offset) with its base's
    scores, held by `HoldBase` (where its still-start policy begins): nominal
    (`path_score_mm2`, `path_unstable`) and on the selection trials (`path_selection_...`;
    "path" also names a constant offset)."""
    score, unstable = candidate_score(job, HoldBase(), nominal(job.task.config), 0)
    return {**res, "path_score_mm2": score, "path_unstable": unstable,
            **_on_selection_trials(job, HoldBase(), job.selection_config, job.selection_trials,
                                   "path_")}


def gate_view(trained: dict, path_start: bool) -> dict:
    """A trained finalist's result as its gate (`beats_start`, `cuts_with`) sees it: with
    `path_start` (a path or offset start) and its base scored (`with_path_start`), its
    untrained start is its base, path or offset (`start_score_mm2`,
    `untrained_...`) and holding still, scored as its start before, the third option
    (`still_...`); else as it is."""
    if not (path_start and "path_score_mm2" in trained):
        return trained
    return {**trained, "start_score_mm2": trained["path_score_mm2"],
            "start_unstable": trained["path_unstable"],
            "untrained_selection_mm2": trained["path_selection_mm2"],
            "untrained_selection_trials_mm2": trained["path_selection_trials_mm2"],
            "still_selection_mm2": trained["untrained_selection_mm2"],
            "still_selection_trials_mm2": trained["untrained_selection_trials_mm2"]}


def beats_start(trained: dict, untrained: dict) -> bool:
    """Whether a trained policy (`run_candidate`'s result) cuts better than its untrained
    start (`untrained`'s nominal score or, seen with a path start (`gate_view`), its path's):
    on the nominal episode and, where scored, on the mean of the selection trials."""
    start = (trained["start_score_mm2"], trained["start_unstable"]) \
        if "start_score_mm2" in trained else (untrained["score_mm2"], untrained["unstable"])
    nominal = ranking_score(trained["score_mm2"], trained["unstable"]) < ranking_score(*start)
    return nominal and trained.get("selection_mm2", -1.0) < \
        trained.get("untrained_selection_mm2", 0.0)


def cuts_with(trained: dict, untrained: dict) -> str:
    """What a trained finalist cuts with: "trained" (its policy `beats_start` and, where its
    start was a policy, cuts the selection trials better than holding still), "start" (its
    untrained start, where that cuts them better than holding still) or "still"."""
    still = trained.get("still_selection_mm2", np.inf)
    if beats_start(trained, untrained) and trained.get("selection_mm2", -np.inf) < still:
        return "trained"
    return "start" if trained.get("untrained_selection_mm2", -np.inf) < still else "still"


def still_start_pick(trained: dict, held: dict, path_start: bool) -> str:
    """What a finalist trained from a still start (`held`: its candidate held still) cuts
    with, as its search's gate read it (`gate_view` with `path_start`, `cuts_with`):
    "trained", "base" (its path or offset, with no policy) or "still"."""
    seen = gate_view(trained, path_start)
    cuts = cuts_with(seen, held)
    return "trained" if cuts == "trained" else \
        "base" if cuts == "start" and seen is not trained else "still"


def candidate_score(job: CandidateJob, policy, config: Config, trial: int) -> tuple[float, bool]:
    """The candidate's score (mm²; its segment's, for a segment task, the strokes before it
    held still) with `policy` (None: holding still, whatever base its task has) on one
    episode, and whether it went unstable."""
    task = replace(job.task, config=config)
    if policy is None:  # (a stroke with no policy would follow its task's path)
        task = replace(task, base_offset_mm=(0.0, 0.0), base_path_mm=())
    ep = _episode(job.contour, task, job.seed, trial)
    tasks = [task if job.task.segment is None or k == job.task.segment else None
             for k in range(len(ep.plan.order))]
    policies = [policy if t is not None else None for t in tasks]
    if job.task.segment is not None:  # the strokes before it: held still (the same every
        cut_before_segment(ep, task, job.task.segment)  # time) or its task's prefix
    result = run_policies(ep, tasks, policies, until=job.task.segment)
    score = (ep.partial_symmetric_difference_mm2(job.task.segment + 1)
             - ep.partial_symmetric_difference_mm2(job.task.segment)
             if job.task.segment is not None else result.symmetric_difference_mm2)
    return float(score), bool(ep.sim.unstable)


def _episode(contour, task: TensionTaskConfig, seed: int, trial: int,
             pinch_points=None) -> Episode:
    """An episode of `task`'s plan, with `pinch_points` (one per stroke) if given."""
    plan = task_plan(contour, task, pinch_points)
    return Episode(contour, plan, task.config, seed=seed, trial=trial)


class LearnedController:
    """An `Episode.run` controller with one (task, policy) per stroke: every
    `points_per_action` trajectory points of a stroke the stroke's policy observes and moves
    the gripper, exactly as in its environment; a stroke without a policy holds its pinch
    point still, or holds its base (`HoldBase`: its pull path or offset) where its task has
    one. Actions are the most likely ones (`registry.MOST_LIKELY_ACTION`) or sampled (torch
    seeded by the episode's seed and trial)."""

    def __init__(self, tasks: list, policies: list, deterministic: bool = MOST_LIKELY_ACTION):
        self.configs, self.deterministic = tasks, deterministic
        self.policies = [HoldBase() if p is None and t is not None and
                         (t.base_path_mm or any(t.base_offset_mm)) else p
                         for t, p in zip(tasks, policies)]
        self._episode = None

    def _bind(self, episode: Episode):
        import torch
        torch.manual_seed(int(np.random.SeedSequence([episode.seed, episode.trial])
                              .generate_state(1)[0]))
        self.tasks = [TensionTask(episode.contour, t) if t is not None else None
                      for t in self.configs]
        self.physics = [t.bind(episode) if t is not None else None for t in self.tasks]
        self._episode = episode

    def __call__(self, episode: Episode):
        if episode is not self._episode:
            self._bind(episode)
        k = episode.stroke
        task, pol = self.tasks[k], self.policies[k]
        if task is None or pol is None or episode.index % task.cfg.points_per_action:
            return None
        obs = flatten_observation(task.get_observation(self.physics[k]))
        action, _ = pol.predict(obs, deterministic=self.deterministic)
        task.before_step(int(action) if task.cfg.discrete else action, self.physics[k])
        return None  # the task moved the gripper


def run_policies(episode: Episode, tasks: list, policies: list, until: int | None = None,
                 deterministic: bool = MOST_LIKELY_ACTION) -> EpisodeResult | None:
    """Cut with one (task, policy) per stroke, up to and including stroke `until` if given
    (then returns None)."""
    ctl = LearnedController(tasks, policies, deterministic)
    return episode.run(ctl, until_stroke=None if until is None else until + 1)


@dataclass(frozen=True)
class ComboJob:
    """Cut the whole contour with one candidate per stroke (nominal episode)."""

    contour: Contour
    tasks: tuple  # TensionTaskConfig per stroke (segment = stroke)
    policy_dirs: tuple  # policy per stroke (a run directory or file; None: hold still)
    seed: int
    out_path: str


def score_combination(job: ComboJob) -> dict:
    out = Path(job.out_path)
    if (res := finished(out)) is not None:
        return res
    tasks = [replace(t, config=nominal(t.config)) for t in job.tasks]
    r = cut_combination(job.contour, tasks, load_policies(job.policy_dirs), job.seed, 0)
    res = dict(pinch_points=[list(t.pinch_mm) for t in tasks],
               symmetric_difference_mm2=r.symmetric_difference_mm2, unstable=r.unstable)
    out.parent.mkdir(parents=True, exist_ok=True)
    write_json(out, res)
    return res


def evaluate_run(contour: Contour, tasks: list, policy_dirs: list, trials: int,
                 seed: int) -> list[EpisodeResult]:
    """Cut `trials` varied episodes (trial t replays the baselines' trial t)."""
    policies = load_policies(policy_dirs)
    return [cut_combination(contour, tasks, policies, seed, t) for t in range(trials)]


def _combination_episode(contour: Contour, tasks: list, seed: int, trial: int,
                         config: Config | None) -> tuple[Episode, list]:
    if config is not None:
        tasks = [replace(t, config=config) for t in tasks]
    return _episode(contour, tasks[0], seed, trial, [t.pinch_mm for t in tasks]), tasks


def cut_combination(contour: Contour, tasks: list, policies: list, seed: int, trial: int,
                    config: Config | None = None, start: Snapshot | None = None
                    ) -> EpisodeResult:
    """Cut the whole contour's episode `trial` with one (task, policy) per stroke, the gripper
    regrasping at each stroke's pinch point (on `config`'s sheet where given, else on the
    tasks'), from the start of the episode or from `start` (`combination_prefix` of the same
    episode, whose strokes before it cut as these tasks and policies do)."""
    ep, tasks = _combination_episode(contour, tasks, seed, trial, config)
    if start is not None:
        restore(ep, start)
    return run_policies(ep, tasks, policies)


def combination_prefix(contour: Contour, tasks: list, policies: list, seed: int, trial: int,
                       config: Config | None, stroke: int) -> Snapshot:
    """`cut_combination`'s episode cut up to `stroke` (its strokes before it), to continue
    from there: every combination that differs from this one only from `stroke` on cuts
    exactly as from the start (`mdrlt.branching`)."""
    ep, tasks = _combination_episode(contour, tasks, seed, trial, config)
    run_policies(ep, tasks, policies, until=stroke - 1)
    return snapshot(ep)


__all__ = ["CandidateJob", "ComboJob", "LearnedController", "TrainConfig", "evaluate_run",
           "candidate_score", "combination_prefix", "cut_combination", "gate_view",
           "load_policies", "run_candidate", "run_policies", "score_combination"]
