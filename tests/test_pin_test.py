"""MDRLT-2's pin test (`SearchProfile.choose_pins`): the setup phase welds only the fixed pins
that a nominal NTB cut scores best with; where it keeps none, MDRLT-2 is MDRLT-1."""

import json
from dataclasses import replace

from mdrlt import experiments, methods, registry
from mdrlt.contours import joint_points, load_contour, split_segments
from mdrlt.episode import CutPlan, Episode
from mdrlt.registry import method_cost
from mdrlt.search import multipoint
from mdrlt.search.candidates import fixed_pins
from mdrlt.sim.simulator import CuttingSim
from tests.test_search import SMALL, TINY

CHOOSE = replace(TINY, choose_pins=True)


def _pins_mm(contour, sim):
    return [sim.mesh.rest_mm[v].tolist()
            for v in fixed_pins(contour, joint_points(contour, split_segments(contour)), sim.mesh)]


def test_the_test_cuts_every_subset_once_keeps_the_best_and_caches_it(tmp_path, monkeypatch):
    monkeypatch.setenv("MDRLT_CACHE", str(tmp_path / "cache"))
    a, sim = load_contour("A"), CuttingSim(SMALL.nominal())
    plan, _ = methods.choose_order(a, SMALL)
    pins = _pins_mm(a, sim)
    keep, tried = methods.choose_pins(a, plan, pins, SMALL, sim)
    assert len(pins) == 2 and [s for s, _ in tried] == [(), (0,), (1,), (0, 1)]
    for sub, score in tried[::3]:  # each score is the nominal NTB cut with those pins
        pinned = CutPlan(plan.order, plan.reverse, tuple(tuple(pins[i]) for i in sub))
        assert Episode(a, pinned, SMALL.nominal(), sim=sim).run().symmetric_difference_mm2 == score
    assert dict(tried)[keep] == min(s for _, s in tried)
    assert len({s for _, s in tried}) > 1  # a pin changes the cut

    def no_cut(*a, **k):
        raise AssertionError("cut again")
    monkeypatch.setattr(methods, "Episode", no_cut)
    assert methods.choose_pins(a, plan, pins, SMALL, sim) == (keep, tried)  # from the cache


def test_ties_keep_more_pins(tmp_path, monkeypatch):
    """Scores by subset: () 5, (0,) 3, (1,) 4, (0, 1) 3: both pins, not pin 0 alone."""
    monkeypatch.setenv("MDRLT_CACHE", str(tmp_path / "cache"))
    scores = {(): 5.0, ((1.0, 1.0),): 3.0, ((2.0, 2.0),): 4.0, ((1.0, 1.0), (2.0, 2.0)): 3.0}

    class Fake:
        def __init__(self, contour, plan, config, sim):
            self.pins = plan.fixed_pins

        def run(self):
            return type("R", (), dict(symmetric_difference_mm2=scores[self.pins],
                                      unstable=False))()
    monkeypatch.setattr(methods, "Episode", Fake)
    keep, _ = methods.choose_pins(load_contour("A"), CutPlan((0, 1), False),
                                  [(1.0, 1.0), (2.0, 2.0)], SMALL, sim=object())
    assert keep == (0, 1)


def test_the_search_welds_what_the_test_keeps_and_records_it(tmp_path, monkeypatch):
    monkeypatch.setenv("MDRLT_CACHE", str(tmp_path / "cache"))
    h = load_contour("H")
    every = multipoint.plan_search(h, "mdrlt2", TINY, 0, SMALL)
    assert len(every["fixed_pins"]) == 1 and "pin_test" not in every  # no test: every pin
    man = multipoint.plan_search(h, "mdrlt2", CHOOSE, 0, SMALL)
    test = man["pin_test"]
    assert [s for s, _ in test["ntb_mm2"]] == [[], [0]]
    assert man["fixed_pins"] == [every["fixed_pins"][i] for i in test["kept"]]
    assert "pin_test" not in multipoint.plan_search(h, "mdrlt1", CHOOSE, 0, SMALL)
    # the dry run's bound counts the test's cuts: 2^1 for H's one joint
    assert method_cost(h, "mdrlt2", 0, 0, CHOOSE)["episodes"] == \
        method_cost(h, "mdrlt2", 0, 0, TINY)["episodes"] + 2


