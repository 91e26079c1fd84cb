"""A tiny reproduction writes consistent outputs and resumes without redoing work."""

import csv
import json
import time
from dataclasses import replace

import numpy as np
import pytest
from PIL import Image

from mdrlt import experiments, registry
from mdrlt.contours import load_contour
from mdrlt.errors import MdrltError
from mdrlt.search import multipoint
from tests.test_search import SMALL, TINY


def test_tiny_reproduction_writes_consistent_outputs_and_resumes(tmp_path, monkeypatch):
    monkeypatch.setitem(multipoint.PROFILES, "tiny", TINY)
    monkeypatch.setitem(registry.BASELINE_CANDIDATES, "tiny", 2)
    monkeypatch.setenv("MDRLT_CACHE", str(tmp_path / "cache"))
    contours = [load_contour("H"), load_contour("K")]
    out = tmp_path / "repro"
    kw = dict(trials=2, profile="tiny", workers=1, config=SMALL, quiet=True)
    summary = experiments.reproduce(contours, out, **kw)
    for f in ("table1.csv", "table1.md", "fig8.png", "fig9.png", "summary.json"):
        assert (out / f).stat().st_size > 100, f

    with open(out / "table1.csv") as f:
        rows = list(csv.DictReader(f))
    saved = json.loads((out / "summary.json").read_text())
    assert saved == json.loads(json.dumps(summary))
    recorded = json.loads((out / "contours" / "H" / "settings.json").read_text())["versions"]
    assert recorded["cpu"] and recorded["cpu"] == multipoint.cpu_model()  # results depend on it
    for f in (out / "contours").glob("*/*.json"):  # each method's seconds and CPU seconds
        if f.name != "settings.json":
            res = json.loads(f.read_text())
            assert res["wall_s"] > 0 and res["cpu_s"] > 0, f
    for name in ("H", "K"):
        for m in experiments.METHODS:
            trials = [float(r["symmetric_difference_mm2"]) for r in rows
                      if r["contour"] == name and r["method"] == m and r["trial"] != "mean"]
            mean = [float(r["symmetric_difference_mm2"]) for r in rows
                    if r["contour"] == name and r["method"] == m and r["trial"] == "mean"]
            assert len(trials) == 2
            assert np.isclose(np.mean(trials), mean[0], atol=1e-3)
            assert np.isclose(saved["contours"][name][m]["mean"], mean[0])
    for fig, key in (("fig8.png", "mean_improvement_over_ntb"), ("fig9.png", "mean_spread_mm2")):
        plotted = json.loads(Image.open(out / fig).text["Description"])
        for m in experiments.METHODS:
            assert np.isclose(plotted[m][0], saved["overall"][m][key])
    imp = [saved["contours"][n]["sfp"]["improvement_over_ntb"] for n in ("H", "K")]
    assert np.isclose(saved["overall"]["sfp"]["mean_improvement_over_ntb"], np.mean(imp), atol=1e-4)
    assert "**" in (out / "table1.md").read_text()

    stamps = {p: p.stat().st_mtime_ns for p in out.glob("contours/*/*.json")}
    t0 = time.perf_counter()
    again = experiments.reproduce(contours, out, **kw)
    assert time.perf_counter() - t0 < 10  # nothing recomputed
    assert all(p.stat().st_mtime_ns == t for p, t in stamps.items())
    assert again == summary

    pooled = experiments.reproduce(contours, tmp_path / "pooled", **{**kw, "workers": 2})
    assert pooled == summary  # a worker per contour: the same results as one process
    for f in (tmp_path / "pooled" / "contours").glob("*/*.json"):
        if f.name != "settings.json":  # timed in the worker that ran it
            assert json.loads(f.read_text())["cpu_s"] > 0, f


def _tiny_job(out, contour, methods, monkeypatch, tmp_path):
    monkeypatch.setitem(multipoint.PROFILES, "tiny", TINY)
    monkeypatch.setitem(registry.BASELINE_CANDIDATES, "tiny", 2)
    monkeypatch.setenv("MDRLT_CACHE", str(tmp_path / "cache"))
    return experiments.ContourJob(contour, methods, out, 2, 0, TINY, 2, SMALL)


