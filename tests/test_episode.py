"""Episodes and baselines: scores respond to physics and tension, seeds reproduce."""

from dataclasses import replace

import numpy as np
import pytest

from mdrlt.config import Config, SheetConfig, TrialVariation
from mdrlt.contours import get_testbed, load_contour, split_segments
from mdrlt.episode import CutPlan, Episode
from mdrlt.methods import choose_order, evaluate, run_baseline, select_pinch
from mdrlt.plan import make_plan
from mdrlt.policies import hold_still
from mdrlt.sim.simulator import CuttingSim

SMALL = Config(sheet=SheetConfig(vertices=(13, 13)))
NOMINAL = replace(Config(), variation=TrialVariation.none())


def natural_plan(contour):
    return CutPlan(tuple(range(len(split_segments(contour)))), False)


def test_same_seed_same_numbers_and_trials_differ():
    c = load_contour("H")
    plan = natural_plan(c)
    a = Episode(c, plan, SMALL, seed=3, trial=1).run().summary()
    b = Episode(c, plan, SMALL, seed=3, trial=1).run().summary()
    d = Episode(c, plan, SMALL, seed=3, trial=2).run().summary()
    assert a == b
    assert a["symmetric_difference_mm2"] != d["symmetric_difference_mm2"]


def test_rigid_sheet_cuts_perfectly_and_gravity_raises_the_error():
    c = load_contour("A")
    plan = natural_plan(c)
    rigid = Episode(c, plan, NOMINAL.with_sheet(gravity_m_s2=0.0)).run()
    sag = Episode(c, plan, NOMINAL).run()
    assert rigid.pieces == 2 and rigid.gap_mm < 3.0  # closes to within the mesh spacing
    assert rigid.symmetric_difference_mm2 < 5.0  # of an ideal area of thousands of mm²
    assert sag.symmetric_difference_mm2 > 10 * max(rigid.symmetric_difference_mm2, 1.0)


def test_holding_a_pinch_point_beats_no_gripper_on_a_closed_contour():
    c = load_contour("A")
    plan = natural_plan(c)
    sim = CuttingSim(NOMINAL)
    ntb = Episode(c, plan, NOMINAL, sim=sim).run().symmetric_difference_mm2
    best, scored = select_pinch(c, plan, hold_still, NOMINAL, 4, seed=0, sim=sim)
    assert min(s for _, s in scored) < 0.7 * ntb


def test_order_search_keeps_the_best_plan(tmp_path, monkeypatch):
    monkeypatch.setenv("MDRLT_CACHE", str(tmp_path))
    c = load_contour("H")
    best, tried = choose_order(c, SMALL)
    assert len(tried) == 2 * np.prod(range(1, len(split_segments(c)) + 1))
    assert dict((p, s) for p, s in tried)[best] == min(s for _, s in tried)
    again, tried2 = choose_order(c, SMALL)  # from the cache
    assert again == best and tried2 == tried


def test_baseline_reports_trials_and_spread(tmp_path, monkeypatch):
    monkeypatch.setenv("MDRLT_CACHE", str(tmp_path))
    run = run_baseline(load_contour("H"), "sfp", trials=2, seed=1, config=SMALL, candidates=2)
    out = run.to_json()
    assert out["method"] == "sfp" and len(out["trials"]) == 2 and out["pinch_point"] is not None
    sd = [t["symmetric_difference_mm2"] for t in out["trials"]]
    assert out["mean_symmetric_difference_mm2"] == pytest.approx(np.mean(sd), abs=1e-3)
    assert out["std_symmetric_difference_mm2"] == pytest.approx(np.std(sd), abs=1e-3)


def test_unstable_trial_is_marked_not_raised():
    def blow_up(episode):
        if episode.index == 5:
            episode.sim.data.qvel[:] = 1e12  # an exploding state mid-cut

    c = load_contour("H")
    good, bad = (evaluate(c, natural_plan(c), ctl, SMALL, 1, 0)[0] for ctl in (None, blow_up))
    assert not good.unstable and bad.unstable
    assert np.isfinite(bad.symmetric_difference_mm2)


@pytest.mark.slow
def test_sfp_beats_ntb_on_most_of_the_testbed():
    sim = CuttingSim(NOMINAL)
    wins = 0
    for c in get_testbed().values():
        plan = natural_plan(c)
        ntb = Episode(c, plan, NOMINAL, sim=sim).run().symmetric_difference_mm2
        _, scored = select_pinch(c, plan, hold_still, NOMINAL, 6, seed=0, sim=sim)
        wins += min(s for _, s in scored) < ntb
    assert wins >= 10


def test_a_slow_regrasp_leaves_the_sheet_unheld_between_pinch_points():
    """`regrasp_s`: between two pinch points the gripper lets go for that long (the sheet
    sags, time passes); a plan that keeps one pinch point never regrasps; 0 is not recorded."""
    c = load_contour("A")
    n = len(split_segments(c))
    slow = replace(SMALL, cut=replace(SMALL.cut, regrasp_s=0.5))
    two = CutPlan(tuple(range(n)), False, (), ((30.0, 50.0), (70.0, 50.0)))
    held = []

    def watch(ep):  # the gripper's hold at the first point of every stroke
        if ep.index == 0:
            held.append((ep.stroke, ep.grasp_point_mm is not None, ep.sim.data.time))

    instant = replace(SMALL, cut=replace(SMALL.cut, regrasp_s=0.0))
    at_once, slowly = (Episode(c, two, cfg, seed=1, trial=2) for cfg in (instant, slow))
    a = at_once.run(watch).summary()
    t_fast = [t for s, _, t in held if s == 1]
    held.clear()
    b = slowly.run(watch).summary()
    t_slow = [t for s, h, t in held if s == 1 and h]
    assert t_slow[0] - t_fast[0] == pytest.approx(0.5)  # it waited, then grasped again
    assert a != b  # the sheet hung free meanwhile
    one = two.with_pinch((30.0, 50.0))
    assert Episode(c, one, instant, seed=1, trial=2).run().summary() == \
        Episode(c, one, slow, seed=1, trial=2).run().summary()
    # 0, what runs recorded before the field existed had, is not recorded; the default 0.4 is
    assert "regrasp_s" not in instant.to_dict()["cut"] and slow.to_dict()["cut"]["regrasp_s"] == 0.5
    assert SMALL.cut.regrasp_s == 0.4 and SMALL.to_dict()["cut"]["regrasp_s"] == 0.4


def test_a_kept_pinch_point_never_lets_go_between_strokes():
    """Equal pinch points of consecutive strokes: no regrasp, so the regrasp time does not
    change the cut (`keep_pinch`); different ones let go for `regrasp_s`."""
    c = load_contour("H")
    p, q = (50.0, 30.0), (30.0, 70.0)
    def cut(pinches, regrasp):
        cfg = replace(SMALL, cut=replace(SMALL.cut, regrasp_s=regrasp)).nominal()
        plan = make_plan(c, pinch_points=pinches)
        return Episode(c, plan, cfg, seed=0, trial=0).run().symmetric_difference_mm2
    assert cut([p, p], 0.4) == cut([p, p], 0.0)
    assert cut([p, q], 0.4) != cut([p, q], 0.0)
