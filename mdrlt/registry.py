"""One home for the methods and the search profiles: names, labels, what they do, their
defaults, and how an unstable cut ranks. The CLI, the reproduction and the searches read them
here (nothing heavy is imported)."""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, replace
from typing import ClassVar

from mdrlt.errors import MdrltError

BASELINES = ("ntb", "sfp", "stp")
LEARNED = ("sdrlt", "mdrlt1", "mdrlt2")  #: the search variants
METHODS = BASELINES + LEARNED
LABELS = dict(ntb="NTB", sfp="SFP", stp="STP", sdrlt="SDRLT", mdrlt1="MDRLT-1", mdrlt2="MDRLT-2")
HELP = dict(ntb="no gripper", sfp="fixed pinch, no tension", stp="analytic tension",
            sdrlt="one learned pinch point", mdrlt1="one learned pinch point per segment",
            mdrlt2="mdrlt1 plus fixed pins at the joints")
#: settings a method's results do not depend on (dotted keys of a reproduction contour's
#: `settings.json`): a method that holds at most one pinch point never regrasps, and never
#: keeps one for a later stroke (`reproduce --reuse` takes such results from a run that
#: differs only there); a profile's name is ignored too: it labels the sizes recorded beside it
REGRASP_SETTINGS = ("config.cut.regrasp_s", "profile.search.keep_pinch", "profile.name")
#: ... and only MDRLT-2 welds fixed pins, so only it depends on their test
PIN_SETTINGS = ("profile.search.choose_pins",)
#: ... and each method draws only its own candidates: SFP and STP `baseline_candidates`,
#: SDRLT `sdrlt_candidates`, the multi-point searches `m_two` / `m_more` within `d_frac`
#: by their `draw_seed` (and SDRLT its own finalists)
SDRLT_DRAW = ("profile.search.sdrlt_candidates", "profile.search.sdrlt_finalists")
BASELINE_DRAW = ("profile.baseline_candidates",)
LOCAL_DRAW = ("profile.search.m_two", "profile.search.m_more", "profile.search.d_frac",
              "profile.search.draw_seed")
#: ... and only SDRLT's finalists search a pull path (`SearchProfile.base_path`) and start
#: from it (`SearchProfile.path_start`)
PATH_SETTINGS = ("profile.search.base_path", "profile.search.path_start")
#: ... and only the multi-point searches train residual pulls around their stroke paths
#: (`SearchProfile.stroke_residuals`, `residual_prefix`),
RESIDUAL_SETTINGS = ("profile.search.stroke_residuals", "profile.search.residual_prefix")
#: refine their combination with those stroke paths, and start their finalists from their
#: searched offsets (`SearchProfile.offset_start`)
MULTI_POINT_SETTINGS = ("profile.search.stroke_paths", "profile.search.offset_start",
                        *RESIDUAL_SETTINGS)
_SINGLE = PATH_SETTINGS + MULTI_POINT_SETTINGS
IGNORES = {"ntb": REGRASP_SETTINGS + PIN_SETTINGS + SDRLT_DRAW + BASELINE_DRAW + _SINGLE
           + LOCAL_DRAW,
           **{m: REGRASP_SETTINGS + PIN_SETTINGS + SDRLT_DRAW + _SINGLE + LOCAL_DRAW
              for m in ("sfp", "stp")},
           "sdrlt": REGRASP_SETTINGS + PIN_SETTINGS + BASELINE_DRAW + MULTI_POINT_SETTINGS
           + LOCAL_DRAW,
           "mdrlt1": PIN_SETTINGS + SDRLT_DRAW + BASELINE_DRAW + PATH_SETTINGS + ("profile.name",),
           "mdrlt2": SDRLT_DRAW + BASELINE_DRAW + PATH_SETTINGS + ("profile.name",)}