def test_an_idle_worker_runs_the_learned_methods_that_no_worker_started(tmp_path, monkeypatch):
    methods = ("ntb", "sfp", "sdrlt", "mdrlt1")
    job = _tiny_job(tmp_path / "shared", load_contour("H"), methods, monkeypatch, tmp_path)
    ref = experiments.run_contour(replace(job, out=tmp_path / "one"), quiet=True)
    experiments._run(job, "ntb")  # the owner has chosen the cutting order
    ran = experiments.help_contours([job], quiet=True, poll_s=0.01)
    assert sorted(ran) == [("H", "mdrlt1"), ("H", "sdrlt")]  # learned methods only
    assert not experiments.method_path(job.out, "H", "sfp").exists()
    got = experiments.run_contour(job, quiet=True, shared=True)  # runs SFP, takes the rest
    for m in methods:
        assert got[m]["trials"] == ref[m]["trials"], m
    assert not list((job.out / "contours" / "H").glob(".*.lock"))
    assert experiments.help_contours([job], quiet=True) == []  # nothing left to start


def test_the_owner_runs_on_and_waits_for_a_method_that_a_helper_runs(tmp_path, monkeypatch):
    """A helper holds MDRLT-1: the contour's own worker runs MDRLT-2 meanwhile (H has joint
    areas, so it has its own search), then waits for MDRLT-1's result instead of running it."""
    import threading
    from mdrlt.rundir import clear_locks, lock, write_json
    job = _tiny_job(tmp_path / "shared", load_contour("H"), ("ntb", "mdrlt1", "mdrlt2"),
                    monkeypatch, tmp_path)
    path = experiments.method_path(job.out, "H", "mdrlt1")
    assert lock(path) and not lock(path)  # a helper holds MDRLT-1
    got = {}
    owner = threading.Thread(target=lambda: got.update(
        experiments.run_contour(job, quiet=True, shared=True, poll_s=0.02)))
    owner.start()
    t0 = time.perf_counter()
    while not experiments.method_path(job.out, "H", "mdrlt2").exists():
        assert owner.is_alive() and time.perf_counter() - t0 < 600
        time.sleep(0.05)
    time.sleep(0.3)
    assert owner.is_alive()  # MDRLT-2 done, waiting for MDRLT-1
    write_json(path, {"method": "mdrlt1", "trials": ["the helper's"]})
    owner.join(30)
    assert got["mdrlt1"]["trials"] == ["the helper's"]
    assert got["mdrlt2"]["fixed_pins"] and len(got["mdrlt2"]["trials"]) == 2
    assert not experiments.search_path(job.out, "H", "mdrlt1").exists()  # not run twice
    clear_locks(path.parent)  # what a stopped run leaves, the next clears
    assert lock(path)


def test_reproduce_runs_on_a_folder_of_berkeley_npz_files(tmp_path, monkeypatch):
    import shutil
    from pathlib import Path

    anchors = Path(__file__).parents[2] / "shared" / "anchor-contours"
    if not anchors.is_dir():
        pytest.skip("../shared/anchor-contours is not here")
    assert len(experiments.resolve_contours([str(anchors)])) == 14
    folder = tmp_path / "npz"
    folder.mkdir()
    for name in ("pts_3.npz", "pts_21.npz"):  # a closed and an open contour
        shutil.copy(anchors / name, folder / name)
    monkeypatch.setitem(multipoint.PROFILES, "tiny", TINY)
    monkeypatch.setitem(registry.BASELINE_CANDIDATES, "tiny", 2)
    monkeypatch.setenv("MDRLT_CACHE", str(tmp_path / "cache"))
    contours = experiments.resolve_contours([str(folder)])
    s = experiments.reproduce(contours, tmp_path / "out", methods=("ntb", "sfp"), trials=1,
                              profile="tiny", config=SMALL, quiet=True)
    assert set(s["contours"]) == {"pts_21", "pts_3"} and (tmp_path / "out" / "fig8.png").exists()


