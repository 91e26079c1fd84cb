"""Keeping the best checkpoint on the nominal sheet (never a policy that cuts worse than where
training started), and searches that rank candidates holding still and train only finalists."""

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from mdrlt.errors import MdrltError
from mdrlt.search.jobs import CandidateJob, run_candidate
from mdrlt.train import TrainConfig, read_progress, train_policy
from tests.test_learning import LINE, SMALL, TARGETS
from tests.test_shared_policy import assert_same_weights

BEST = TrainConfig(iterations=3, batch=60, log_std_init=-1.5, n_envs=1, keep="best")


def test_keep_best_holds_the_checkpoint_that_cuts_the_nominal_sheet_best(tmp_path):
    run = tmp_path / "run"
    train_policy(LINE, TARGETS, BEST, run, quiet=True)
    scores = {int(k): v for k, v in json.loads((run / "nominal_scores.json").read_text()).items()}
    assert sorted(scores) == [0, 1, 2, 3]  # the untrained start is a candidate
    best = min(scores, key=scores.get)
    assert_same_weights(run / "checkpoints" / f"iter_{best:04d}.zip", run / "policy.zip")
    prog = read_progress(run)
    assert [float(r["nominal_score_mm2"]) for r in prog] == \
        pytest.approx([scores[i] for i in (1, 2, 3)], abs=1e-4)
    # the recorded score is the most likely action's cut of the nominal sheet
    job = CandidateJob(LINE, TARGETS, None, str(tmp_path / "score"), 0, 0,
                       str(run / "policy.zip"))
    assert run_candidate(job)["score_mm2"] == pytest.approx(scores[best], rel=1e-9)


def test_keep_best_resumes_to_the_same_choice(tmp_path):
    train_policy(LINE, TARGETS, BEST, tmp_path / "whole", quiet=True)
    cut = tmp_path / "cut"
    train_policy(LINE, TARGETS, BEST, cut, quiet=True)
    for name in ("checkpoints/iter_0003.zip", "policy.zip", "nominal_scores.json"):
        (cut / name).unlink()  # killed in iteration 3, and the score record lost
    train_policy(LINE, TARGETS, BEST, cut, quiet=True)
    assert (json.loads((cut / "nominal_scores.json").read_text())
            == json.loads((tmp_path / "whole" / "nominal_scores.json").read_text()))
    assert_same_weights(tmp_path / "whole", cut)


def test_bad_keep_and_sde_with_discrete_actions_are_refused(tmp_path):
    with pytest.raises(MdrltError, match="keep 'first'"):
        train_policy(LINE, TARGETS, replace(BEST, keep="first"), tmp_path / "a", quiet=True)
    with pytest.raises(MdrltError, match="use_sde"):
        train_policy(LINE, replace(TARGETS, discrete=True, offset_mm=0.0),
                     replace(BEST, use_sde=True), tmp_path / "b", quiet=True)


@pytest.mark.parametrize("variant", ["sdrlt", "mdrlt2"])
def test_search_ranks_holding_still_and_trains_only_finalists(tmp_path, monkeypatch, variant):
    from mdrlt.contours import load_contour
    from mdrlt.search import multipoint
    prof = multipoint.SearchProfile(m_two=3, m_more=2, sdrlt_candidates=3, iterations=1,
                                    batch=40, max_combinations=4, discrete=False, offset_mm=8.0,
                                    log_std_init=-1.5, finalists=1, keep="best",
                                    selection_trials=2)
    monkeypatch.setitem(multipoint.PROFILES, "tiny_ranked", prof)
    c = load_contour("H")
    out = tmp_path / "run"
    sel = multipoint.run_search(c, variant, out, "tiny_ranked", config=SMALL, workers=1,
                                quiet=True)
    strokes = 1 if variant == "sdrlt" else sel["segments"]
    assert sel["candidates_trained"] == strokes == prof.policies_trained(variant, strokes)
    assert len(list((out / "candidates").glob("*/train/policy.zip"))) == strokes
    assert not list((out / "candidates").glob("*/policy.zip"))  # the others only held still
    for p in sel["policies"]:  # a trained finalist, or None: that stroke holds still
        assert p is None or (p.endswith("train/policy.zip") and (out / p).is_file())
    for res in (out / "candidates").glob("*/train/result.json"):  # the finalist's gate
        r = json.loads(res.read_text())
        for k in ("", "untrained_"):  # each trial kept, for paired analyses of the gate
            trials = r[f"{k}selection_trials_mm2"]
            assert len(trials) == 2 and np.mean(trials) == pytest.approx(r[f"{k}selection_mm2"])
        kept = any(p and p.startswith(str(res.parent.relative_to(out))) for p in sel["policies"])
        if kept:  # kept only where it beats its start on the nominal and selection trials
            assert r["selection_mm2"] < r["untrained_selection_mm2"]
    held = [json.loads(p.read_text())["score_mm2"]
            for p in (out / "candidates").glob("0_*/result.json")]
    if variant == "sdrlt":  # the best candidate held still, improved or kept as it was
        assert sel["best_symmetric_difference_mm2"] <= round(min(held), 3) + 1e-9
    again = multipoint.run_search(c, variant, out, "tiny_ranked", config=SMALL, workers=1,
                                  quiet=True)
    assert again["best_symmetric_difference_mm2"] == sel["best_symmetric_difference_mm2"]
    trial = multipoint.cut_with_run(c, out, variant, trials=1, seed=0, config=SMALL).trials[0]
    assert np.isfinite(trial.symmetric_difference_mm2)


