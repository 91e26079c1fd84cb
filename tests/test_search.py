"""MDRLT search: candidate rules, evaluation and final phases, resuming after SIGKILL, Ray."""

import json
import os
import signal
import subprocess
import sys
import time
from dataclasses import replace

import numpy as np
import pytest

from mdrlt.config import Config, SheetConfig
from mdrlt.contours import load_contour
from mdrlt.search import candidates as cands
from mdrlt.search import multipoint
from mdrlt.sim.simulator import CuttingSim

SMALL = Config(sheet=SheetConfig(vertices=(13, 13)))
TINY = multipoint.SearchProfile(m_two=3, m_more=2, sdrlt_candidates=2, iterations=1, batch=60,
                                max_combinations=4)


def test_local_candidates_follow_distance_draw_and_neighbour_rules():
    c = load_contour("H")
    mesh = CuttingSim(Config()).mesh
    seg = np.array([[50.0, 100.0], [50.0, 50.0]])
    b, kept = cands.local_candidates(c, seg, mesh, d_mm=20.0, m=12, rng=np.random.default_rng(1))
    assert len(b) == 12 and len(set(b)) == 12
    dist = np.abs(mesh.rest_mm[b, 0] - 50.0)  # distance to the vertical segment (y >= 50)
    assert np.all(np.hypot(dist, np.clip(50 - mesh.rest_mm[b, 1], 0, None)) < 20.0)
    assert np.all(mesh.vert_body[b] > 0)  # never a pinned vertex
    nb = cands.mesh_neighbours(mesh)
    assert not any((u, v) in nb for u in kept for v in kept)
    assert kept == [v for v in b if v in kept]  # draw order kept
    assert set(b) - set(kept) and all(any((v, k) in nb for k in kept) for v in set(b) - set(kept))


def test_drop_neighbours_hand_made():
    nb = {(1, 2), (2, 1), (2, 3), (3, 2)}
    assert cands.drop_neighbours([2, 1, 3, 7], nb) == [2, 7]
    assert cands.drop_neighbours([1, 3, 2], nb) == [1, 3]


def test_fixed_pins_sit_inside_near_each_joint():
    c = load_contour("A")
    mesh = CuttingSim(Config()).mesh
    from mdrlt.contours import joint_points, split_segments
    joints = joint_points(c, split_segments(c))
    pins = cands.fixed_pins(c, joints, mesh)
    region = c.ideal_region()
    import shapely
    for j, v in zip(joints, pins):
        p = mesh.rest_mm[v]
        assert region.contains(shapely.Point(p)) and np.linalg.norm(p - j) < 15


def test_bounding_keeps_the_best_candidates_of_each_segment():
    assert cands.bound_combinations([[5, 1, 3], [2, 4]], 10) == [[0, 1, 2], [0, 1]]
    assert cands.bound_combinations([[5, 1, 3], [2, 4]], 4) == [[1, 2], [0, 1]]
    assert cands.bound_combinations([[5, 1, 3], [2, 4], [9, 0]], 1) == [[1], [0], [1]]


def test_evaluation_phase_picks_the_best_known_combination(tmp_path, monkeypatch):
    """Training and cutting replaced by known scores: the final phase must pick (1, 0)."""
    def fake_candidate(job):
        seg, idx = job.out_dir.split("/")[-1].split("_")
        return dict(score_mm2=float(idx), unstable=False, resumed=False)

    def fake_combo(job):
        key = tuple(d.split("/")[-2].split("_")[1] for d in job.policy_dirs)  # S_NN/policy.zip
        score = {("01", "00"): 1.0, ("00", "00"): 5.0, ("00", "01"): 4.0,
                 ("01", "01"): 2.0}.get(key, 7.0)
        return dict(symmetric_difference_mm2=score, unstable=False)

    monkeypatch.setattr(multipoint, "run_candidate", fake_candidate)
    monkeypatch.setattr(multipoint, "score_combination", fake_combo)
    monkeypatch.setitem(multipoint.PROFILES, "tiny", TINY)
    monkeypatch.setenv("MDRLT_CACHE", str(tmp_path / "cache"))
    sel = multipoint.run_search(load_contour("H"), "mdrlt1", tmp_path / "run", "tiny",
                                config=SMALL, workers=1, quiet=True)
    man = json.loads((tmp_path / "run" / "manifest.json").read_text())
    assert sel["best_symmetric_difference_mm2"] == 1.0
    assert sel["pinch_points"] == [man["candidates"][0][1], man["candidates"][1][0]]
    sizes = [len(c) for c in man["candidates"]]
    assert sel["combinations_evaluated"] == min(4, np.prod(sizes))
    assert sel["combinations_bounded"] == (np.prod(sizes) > 4)