def test_best_on_counts_every_method_that_ties_for_the_lowest_mean():
    """On a one-segment contour MDRLT-1 and MDRLT-2 are the same search: both are best there."""
    from mdrlt.experiments import summarize

    def run(*scores):
        return dict(trials=[dict(symmetric_difference_mm2=s, unstable=False) for s in scores],
                    mean_symmetric_difference_mm2=float(np.mean(scores)),
                    std_symmetric_difference_mm2=float(np.std(scores)))
    results = {"one": dict(ntb=run(9, 9), sfp=run(5, 5), mdrlt1=run(3, 4), mdrlt2=run(4, 3)),
               "two": dict(ntb=run(9, 9), sfp=run(5, 5), mdrlt1=run(6, 6), mdrlt2=run(4, 4))}
    out = summarize(results, ["ntb", "sfp", "mdrlt1", "mdrlt2"], {})
    assert {m: out["overall"][m]["best_on"] for m in out["methods"]} == \
        dict(ntb=0, sfp=0, mdrlt1=1, mdrlt2=2)
    assert out["contours"]["one"]["best"] == "mdrlt1"  # the first listed


def test_dry_run_prints_the_work_and_writes_nothing(tmp_path, capsys, monkeypatch):
    from mdrlt.cli import main
    from mdrlt.registry import PROFILES
    monkeypatch.setenv("MDRLT_CACHE", str(tmp_path / "cache"))
    out = tmp_path / "repro"
    assert main(["reproduce", "--contours", "H", "K", "--profile", "paper", "--trials", "3",
                 "--methods", "sfp", "sdrlt", "--dry-run", "--out", str(out)]) == 0
    cost = json.loads(capsys.readouterr().out)
    assert not out.exists() and not (tmp_path / "cache").exists()
    n = PROFILES["paper"].sdrlt_candidates
    assert cost["methods"]["sdrlt"]["policies"] == 2 * n
    assert cost["methods"]["sdrlt"]["steps"] == 2 * n * 20 * 500
    assert cost["methods"]["ntb"] == dict(episodes=6, policies=0, steps=0)
    assert cost["policies"] == 2 * n and cost["order_search_episodes"] > 0
    h, k = cost["per_contour"]["H"], cost["per_contour"]["K"]  # each contour's share
    assert h["policies"] == k["policies"] == n and h["segments"] >= 1
    assert h["episodes"] + k["episodes"] == cost["episodes"]  # order searches included


def test_mdrlt2_without_joint_areas_is_mdrlt1_and_is_not_searched_again(tmp_path, monkeypatch):
    """No joint area, no fixed pin: MDRLT-2's file repeats MDRLT-1's, and its own search (run
    here to check) would cut exactly the same trials."""
    from mdrlt.contours import Contour, split_segments
    monkeypatch.setitem(multipoint.PROFILES, "tiny", TINY)
    monkeypatch.setitem(registry.BASELINE_CANDIDATES, "tiny", 2)
    monkeypatch.setenv("MDRLT_CACHE", str(tmp_path / "cache"))
    x = np.linspace(0.0, 100.0, 51)
    arc = Contour("arc", np.c_[x, 40.0 + 0.002 * (x - 50.0) ** 2], closed=False)
    assert len(split_segments(arc)) == 1
    out = tmp_path / "repro"
    experiments.reproduce([arc], out, methods=("ntb", "mdrlt1", "mdrlt2"), trials=2,
                          profile="tiny", workers=1, config=SMALL, quiet=True)
    one, two = (json.loads((out / "contours" / "arc" / f"{m}.json").read_text())
                for m in ("mdrlt1", "mdrlt2"))
    assert two["same_as"] == "mdrlt1" and two["method"] == "mdrlt2"
    assert two["trials"] == one["trials"] and two["fixed_pins"] == []
    assert not (out / "contours" / "arc" / "search_mdrlt2").exists()
    own = tmp_path / "own"
    multipoint.run_search(arc, "mdrlt2", own, "tiny", seed=0, config=SMALL, workers=1, quiet=True)
    run = multipoint.cut_with_run(arc, own, "mdrlt2", 2, 0, SMALL)
    assert run.to_json()["trials"] == one["trials"]
    assert not experiments.has_joint_areas(arc) and experiments.has_joint_areas(load_contour("H"))
    assert run.to_json()["fixed_pins"] == []  # its own setup phase pinned nothing either
    # nothing to run: the work estimate (and `--dry-run`) counts MDRLT-2 here as free
    assert not experiments.reproduce_cost(arc, "mdrlt2", 2, 2, "tiny")
    assert experiments.reproduce_cost(arc, "mdrlt1", 2, 2, "tiny")["policies"] > 0