#: settings a multi-point search's evaluation phase and stroke paths do not depend on: the
#: residuals trained around the kept paths come after them (`RESIDUAL_SETTINGS`;
#: `reproduce --reuse` copies them too, with the residuals, and trains again only those
#: made otherwise)
PATHS_IGNORE = {m: IGNORES[m] + RESIDUAL_SETTINGS for m in ("mdrlt1", "mdrlt2")}
#: settings a multi-point search's candidates (ranking, training, offset search, selection
#: trials) do not depend on: each candidate's episodes hold its one pinch point for every
#: stroke, so they never regrasp nor keep a pinch point of another stroke, and the stroke
#: paths come after them (`reproduce --reuse` copies them and runs the evaluation phase, its
#: stroke paths and the trials; to a finalist copied from a run without the offset start, a
#: search adds that start's scores, `search.jobs.with_path_start`)
CANDIDATES_IGNORE = {"mdrlt1": REGRASP_SETTINGS + PIN_SETTINGS + SDRLT_DRAW + BASELINE_DRAW
                     + _SINGLE,
                     "mdrlt2": REGRASP_SETTINGS + SDRLT_DRAW + BASELINE_DRAW + _SINGLE,
                     # SDRLT's trained finalists, to which a search adds their path start
                     # (`search.jobs.with_path_start`)
                     "sdrlt": IGNORES["sdrlt"] + ("profile.search.path_start",)}
#: pinch-point candidates SFP and STP choose from: the default profile's (Berkeley: 30)
DEFAULT_CANDIDATES = 30
#: added to an unstable cut's score (mm²) when choosing orders, pinch points and combinations
UNSTABLE_PENALTY_MM2 = 1e9


#: learned policies cut with their most likely action (selection, trials, videos); sampled
#: actions, training's exploration, are a random walk around it that costs accuracy
#: (docs/learning.md: sampled vs most likely, same policies)
MOST_LIKELY_ACTION = True
#: training algorithms (`TrainConfig.algorithm`; the seed's first) and rewards
#: (`TensionTaskConfig.reward`; the default first)
ALGORITHMS = ("trpo", "ppo")
REWARDS = ("dense", "final")
#: how a finalist searches its base offset on the profile's grid (`SearchProfile.base_search`)
BASE_SEARCHES = ("grid", "descent")
#: the first trial number of selection trials (varied episodes that choose between a trained
#: policy and its untrained start): evaluation trials are 0, 1, ..., so the two never meet
#: below 10,000 evaluation trials
SELECTION_TRIAL0 = 10_000


def check_base_search(name: str):
    """ValueError unless `name` is one of `BASE_SEARCHES`."""
    if name not in BASE_SEARCHES:
        raise ValueError(f"unknown base search {name!r}; choose from {', '.join(BASE_SEARCHES)}")


@dataclass(frozen=True)
class PathSearch:
    """How a finalist searches a pull path before training (`search.jobs.best_base_path`):
    the cross-entropy method over paths through `knots` target offsets (mm) spread evenly over
    its episode, each within +-`offset_mm` of the grasp point; `rounds` rounds of `samples`
    paths drawn around the mean (first: the base offset held throughout, std `std_mm`), each
    refitted to its best `elite`; the best path cut (or the start) is kept."""

    knots: int = 4
    rounds: int = 3
    samples: int = 20
    elite: int = 5
    std_mm: float = 4.0
    min_std_mm: float = 0.5  #: a refitted std never falls below this (mm)

    def episodes(self) -> int:
        """Nominal episodes one search cuts (its start and every sample)."""
        return 1 + self.rounds * self.samples


def ranking_score(score_mm2: float, unstable: bool) -> float:
    """A score to choose by: an unstable cut ranks behind every stable one."""
    return score_mm2 + (UNSTABLE_PENALTY_MM2 if unstable else 0.0)