def test_sdrlt_keeps_the_finalist_that_cuts_its_selection_trials_best(tmp_path, monkeypatch):
    """`sdrlt_finalists`: SDRLT trains its 3 best candidates held still (MDRLT still 1 per
    stroke) and keeps the one with the lowest selection mean, counting a refused finalist's
    holding still; with one finalist the nominal score chooses, as before."""
    trained = {0: (9.5, 20.0, 21.0), 1: (11.5, 14.0, 15.0), 2: (11.0, 18.0, 19.0)}

    def fake_candidate(job):  # held still: candidate i scores 10 + i on the nominal sheet
        i = job.index
        if job.train is None:
            return dict(index=i, score_mm2=10.0 + i, unstable=False)
        score, sel, start = trained[i]  # 1 is refused: worse than its start on the nominal
        return dict(index=i, score_mm2=score, unstable=False, selection_mm2=sel,
                    untrained_selection_mm2=start)

    monkeypatch.setattr(multipoint, "run_candidate", fake_candidate)
    monkeypatch.setenv("MDRLT_CACHE", str(tmp_path / "cache"))
    one = replace(TINY, sdrlt_candidates=4, finalists=1, selection_trials=2)
    three = replace(one, sdrlt_finalists=3)
    assert three.policies_trained("sdrlt", 2) == 3 and three.policies_trained("mdrlt1", 2) == 2
    assert "sdrlt_finalists" not in multipoint.record(one)  # runs recorded before it resume
    c = load_contour("H")
    for name, prof, pick, policy, by in (("one", one, 0, True, "nominal episode"),
                                         ("three", three, 1, False, "selection trials")):
        monkeypatch.setitem(multipoint.PROFILES, name, prof)
        sel = multipoint.run_search(c, "sdrlt", tmp_path / name, name, config=SMALL, workers=1,
                                    quiet=True)
        man = json.loads((tmp_path / name / "manifest.json").read_text())
        assert sel["pinch_points"] == [man["candidates"][0][pick]]
        assert (sel["policies"] != [None]) == policy and sel["chosen_by"] == by
        assert sel["candidates_trained"] == (3 if prof is three else 1)