def test_results_that_a_regrasp_cannot_change_are_reused_from_a_run_without_it(
        tmp_path, monkeypatch):
    """`reuse`: SDRLT and the baselines hold one pinch point (or none), so a run that differs
    only in the regrasp time holds their results: they are copied, with their search, and equal
    a fresh run's. MDRLT-1 regrasps, but each of its candidates holds one pinch point: it takes
    their trained policies and runs only its evaluation phase, equal to a fresh search. Other
    settings are not reused."""
    from dataclasses import replace
    from functools import partial

    from mdrlt.registry import CANDIDATES_IGNORE
    monkeypatch.setitem(multipoint.PROFILES, "tiny", TINY)
    monkeypatch.setitem(registry.BASELINE_CANDIDATES, "tiny", 2)
    monkeypatch.setenv("MDRLT_CACHE", str(tmp_path / "cache"))
    h, methods = [load_contour("H")], ("ntb", "sfp", "sdrlt", "mdrlt1")
    instant = replace(SMALL, cut=replace(SMALL.cut, regrasp_s=0.0))
    kw = dict(methods=methods, trials=2, profile="tiny", workers=1, quiet=True)
    old, new, fresh = tmp_path / "old", tmp_path / "new", tmp_path / "fresh"
    experiments.reproduce(h, old, config=instant, **kw)
    # the estimate knows: nothing to run for a copied result, no training on copied candidates
    mine = experiments.run_settings(h[0], 2, 0, "tiny", SMALL)
    cost = partial(experiments.reproduce_cost, h[0], trials=2, candidates=2, profile="tiny",
                   settings=mine)
    assert not cost("sdrlt", reuse=[old]) and cost("sdrlt")["policies"] > 0
    assert cost("mdrlt1", reuse=[old])["policies"] == 0 < cost("mdrlt1")["policies"]
    assert 2 < cost("mdrlt1", reuse=[old])["episodes"] < cost("mdrlt1")["episodes"]
    experiments.reproduce(h, new, config=SMALL, reuse=[old], **kw)
    experiments.reproduce(h, fresh, config=SMALL, **kw)
    for m in methods:
        got, ran = (json.loads(experiments.method_path(f, "H", m).read_text()) for f in (new, fresh))
        key = "candidates_from" if m == "mdrlt1" else "reused_from"
        assert got[key] == str(old) and key not in ran, m
        assert got["trials"] == ran["trials"] and got["pinch_points"] == ran["pinch_points"], m
    assert "reused_from" not in json.loads(
        experiments.method_path(new, "H", "mdrlt1").read_text())
    assert (experiments.search_path(new, "H", "sdrlt") / "selection.json").exists()
    sel = json.loads((experiments.search_path(new, "H", "mdrlt1") / "selection.json").read_text())
    assert sel["resumed_candidates"] == sel["candidates_scored"] > 0  # none trained again
    assert sel["combinations_evaluated"] > 0

    recorded, settings = (json.loads((f / "contours" / "H" / "settings.json").read_text())
                          for f in (old, new))
    assert experiments.reusable("sdrlt", recorded, settings)
    assert not experiments.reusable("mdrlt1", recorded, settings)  # it regrasps
    assert experiments.reusable("mdrlt1", recorded, settings, CANDIDATES_IGNORE)
    assert not experiments.reusable("sfp", dict(recorded, trials=3), settings)
    # REPRODUCTION.md's commands: the reused folder's first, then the reusing one's
    import sys
    from pathlib import Path
    sys.path.insert(0, str(Path(__file__).parents[1] / "scripts"))
    import write_reproduction
    head = ("mdrlt reproduce --contours H --profile tiny --trials 2 --seed 0 --methods sfp "
            "sdrlt mdrlt1")
    assert write_reproduction.command(new).splitlines() == [
        f"{head} --regrasp-s 0 --out {old}", f"{head} --reuse {old} --out {new}"]
    # a folder reused twice over (directly, and by a folder it reused) is made once
    assert write_reproduction._once(["a\nb", "b\nc"]) == "a\nb\nc"
    # each table says which MuJoCo and CPU made it (the learned results depend on both)
    import mujoco
    assert write_reproduction.made_with(new) == \
        f", on MuJoCo {mujoco.__version__} ({multipoint.cpu_model()})"