@dataclass(frozen=True)
class SearchProfile:
    """Search sizes. `paper`: the seed's settings."""

    m_two: int  #: candidates drawn per segment for 2-segment contours (seed: 20)
    m_more: int  #: ... for more segments (seed: 10)
    sdrlt_candidates: int  #: SDRLT's candidates (Berkeley: 30)
    iterations: int
    batch: int
    d_frac: float = 0.2  #: local-search radius as a fraction of the sheet side (seed: 100/500)
    max_combinations: int = 100
    step_size: float = 0.01  #: TRPO's KL bound (seed: 0.01)
    stay_bias: float = 0.0  #: initial logit of "stay" (0: uniform, the seed; `TrainConfig`)
    move_mm: float = 1.0  #: gripper move per action (seed: 1 mm)
    discrete: bool = True  #: 5-way moves (the seed), or continuous target offsets
    offset_mm: float = 0.0  #: continuous: target offsets span +-offset_mm (`TensionTaskConfig`)
    log_std_init: float = 0.0  #: continuous: initial log std of the Gaussian policy
    #: "train": a TRPO policy from scratch, for every candidate (the seed; finalists 0) or,
    #: with finalists > 0, every candidate is scored holding still (where a policy from
    #: scratch starts) and only the best `finalists` of each stroke train; "shared": every
    #: candidate is scored with the shared pinch-conditioned policy (`mdrlt.shared`, which
    #: fixes the action model: target offsets +-8 mm), and only the best `finalists` of each
    #: stroke are fine-tuned from it, `iterations` x `batch` steps each
    policy: str = "train"
    finalists: int = 0
    shared_policy: str = ""  #: "shared": the policy file; "" = the shipped one
    #: which checkpoint a trained policy keeps (`TrainConfig.keep`): "last", or "best" on the
    #: nominal episode, from the untrained start on
    keep: str = "last"
    #: continuous: state-dependent exploration (`TrainConfig.use_sde`), redrawn every
    #: `sde_sample_freq` steps
    use_sde: bool = False
    sde_sample_freq: int = -1
    still_start: bool = False  #: continuous: the policy's mean starts exactly at holding still
    #: finalists > 0: a finalist keeps its trained policy only where it beats its untrained
    #: start on the nominal episode and, with n > 0, on the mean of n varied selection trials
    #: (`SELECTION_TRIAL0` on: disjoint from evaluation trials), so that a gain on the one
    #: training sheet that does not carry over to varied sheets is not kept
    selection_trials: int = 0
    #: continuous target offsets, finalists > 0: before training, a finalist searches the
    #: constant offset it holds best on the nominal episode, on a `base_grid` x `base_grid`
    #: grid of +-`base_radius_mm` (holding still included; `search.jobs.best_base_offset`),
    #: and its policy learns a residual pull around it (`TensionTaskConfig.base_offset_mm`);
    #: 0: around holding still
    base_grid: int = 0
    base_radius_mm: float = 4.0
    #: "grid": score every offset of the grid; "descent": steepest descent on it from holding
    #: still (`search.jobs.lattice_descent`; replayed on the 74 finalists' 5 x 5 grids of the
    #: 14 anchors it scores 10.4 offsets and picks the grid's best on 72,
    #: `scripts/base_search_replay.py`)
    base_search: str = "grid"
    #: continuous target offsets, finalists > 0: after the base offset, an SDRLT finalist
    #: searches a pull path that starts from it (`PathSearch`; `TensionTaskConfig
    #: .base_path_mm`), and its policy learns a residual pull around the path; None: no path.
    #: A multi-point search's finalists do not: a segment's score does not see what its pull
    #: does to the strokes after it, and paths chosen on it cut pts_7 worse (docs/learning.md)
    base_path: PathSearch | None = None
    #: with `base_path` and selection trials: an SDRLT finalist's untrained start is its path
    #: (where its still-start policy begins), not holding still: its residual policy is kept
    #: only where it cuts better than the path, and refused, it cuts along the path (no
    #: policy) where that beats holding still on the selection trials (`jobs.cuts_with`)
    path_start: bool = False
    #: with `base_grid` and selection trials: a multi-point finalist's untrained start is its
    #: searched offset (held by `HoldBase`, where its residual policy begins), not holding
    #: still, as `path_start` for SDRLT's path: its policy is kept only where it cuts better
    #: than holding the offset, and refused, it holds the offset (no policy) where that beats
    #: holding still on the selection trials; a finalist whose offset search kept holding
    #: still is gated as before
    offset_start: bool = False
    #: multi-point searches: a last phase refines the chosen combination stroke by stroke
    #: with a pull path searched on the whole contour's cut (`PathSearch`), each kept only
    #: where it cuts the nominal episode and the `selection_trials` better
    #: (`search.stroke_paths`); None: no refinement
    stroke_paths: PathSearch | None = None
    #: with `stroke_paths`: then each stroke that follows a kept path (no policy) trains a
    #: residual pull around it on its own stroke's task, as an SDRLT finalist does around its
    #: path (`iterations` x `batch` steps, still start, `keep`), kept only where the whole
    #: contour then cuts the nominal episode and the `selection_trials` better
    #: (`search.stroke_paths.train_residuals`)
    stroke_residuals: bool = False
    #: with `stroke_residuals`: a later stroke's residual trains on its episode continuing
    #: the strokes before it as the combination cut them on the nominal sheet (a snapshot,
    #: `TensionTaskConfig.prefix_file`), not those strokes held still at its own pinch point
    residual_prefix: bool = False
    #: multi-point searches: every stroke after the first may also keep the previous stroke's
    #: pinch point (no regrasp; the gripper stays where that stroke left it, no policy), one
    #: more option of the evaluation phase beside the `max_combinations` bound
    keep_pinch: bool = False
    #: MDRLT-2's setup phase welds only the subset of its fixed pins (one per joint area)
    #: with which a nominal NTB cut scores best, ties keeping more (`methods.choose_pins`:
    #: 2^joints cuts); where it keeps none, MDRLT-2 is MDRLT-1 (docs/learning.md)
    choose_pins: bool = False
    #: SDRLT trains its best this many candidates held still (0: `finalists`) and, with
    #: more than one and selection trials, keeps the one that cuts its selection trials
    #: best (its trained pull where the gate kept it, else holding still): the candidate
    #: that cuts best held still is not always the one where a pull gains most
    sdrlt_finalists: int = 0
    #: multi-point searches: 0 draws the local candidates from the search's random seed
    #: alone, as always; another value draws other candidates, with the same training
    #: seeds (to measure how much a result rests on its draw)
    draw_seed: int = 0
    #: recorded by run directories only where not these (`mdrlt.rundir.record`)
    LATER_FIELDS: ClassVar[dict[str, object]] = {"base_grid": 0, "base_radius_mm": 4.0,
                                                 "base_path": None, "stroke_paths": None,
                                                 "base_search": "grid", "keep_pinch": False,
                                                 "choose_pins": False, "sdrlt_finalists": 0,
                                                 "path_start": False, "offset_start": False,
                                                 "stroke_residuals": False,
                                                 "residual_prefix": False, "draw_seed": 0}

    def __post_init__(self):
        check_base_search(self.base_search)
        if self.draw_seed < 0:
            raise ValueError(f"draw_seed {self.draw_seed}: must be 0 or more")
        if (self.base_path or self.stroke_paths) and (self.discrete or self.offset_mm <= 0):
            raise ValueError("pull paths need target-offset actions (discrete False, "
                             "offset_mm > 0)")
        if self.path_start and not (self.base_path and self.selection_trials):
            raise ValueError("path_start needs a base_path search and selection trials")
        if self.stroke_residuals and not self.stroke_paths:
            raise ValueError("stroke_residuals needs stroke_paths")
        if self.residual_prefix and not self.stroke_residuals:
            raise ValueError("residual_prefix needs stroke_residuals")
        if self.offset_start and not (self.base_grid >= 2 and self.selection_trials):
            raise ValueError("offset_start needs a base offset search and selection trials")

    def base_offsets(self) -> tuple[tuple[float, float], ...]:
        """The grid a finalist's base offset is searched on (mm), holding still first; ()
        without a base search."""
        if self.base_grid < 2:
            return ()
        from mdrlt.policies.oracle import offset_grid  # the tension oracle's grid
        grid = sorted(offset_grid(self.base_radius_mm, self.base_grid),
                      key=lambda o: o != (0.0, 0.0))
        return tuple(grid if (0.0, 0.0) in grid else [(0.0, 0.0), *grid])

    def train_config(self, seed: int = 0, **kw):
        """The `TrainConfig` its policies train with (one environment each, unless `kw`)."""
        from mdrlt.train import TrainConfig
        return TrainConfig(**{**dict(
            iterations=self.iterations, batch=self.batch, n_envs=1, seed=seed,
            step_size=self.step_size, stay_bias=self.stay_bias, log_std_init=self.log_std_init,
            keep=self.keep, use_sde=self.use_sde, sde_sample_freq=self.sde_sample_freq,
            still_start=self.still_start), **kw})

    def action_model(self) -> dict:
        """Its `TensionTaskConfig` action fields."""
        return dict(move_mm=self.move_mm, discrete=self.discrete, offset_mm=self.offset_mm)

    def policies_trained(self, method: str, n_segments: int) -> int:
        """TRPO runs of one search (from scratch, or fine-tunes of the shared policy)."""
        per_stroke = self.candidates(method, n_segments)
        strokes = 1 if method == "sdrlt" else n_segments
        if self.policy == "shared" or self.finalists:
            per_stroke = min(per_stroke, self.finalists_of(method))
        return per_stroke * strokes

    def finalists_of(self, method: str) -> int:
        """The finalists a method trains per stroke (`sdrlt_finalists` for SDRLT)."""
        return (self.sdrlt_finalists or self.finalists) if method == "sdrlt" else self.finalists

    def combinations(self, per_stroke: int, n_segments: int) -> int:
        """At most how many combinations a multi-point search's evaluation phase cuts with
        `per_stroke` candidates for each of `n_segments` strokes: the bounded product, with
        one more option per later stroke under `keep_pinch`."""
        from mdrlt.search.candidates import bound_combinations
        k = len(bound_combinations([[0.0] * per_stroke] * n_segments, self.max_combinations)[0])
        return k * (k + self.keep_pinch) ** (n_segments - 1)

    def candidates(self, method: str, n_segments: int) -> int:
        """Candidates drawn per stroke (SDRLT: one stroke, the whole contour)."""
        if method == "sdrlt":
            return self.sdrlt_candidates
        return self.m_two if n_segments <= 2 else self.m_more