def test_a_later_stroke_may_keep_the_pinch_point_it_comes_after(tmp_path, monkeypatch):
    """`keep_pinch`: one more option per later stroke, outside the bound; a kept stroke holds
    the previous pinch point (no policy), and the final phase may choose it."""
    cut = []

    def fake_combo(job):
        cut.append(job.out_path.split("/")[-1])
        kept = job.tasks[1].pinch_mm == job.tasks[0].pinch_mm and job.policy_dirs[1] is None
        return dict(symmetric_difference_mm2=0.5 if kept and "/0_01/" in
                    job.policy_dirs[0] else 3.0, unstable=False)

    monkeypatch.setattr(multipoint, "run_candidate",
                        lambda job: dict(score_mm2=float(job.index), unstable=False))
    monkeypatch.setattr(multipoint, "score_combination", fake_combo)
    keep = replace(TINY, keep_pinch=True)
    monkeypatch.setitem(multipoint.PROFILES, "tiny_keep", keep)
    monkeypatch.setenv("MDRLT_CACHE", str(tmp_path / "cache"))
    sel = multipoint.run_search(load_contour("H"), "mdrlt1", tmp_path / "run", "tiny_keep",
                                config=SMALL, workers=1, quiet=True)
    man = json.loads((tmp_path / "run" / "manifest.json").read_text())
    kept = [min(2, len(c)) for c in man["candidates"]]  # 2 x 2 fit the bound of 4
    assert sel["combinations_evaluated"] == kept[0] * (kept[1] + 1) == len(cut)
    assert sum(k.endswith("-kk.json") for k in cut) == kept[0]
    assert sel["best_symmetric_difference_mm2"] == 0.5 and sel["kept_pinch"] == [False, True]
    assert sel["pinch_points"] == [man["candidates"][0][1]] * 2
    assert sel["policies"][1] is None and sel["base_offsets_mm"][1] == [0.0, 0.0]
    assert keep.combinations(3, 2) == 2 * 3 and TINY.combinations(3, 2) == 4
    keeping, regrasp = multipoint.PROFILES["residual"], multipoint.PROFILES["regrasp"]
    assert keeping.combinations(20, 2) == 4 * 5 and keeping.combinations(10, 4) == 2 * 3 ** 3
    assert regrasp.combinations(20, 2) == regrasp.combinations(10, 4) == 16  # the bound


def test_a_kept_selection_cuts_what_its_combination_scored(tmp_path, monkeypatch):
    """Real physics: the final phase forced onto a combination that keeps stroke 1's pinch
    point; the evaluation of the selection (no regrasp, no policy on stroke 2) cuts the
    nominal sheet exactly as that combination did, and differently from regrasping."""
    prof = replace(TINY, m_two=2, finalists=1, keep_pinch=True, discrete=False, offset_mm=8.0,
                   log_std_init=-3.0, still_start=True, iterations=1, batch=40)
    monkeypatch.setitem(multipoint.PROFILES, "tiny_keep", prof)
    monkeypatch.setenv("MDRLT_CACHE", str(tmp_path / "cache"))
    scored, real = [], multipoint.score_combination

    def recording(job):
        scored.append(job.out_path)
        return real(job)

    monkeypatch.setattr(multipoint, "score_combination", recording)
    monkeypatch.setattr(multipoint, "select_best", lambda scores: next(
        i for i, p in enumerate(scored) if p.endswith("-kk.json")))
    c, out = load_contour("H"), tmp_path / "run"
    sel = multipoint.run_search(c, "mdrlt1", out, "tiny_keep", config=SMALL, workers=1,
                                quiet=True)
    assert sel["kept_pinch"] == [False, True] and sel["policies"][1] is None
    assert sel["pinch_points"][0] == sel["pinch_points"][1]
    nominal = multipoint.cut_with_run(c, out, "mdrlt1", trials=1, seed=0, config=SMALL.nominal())
    assert nominal.trials[0].symmetric_difference_mm2 == pytest.approx(
        sel["best_symmetric_difference_mm2"], abs=1e-3)
    moved = [json.loads(p.read_text())["symmetric_difference_mm2"]
             for p in (out / "combinations").glob("*.json") if "kk" not in p.name]
    assert sel["best_symmetric_difference_mm2"] not in moved  # keeping changes the cut


SCRIPT = """
import json, sys
sys.path.insert(0, {root!r})
from tests.test_search import SMALL, TINY
from mdrlt.contours import load_contour
from mdrlt.search import multipoint
multipoint.PROFILES["tiny"] = TINY
sel = multipoint.run_search(load_contour("H"), "mdrlt2", {out!r}, "tiny", seed=3, config=SMALL,
                            workers={workers}, executor={executor!r}, quiet=True)
print(json.dumps(sel))
"""