def test_a_method_reuses_results_that_only_other_methods_candidate_counts_change(
        tmp_path, monkeypatch):
    """SFP and STP draw `baseline_candidates` pinch points, SDRLT `sdrlt_candidates`, NTB and
    the multi-point searches neither: a run with more single-point candidates takes NTB and
    MDRLT-1 from one with fewer (equal to a fresh run's) and runs SFP and SDRLT again."""
    more = replace(TINY, sdrlt_candidates=3)
    monkeypatch.setitem(multipoint.PROFILES, "tiny", TINY)
    monkeypatch.setitem(multipoint.PROFILES, "more", more)
    monkeypatch.setitem(registry.BASELINE_CANDIDATES, "tiny", 2)
    monkeypatch.setitem(registry.BASELINE_CANDIDATES, "more", 3)
    monkeypatch.setenv("MDRLT_CACHE", str(tmp_path / "cache"))
    h, methods = [load_contour("H")], ("ntb", "sfp", "sdrlt", "mdrlt1")
    kw = dict(trials=2, workers=1, config=SMALL, quiet=True)
    old, new, fresh = tmp_path / "old", tmp_path / "new", tmp_path / "fresh"
    experiments.reproduce(h, old, methods=methods, profile="tiny", **kw)
    experiments.reproduce(h, new, methods=methods, profile="more", reuse=[old], **kw)
    experiments.reproduce(h, fresh, methods=("ntb", "mdrlt1"), profile="more", **kw)
    for m in ("ntb", "mdrlt1"):
        got, ran = (json.loads(experiments.method_path(f, "H", m).read_text()) for f in (new, fresh))
        assert got["reused_from"] == str(old) and "reused_from" not in ran, m
        assert got["trials"] == ran["trials"] and got["pinch_points"] == ran["pinch_points"], m
    for m in ("sfp", "sdrlt"):
        assert "reused_from" not in json.loads(experiments.method_path(new, "H", m).read_text())
    scored = [json.loads((experiments.search_path(f, "H", "sdrlt") / "selection.json")
                         .read_text())["candidates_scored"] for f in (old, new)]
    assert scored == [2, 3]


def test_write_reproduction_refuses_a_folder_without_a_finished_summary(tmp_path):
    import sys
    from pathlib import Path


    sys.path.insert(0, str(Path(__file__).parents[1] / "scripts"))
    import write_reproduction
    (tmp_path / "summary.json").write_text("{}")
    for folder in (tmp_path, tmp_path / "missing"):
        with pytest.raises(MdrltError, match="not a finished `mdrlt reproduce` folder"):
            write_reproduction.command(folder)


def test_running_time_sums_the_sittings_and_leaves_out_the_pauses(tmp_path, monkeypatch):
    import os
    import sys
    from pathlib import Path


    sys.path.insert(0, str(Path(__file__).parents[1] / "scripts"))
    import running_time
    monkeypatch.setenv("MDRLT_CACHE", str(tmp_path / "cache"))
    out = tmp_path / "r"
    experiments.reproduce([load_contour("H"), load_contour("K")], out, methods=("ntb", "sfp"),
                          trials=1, config=SMALL, profile="quick", workers=1, quiet=True)
    # as if H ran 100-160 s, a stop, then K 1000-1030 s and the summary at 1040 s
    for name, t in (("H", 160), ("K", 1030)):
        for p in (out / "contours" / name).rglob("*"):
            os.utime(p, (t, t))
    for p in out.glob("*.*"):  # the tables, figures and summary.json
        os.utime(p, (1040, 1040))
    got = running_time.sittings(out, [100.0, 1000.0])
    assert [s["seconds"] for s in got["sittings"]] == [60.0, 40.0]
    assert [s["results"] for s in got["sittings"]] == [2, 2]
    assert got["running_s"] == 100.0 and got["span_s"] == 940.0 and got["finished"]
    with pytest.raises(MdrltError, match="predates the first start"):
        running_time.sittings(out, [500.0])