PROFILES = {
    # minutes on 2 cores: a few candidates (SDRLT as many as SFP and STP), brief training from
    # a hold-still mean; the default's setup and evaluation rules (only the fixed pins that
    # pass a nominal NTB cut; a later stroke may keep the previous pinch point). Without
    # them MDRLT-1 regrasped at every stroke: A 815 mm² against SFP's 240, and worse than
    # NTB on two shapes the project had not seen (docs/learning.md, "The quick profile")
    "quick": SearchProfile(m_two=3, m_more=2, sdrlt_candidates=4, iterations=2, batch=120,
                           max_combinations=8, discrete=False, offset_mm=8.0, log_std_init=-1.5,
                           keep_pinch=True, choose_pins=True),
    # the previous default (docs/learning.md): the seed's candidate counts, every candidate
    # scored holding still (where every policy starts), and a policy trained for the best of
    # each stroke: target offsets +-8 mm from an exactly-still mean, state-dependent
    # exploration, 10 x 500 steps, keeping the checkpoint that cuts the nominal sheet best,
    # and only where it beats holding still on 5 selection trials
    "ranked": SearchProfile(m_two=20, m_more=10, sdrlt_candidates=10, iterations=10, batch=500,
                            max_combinations=16, discrete=False, offset_mm=8.0,
                            log_std_init=-3.0, use_sde=True, sde_sample_freq=25,
                            still_start=True, finalists=1, keep="best", selection_trials=5),
    # the previous default (`pins` is it with the pin test): "ranked", each finalist's policy
    # a residual pull around the best constant offset of a 5 x 5 grid of +-4 mm (the tension
    # oracle's grid, docs/calibration.md), searched on the nominal episode before training
    # (on the 14 anchors it beats "ranked" on every learned method), and every later stroke
    # may keep the pinch point it comes after, with no regrasp (`keep_pinch`;
    # docs/learning.md)
    "residual": SearchProfile(m_two=20, m_more=10, sdrlt_candidates=10, iterations=10,
                              batch=500, max_combinations=16, discrete=False, offset_mm=8.0,
                              log_std_init=-3.0, use_sde=True, sde_sample_freq=25,
                              still_start=True, finalists=1, keep="best", selection_trials=5,
                              base_grid=5, base_radius_mm=4.0, keep_pinch=True),
    # one policy trained from scratch per candidate (the default three rounds ago): target
    # offsets, 20 x 500 = 10,000 steps each from a hold-still mean, few candidates; ~25x the
    # training
    "trained": SearchProfile(m_two=4, m_more=3, sdrlt_candidates=6, iterations=20, batch=500,
                             max_combinations=24, discrete=False, offset_mm=8.0,
                             log_std_init=-1.5),
    # exactly the seed's settings
    "paper": SearchProfile(m_two=20, m_more=10, sdrlt_candidates=30, iterations=20, batch=500),
}
#: the default until 2026-12-22: "residual" with a regrasp before every stroke's own pinch
#: point (the seed's MDRLT; MDRLT-1 then is not better than SDRLT, docs/learning.md)
PROFILES["regrasp"] = replace(PROFILES["residual"], keep_pinch=False)
#: the default of 2026-12-22: "residual", and MDRLT-2 welds only the fixed pins that help
#: a nominal NTB cut (`choose_pins`; on the anchors and the testbed it changes MDRLT-2 on 7 of
#: 24 multi-segment contours and gains on both sets, docs/learning.md)
PROFILES["pins"] = replace(PROFILES["residual"], choose_pins=True)
#: the default from 2026-12-22 (evening) to 2026-12-23: "pins" with the single-point methods'
#: candidate counts of the Berkeley comparison, 30 pinch points each for SFP, STP and SDRLT (as
#: `paper`), where "pins" draws 10 and a multi-point search 20 per segment (two segments) or
#: 10 (more): MDRLT-1's lead over SDRLT with "pins" was its larger draw (docs/learning.md)
PROFILES["pins30"] = replace(PROFILES["pins"], sdrlt_candidates=30)
#: the default from 2026-12-23 to 2026-12-24: "pins30", where SDRLT trains a pull for its 3 best
#: candidates held still, not 1 (MDRLT: 1 per stroke), and keeps the one that cuts its 5
#: selection trials best: the best of 30 held still is often a point where no pull helps
#: (its offset search kept holding still on 10 of 14 anchors); on the 14 anchors SDRLT then
#: gains .054 more than SFP, .024 with "pins30" (docs/learning.md)
PROFILES["pull3"] = replace(PROFILES["pins30"], sdrlt_finalists=3)
#: "pull3" with the shared pinch-conditioned policy (mdrlt.shared, pretrained over the testbed
#: from holding still): every candidate is also cut with it, and where it cuts the nominal
#: episode better than holding still, that score ranks the candidate and a finalist's pull
#: is fine-tuned from it (no offset search); elsewhere the candidate is pull3's
#: (`multipoint.better_start`)
PROFILES["shared"] = replace(PROFILES["pull3"], policy="shared")
#: the rules of a shared search, as its manifest and a reproduction's settings record them (a
#: run made by other rules is neither resumed nor reused): 2, a candidate held still is
#: `pull3`'s (no site observation) and a fine-tuned finalist, and the shared policy it was
#: refused for, must also cut the selection trials better than holding still
#: (`search.jobs.cuts_with`)
SHARED_SEARCH = 2
#: "pull3" where each SDRLT finalist also searches a pull path from its base offset before
#: training (`PathSearch`: 61 nominal episodes), and its policy learns a residual pull around
#: the path: the constant offsets of the grid miss pulls that change over the cut
#: (docs/learning.md, "Pull paths"); the multi-point methods are "pull3"'s
PROFILES["paths"] = replace(PROFILES["pull3"], base_path=PathSearch())
#: the default on 2026-12-24 (morning): "paths" where a multi-point search's chosen
#: combination is then refined stroke by stroke with pull paths searched on the whole contour
#: (`search.stroke_paths`; 61 nominal episodes and 5 selection trials a stroke): a stroke's
#: pull changes how the strokes after it cut; on the 14 anchors and the testbed every learned
#: method cuts better than with "pull3" or "paths" (docs/learning.md, "Stroke paths")
PROFILES["refined"] = replace(PROFILES["paths"], stroke_paths=PathSearch())
#: the default since 2026-12-24: "refined" where an SDRLT finalist's untrained start is its
#: path, not holding still (`path_start`): its residual policy must beat the path, and a
#: refused one cuts along the path where that beats holding still (on the anchors SDRLT cuts
#: better on 2 shapes and the same on the rest; docs/learning.md, "The path start")
PROFILES["pathstart"] = replace(PROFILES["refined"], path_start=True)
#: "pathstart" where a multi-point finalist's untrained start is its searched offset, not
#: holding still (`offset_start`), as an SDRLT finalist's is its path (docs/learning.md,
#: "The offset start")
PROFILES["basestart"] = replace(PROFILES["pathstart"], offset_start=True)
#: "pathstart" where each multi-point stroke that follows a kept stroke path then learns a
#: residual pull around it (`stroke_residuals`), as SDRLT's finalists learn one around their
#: paths: under "pathstart" most strokes cut open loop (docs/learning.md, "Residuals around
#: the stroke paths")
PROFILES["pathresidual"] = replace(PROFILES["pathstart"], stroke_residuals=True)
#: "pathresidual" where a later stroke's residual trains on the combination's own strokes
#: before it (`residual_prefix`): with "pathresidual" it trains after those strokes held
#: still at its pinch point, and its pull did not carry over to the whole contour
#: (docs/learning.md, "Residuals around the stroke paths")
PROFILES["prefixresidual"] = replace(PROFILES["pathresidual"], residual_prefix=True)
#: "pathstart" where a multi-point search draws its candidates within 35 mm of a segment, not
#: the seed's 20 (`d_frac`), at about the seed's density (M x 1.7; 1.87 times as many
#: vertices lie within 35 mm): SDRLT's best pinch point lies 27-35 mm from a one-segment
#: shape, beyond the seed's reach (docs/learning.md, "A wider local search")
PROFILES["wide"] = replace(PROFILES["pathstart"], d_frac=0.35, m_two=34, m_more=17)
#: "pathstart" with other local draws of the multi-point candidates (`draw_seed`; the same
#: baselines, SDRLT and training seeds): how far its results move with the draw alone
#: (docs/learning.md, "Other draws")
PROFILES["draw1"] = replace(PROFILES["pathstart"], draw_seed=1)
PROFILES["draw2"] = replace(PROFILES["pathstart"], draw_seed=2)
DEFAULT_PROFILE = "pathstart"