def search(out, workers=1, executor="local", cache=None):
    env = dict(os.environ, MDRLT_CACHE=str(cache or out.parent / "cache"))
    return subprocess.Popen(
        [sys.executable, "-c", SCRIPT.format(root=os.getcwd(), out=str(out), workers=workers,
                                             executor=executor)],
        stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True, env=env)


def finish(p) -> dict:
    out, _ = p.communicate(timeout=600)
    assert p.returncode == 0
    return json.loads(out.strip().splitlines()[-1])


@pytest.fixture(scope="module")
def reference_run(tmp_path_factory):
    run = tmp_path_factory.mktemp("ref") / "run"
    return run, finish(search(run))


@pytest.fixture(scope="module")
def reference(reference_run):
    return reference_run[1]


def candidate_scores(run) -> dict:
    return {f.parent.name: json.loads(f.read_text())["score_mm2"]
            for f in run.glob("candidates/*/result.json")}


def test_killed_search_resumes_without_retraining(tmp_path, reference_run):
    """A killed search keeps its finished candidates and ends exactly where an uninterrupted
    one does: candidates cut off mid-training resume to the same policy (exact resume)."""
    reference = reference_run[1]
    run = tmp_path / "run"
    p = search(run)
    t0 = time.time()
    while time.time() - t0 < 300 and p.poll() is None and \
            len(list(run.glob("candidates/*/result.json"))) < 2:
        time.sleep(0.05)
    p.send_signal(signal.SIGKILL)
    p.wait()
    done = {f: f.stat().st_mtime_ns for f in run.glob("candidates/*/result.json")}
    assert len(done) >= 2
    sel = finish(search(run))
    assert sel["resumed_candidates"] >= len(done)
    assert all(f.stat().st_mtime_ns == t for f, t in done.items())  # not retrained
    for k in ("pinch_points", "fixed_pins", "best_symmetric_difference_mm2"):
        assert sel[k] == reference[k]
    assert candidate_scores(run) == candidate_scores(reference_run[0])


CLUSTER = """
import json, sys
sys.path.insert(0, {root!r})
from ray.cluster_utils import Cluster
cluster = Cluster(initialize_head=True, head_node_args=dict(num_cpus=1))
cluster.add_node(num_cpus=1)
cluster.wait_for_nodes()
import ray
ray.init(address=cluster.address, include_dashboard=False, log_to_driver=False)
nodes = sum(n["Alive"] for n in ray.nodes())
from tests.test_search import SMALL, TINY
from mdrlt.contours import load_contour
from mdrlt.search import multipoint
multipoint.PROFILES["tiny"] = TINY
sel = multipoint.run_search(load_contour("H"), "mdrlt2", {out!r}, "tiny", seed=3, config=SMALL,
                            executor="ray", ray_address=cluster.address, quiet=True)
ray.shutdown()
cluster.shutdown()
print(json.dumps(dict(sel, nodes=nodes)))
"""


def test_ray_two_node_cluster_selects_the_same_as_the_process_pool(tmp_path, reference):
    """A search spread over Ray's own 2-node test cluster (`ray.cluster_utils.Cluster`)."""
    pytest.importorskip("ray")
    env = dict(os.environ, MDRLT_CACHE=str(tmp_path / "cache"))
    p = subprocess.Popen([sys.executable, "-c", CLUSTER.format(root=os.getcwd(),
                                                               out=str(tmp_path / "run"))],
                         stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True, env=env)
    sel = finish(p)
    assert sel["nodes"] == 2
    for k in ("pinch_points", "fixed_pins", "best_symmetric_difference_mm2"):
        assert sel[k] == reference[k]


def test_ray_executor_selects_the_same_as_the_process_pool(tmp_path, reference):
    pytest.importorskip("ray")
    sel = finish(search(tmp_path / "run", workers=2, executor="ray"))
    for k in ("pinch_points", "fixed_pins", "best_symmetric_difference_mm2"):
        assert sel[k] == reference[k]
    pool = finish(search(tmp_path / "pool", workers=2, executor="local"))
    assert pool["pinch_points"] == reference["pinch_points"]