def test_a_profile_changed_since_a_run_is_named_by_the_one_that_runs_as_it_did():
    """`residual` before `keep_pinch` is today's `regrasp`: REPRODUCTION.md's commands name
    that, and a keeping run reuses its baselines, SDRLT and trained candidates."""
    import sys
    from pathlib import Path
    sys.path.insert(0, str(Path(__file__).parents[1] / "scripts"))
    import write_reproduction
    from mdrlt.registry import CANDIDATES_IGNORE
    before = dict(experiments.profile_settings("regrasp"), name="residual")
    now = experiments.profile_settings("residual")
    assert write_reproduction.profile_name(before) == "regrasp"
    assert write_reproduction.profile_name(now) == "residual"
    old, new = {"profile": before}, {"profile": now}
    assert all(experiments.reusable(m, old, new) for m in ("ntb", "sfp", "stp", "sdrlt"))
    assert not experiments.reusable("mdrlt2", old, new)  # it may keep a pinch point now
    assert experiments.reusable("mdrlt2", old, new, CANDIDATES_IGNORE)
    assert not experiments.reusable("sfp", {"profile": experiments.profile_settings("quick")}, new)


def test_keep_check_counts_kept_strokes_and_compares_the_shared_combinations(tmp_path):
    import sys
    from pathlib import Path
    sys.path.insert(0, str(Path(__file__).parents[1] / "scripts"))
    import keep_check

    def folder(name, kept, combos):
        run = experiments.search_path(tmp_path / name, "A", "mdrlt2")
        (run / "combinations").mkdir(parents=True)
        (run / "selection.json").write_text(json.dumps(dict(
            combinations_evaluated=len(combos), kept_pinch=kept)))
        for key, score in combos.items():
            (run / "combinations" / f"{key}.json").write_text(json.dumps(
                dict(symmetric_difference_mm2=score)))
        return tmp_path / name

    old = folder("old", [False, False], {"00-00": 5.0, "00-01": 4.0})
    new = folder("new", [False, True], {"00-00": 5.0, "00-01": 4.5, "00-kk": 3.0})
    got = keep_check.check(new, old)
    assert got["combinations"] == {"mdrlt1": 0, "mdrlt2": 3} and got["kept"]["mdrlt2"] == {"A": ".k"}
    assert (got["same_combinations"], got["different_combinations"], got["only_here"]) == (1, 1, 1)
    assert keep_check.check(old)["kept"] == {"mdrlt1": {}, "mdrlt2": {}}
    with pytest.raises(MdrltError, match="not a `mdrlt reproduce` folder"):
        keep_check.searches(tmp_path / "nothing")


def test_all_but_sdrlt_are_reused_from_a_run_without_pull_paths(tmp_path, monkeypatch):
    """Only SDRLT's finalists search a pull path: a profile that adds them takes the other
    methods from a run without (`registry.PATH_SETTINGS`); SDRLT's search runs again."""
    from mdrlt.registry import PathSearch
    targets = replace(TINY, discrete=False, offset_mm=8.0)  # a path needs target offsets
    monkeypatch.setitem(multipoint.PROFILES, "tiny", targets)
    monkeypatch.setitem(multipoint.PROFILES, "tiny_path", replace(targets, base_path=PathSearch()))
    for name in ("tiny", "tiny_path"):
        monkeypatch.setitem(registry.BASELINE_CANDIDATES, name, 2)
    monkeypatch.setenv("MDRLT_CACHE", str(tmp_path / "cache"))
    old, new = tmp_path / "old", tmp_path / "new"
    kw = dict(trials=1, workers=1, config=SMALL, quiet=True,
              methods=("ntb", "sfp", "stp", "mdrlt1"))
    experiments.reproduce([load_contour("H")], old, profile="tiny", **kw)
    experiments.reproduce([load_contour("H")], new, profile="tiny_path", reuse=[old], **kw)
    for m in ("ntb", "sfp", "stp", "mdrlt1"):
        assert json.loads(experiments.method_path(new, "H", m).read_text())["reused_from"] \
            == str(old), m
    theirs, mine = (json.loads((f / "contours" / "H" / "settings.json").read_text())
                    for f in (old, new))
    assert experiments.reusable("sfp", theirs, mine) and \
        not experiments.reusable("sdrlt", theirs, mine)