def search_profile(profile: str | SearchProfile) -> SearchProfile:
    """A profile's sizes, from its name in `PROFILES` (or the sizes themselves); MdrltError for
    an unknown name."""
    if isinstance(profile, SearchProfile):
        return profile
    if profile not in PROFILES:
        raise MdrltError(f"unknown profile {profile!r}; choose from {', '.join(PROFILES)}")
    return PROFILES[profile]
#: pinch-point candidates of SFP and STP in the reproduction: Berkeley's, except for the
#: profiles in `BASELINE_CANDIDATES`
BERKELEY_CANDIDATES = 30
BASELINE_CANDIDATES = dict(quick=4, ranked=10, residual=10, regrasp=10, pins=10, trained=10)


def baseline_candidates(profile: str) -> int:
    """The pinch-point candidates SFP and STP draw in a reproduction under `profile`."""
    search_profile(profile)  # an unknown profile: a clear error
    return BASELINE_CANDIDATES.get(profile, BERKELEY_CANDIDATES)


def method_cost(contour, method: str, trials: int, candidates: int,
                profile: str | SearchProfile | None, trained: bool = True) -> Counter:
    """Upper bounds of one method's work on one contour (no order search): `episodes`,
    `policies` trained and their environment `steps` (a profile: its name or its sizes);
    `trained` False: a search whose candidates are scored and trained already (its
    combinations and the trials)."""
    cost = Counter(episodes=trials)
    if method in ("sfp", "stp"):
        cost["episodes"] += candidates
    elif method in LEARNED and profile:
        from mdrlt.contours import joint_points, split_segments
        prof, n = search_profile(profile), len(split_segments(contour))
        m = prof.candidates(method, n)
        policies = prof.policies_trained(method, n)
        scored = m * (1 if method == "sdrlt" else n) * (2 if prof.policy == "shared" else 1)
        combos = 0 if method == "sdrlt" else prof.combinations(m, n)
        base = policies * (max(len(prof.base_offsets()) - 1, 0)  # finalists' base searches
                           + (prof.base_path.episodes() if prof.base_path and method == "sdrlt"
                              else 0))
        joints = len(joint_points(contour, split_segments(contour)))  # one pin each
        pin_test = 2 ** joints if method == "mdrlt2" and prof.choose_pins and joints else 0
        # a path start's nominal and selection episodes, also for finalists trained before
        # (a multi-point finalist's offset start only where its offset search moved it: at
        # most every finalist)
        start = policies * (1 + prof.selection_trials) if (
            prof.path_start if method == "sdrlt" else prof.offset_start) else 0
        if not trained:
            policies = scored = base = 0
        refine = 0 if method == "sdrlt" or not prof.stroke_paths else \
            n * (prof.stroke_paths.episodes() + prof.selection_trials) + prof.selection_trials
        # a residual around each stroke's kept path (at most every stroke): trained (its
        # stroke's nominal score counted with the policies), and the whole contour's nominal
        # and selection cuts with it; a later stroke's prefix cut once (`residual_prefix`)
        residuals = n if method != "sdrlt" and prof.stroke_residuals else 0
        policies += residuals
        refine += residuals * (1 + prof.selection_trials) + \
            (residuals - 1 if residuals and prof.residual_prefix else 0)
        cost.update(policies=policies, steps=policies * prof.iterations * prof.batch,
                    episodes=scored + policies + combos + base + pin_test + refine + start)
    return cost