def test_train_cli_trains_like_a_search_profile(tmp_path, capsys):
    """`mdrlt train --profile ranked` trains the default profile's policy (target offsets,
    gSDE, keep best); explicit options override the profile; no profile: the seed's."""
    from mdrlt.cli import main
    from mdrlt.registry import PROFILES
    assert TrainConfig().iterations == PROFILES["paper"].iterations  # the help text's claim
    assert TrainConfig().batch == PROFILES["paper"].batch
    assert TrainConfig().step_size == PROFILES["paper"].step_size
    out = tmp_path / "t"
    assert main(["train", "H", "--pinch", "60", "50", "--profile", "ranked", "--iterations",
                 "1", "--batch", "40", "--out", str(out), "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    cfg = json.loads((out / "config.json").read_text())
    assert cfg["task"]["offset_mm"] == 8.0 and not cfg["task"]["discrete"]
    assert cfg["train"]["use_sde"] and cfg["train"]["keep"] == "best"
    assert cfg["train"]["iterations"] == 1 and summary["iterations"] == 1
    assert (out / "nominal_scores.json").is_file()


def test_a_finalist_keeps_its_policy_only_where_it_beats_its_start_on_both():
    from mdrlt.search.jobs import beats_start
    start = dict(score_mm2=100.0, unstable=False)
    better = dict(score_mm2=90.0, unstable=False)
    assert beats_start(better, start)  # no selection trials: the nominal episode decides
    assert beats_start({**better, "selection_mm2": 95.0, "untrained_selection_mm2": 99.0}, start)
    assert not beats_start({**better, "selection_mm2": 99.5, "untrained_selection_mm2": 99.0},
                            start)  # better on the training sheet only: not kept
    assert not beats_start(dict(score_mm2=101.0, unstable=False), start)
    assert not beats_start(dict(score_mm2=1.0, unstable=True), start)


def test_a_fine_tuned_finalist_and_its_start_must_also_beat_holding_still():
    from mdrlt.search.jobs import cuts_with
    start = dict(score_mm2=100.0, unstable=False)
    fine = dict(score_mm2=90.0, unstable=False, selection_mm2=95.0, untrained_selection_mm2=99.0)
    assert cuts_with(fine, start) == "trained"  # a still start: holding still is the start
    assert cuts_with({**fine, "still_selection_mm2": 96.0}, start) == "trained"
    assert cuts_with({**fine, "still_selection_mm2": 94.0}, start) == "still"
    refused = {**fine, "selection_mm2": 99.5}  # worse than the shared policy it started from
    assert cuts_with(refused, start) == "start"
    assert cuts_with({**refused, "still_selection_mm2": 99.2}, start) == "start"
    assert cuts_with({**refused, "still_selection_mm2": 98.0}, start) == "still"
    assert cuts_with(dict(score_mm2=101.0, unstable=False), start) == "start"  # nominal only


def test_a_finalist_that_cuts_worse_than_holding_still_is_refused(tmp_path, monkeypatch):
    """The gate on a real policy: a finalist whose "trained" policy pushes the gripper the
    full 8 mm off its pinch point is scored, loses to holding still, and its stroke holds still."""
    import torch

    from mdrlt.contours import load_contour
    from mdrlt.search import jobs, multipoint
    real_train = jobs.train_policy

    def train_a_push(contour, task, cfg, out, **kw):
        summary = real_train(contour, task, replace(cfg, keep="last"), out, **kw)
        model = jobs.load_policy(out)
        with torch.no_grad():  # the most likely action: the far corner of the offset box
            model.policy.action_net.weight.zero_()
            model.policy.action_net.bias.fill_(1.0)
        model.save(Path(out) / "policy.zip")
        return summary

    monkeypatch.setattr(jobs, "train_policy", train_a_push)
    prof = multipoint.SearchProfile(m_two=3, m_more=2, sdrlt_candidates=3, iterations=1,
                                    batch=40, max_combinations=4, discrete=False, offset_mm=8.0,
                                    log_std_init=-1.5, finalists=1, selection_trials=2)
    monkeypatch.setitem(multipoint.PROFILES, "tiny_push", prof)
    out = tmp_path / "run"
    sel = multipoint.run_search(load_contour("H"), "sdrlt", out, "tiny_push", config=SMALL,
                                workers=1, quiet=True)
    trained, = [json.loads(p.read_text()) for p in out.glob("candidates/*/train/result.json")]
    held = json.loads((out / "candidates" / Path(trained["training"]["out"]).parent.name
                       / "result.json").read_text())
    assert not jobs.beats_start(trained, held)
    assert trained["score_mm2"] > held["score_mm2"]  # the push cut the nominal sheet worse
    assert sel["policies"] == [None]  # refused: the stroke holds its pinch point still
    assert sel["best_symmetric_difference_mm2"] == pytest.approx(held["score_mm2"], abs=1e-3)