def test_where_the_test_keeps_no_pin_mdrlt2_repeats_mdrlt1(tmp_path, monkeypatch):
    """Forced to keep none, MDRLT-2 takes MDRLT-1's results (no search of its own), with the
    test recorded; the baselines and MDRLT-1 of a run without the test are reused, MDRLT-2
    is not."""
    monkeypatch.setitem(multipoint.PROFILES, "tiny", TINY)
    monkeypatch.setitem(multipoint.PROFILES, "tiny_pins", CHOOSE)
    for name in ("tiny", "tiny_pins"):
        monkeypatch.setitem(registry.BASELINE_CANDIDATES, name, 2)
    monkeypatch.setenv("MDRLT_CACHE", str(tmp_path / "cache"))
    monkeypatch.setattr(experiments, "_PIN_TESTS", {})
    monkeypatch.setattr(multipoint, "choose_pins", lambda *a, **k: ((), [((), 1.0), ((0,), 2.0)]))
    h = [load_contour("H")]
    kw = dict(methods=("ntb", "mdrlt1", "mdrlt2"), trials=2, workers=1, config=SMALL, quiet=True)
    old, new = tmp_path / "old", tmp_path / "new"
    experiments.reproduce(h, old, profile="tiny", **kw)
    assert experiments.repeats_mdrlt1(h[0], "mdrlt2", "tiny_pins", SMALL)
    assert not experiments.repeats_mdrlt1(h[0], "mdrlt2", "tiny", SMALL)
    experiments.reproduce(h, new, profile="tiny_pins", reuse=[old], **kw)
    got = {m: json.loads(experiments.method_path(new, "H", m).read_text())
           for m in kw["methods"]}
    assert got["ntb"]["reused_from"] == got["mdrlt1"]["reused_from"] == str(old)
    two = got["mdrlt2"]
    assert two["same_as"] == "mdrlt1" and two["trials"] == got["mdrlt1"]["trials"]
    assert two["pin_test"] == {"kept": [], "ntb_mm2": [[[], 1.0], [[0], 2.0]]}
    assert not experiments.search_path(new, "H", "mdrlt2").exists()
    old_two = json.loads(experiments.method_path(old, "H", "mdrlt2").read_text())
    assert old_two["fixed_pins"] and "same_as" not in old_two  # not taken from the pinned run


def test_an_idle_worker_leaves_an_mdrlt2_without_pins_to_mdrlt1s_result(tmp_path, monkeypatch):
    """Once the contour's NTB is done the helper asks the pin test: kept none, so MDRLT-2 has
    no search to help with; it runs MDRLT-1 only, and the owner writes MDRLT-2 as its twin."""
    monkeypatch.setenv("MDRLT_CACHE", str(tmp_path / "cache"))
    monkeypatch.setattr(experiments, "_PIN_TESTS", {})
    monkeypatch.setattr(multipoint, "choose_pins", lambda *a, **k: ((), [((), 1.0), ((0,), 2.0)]))
    job = experiments.ContourJob(load_contour("H"), ("ntb", "mdrlt1", "mdrlt2"), tmp_path / "r",
                                 2, 0, CHOOSE, 2, SMALL)
    experiments._run(job, "ntb")
    assert experiments.help_contours([job], quiet=True, poll_s=0.01) == [("H", "mdrlt1")]
    got = experiments.run_contour(job, quiet=True, shared=True)
    assert got["mdrlt2"]["same_as"] == "mdrlt1" and got["mdrlt2"]["trials"] == got["mdrlt1"]["trials"]
