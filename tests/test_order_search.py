"""The scalable cutting-order search: exact branching of a simulated prefix, the beam search
against the exhaustive one, its cost estimate, and cache keys that keep the kinds apart."""

from pathlib import Path

import numpy as np
import pytest

from mdrlt.config import Config
from mdrlt.contours import get_testbed, split_segments
from mdrlt.episode import CutPlan, Episode
from mdrlt.errors import MdrltError
from mdrlt.methods import _order_cache, choose_order, order_search_cost, order_search_kind
from mdrlt.order_search import beam_search, beam_strokes, exhaustive_strokes, restore, snapshot
from mdrlt.sim.simulator import CuttingSim

SMALL = Config().with_sheet(vertices=(9, 9)).nominal()


@pytest.fixture(autouse=True)
def _cache(tmp_path, monkeypatch):
    monkeypatch.setenv("MDRLT_CACHE", str(tmp_path))
    monkeypatch.delenv("MDRLT_ORDER_SEARCH", raising=False)


def test_a_branched_prefix_continues_exactly_as_an_episode_cut_from_the_start():
    c, sim = get_testbed()["I"], CuttingSim(SMALL)
    first = Episode(c, CutPlan((0, 1, 2), True), SMALL, sim=sim)
    first.run(until_stroke=1)
    snap = snapshot(first)
    first.run()  # the sim moves on: the snapshot must not share its arrays
    branched = Episode(c, CutPlan((0, 2, 1), True), SMALL, sim=sim)
    restore(branched, snap)
    b = branched.run()
    b_qpos = sim.data.qpos.copy()
    straight = Episode(c, CutPlan((0, 2, 1), True), SMALL, sim=sim).run()
    assert b.symmetric_difference_mm2 == straight.symmetric_difference_mm2
    np.testing.assert_array_equal(b.material_path, straight.material_path)
    np.testing.assert_array_equal(b_qpos, sim.data.qpos)


@pytest.mark.parametrize("until", [1, 2])
def test_a_prefix_with_a_moved_gripper_and_a_regrasp_continues_exactly(until):
    """Stroke 1 keeps stroke 0's pinch point, the gripper where stroke 0 pulled it; stroke 2
    regrasps elsewhere (model fields change): restored at either, the cut goes on exactly."""
    c, sim = get_testbed()["I"], CuttingSim(SMALL)
    plan = CutPlan((0, 1, 2), False, (), ((50, 50), (50, 50), (30, 30)))
    pull = lambda ep: (2.0, -1.5) if ep.stroke == 0 else None  # noqa: E731
    first = Episode(c, plan, SMALL, sim=sim)
    first.run(pull, until_stroke=until)
    snap = snapshot(first)
    straight = first.run(pull)
    qpos, armature = sim.data.qpos.copy(), sim.model.dof_armature.copy()
    branched = Episode(c, plan, SMALL, sim=CuttingSim(SMALL))  # another sim, freshly reset
    restore(branched, snap)
    b = branched.run(pull)
    assert b.symmetric_difference_mm2 == straight.symmetric_difference_mm2
    np.testing.assert_array_equal(b.material_path, straight.material_path)
    np.testing.assert_array_equal(branched.sim.data.qpos, qpos)
    np.testing.assert_array_equal(branched.sim.model.dof_armature, armature)
    with pytest.raises(ValueError, match="pins or pinch points differ"):
        restore(Episode(c, CutPlan((0, 1, 2), False), SMALL), snap)


def test_servo_pinch_holds_branch_without_a_regrasp_and_refuse_one():
    from dataclasses import replace
    servo = replace(SMALL, sim=replace(SMALL.sim, pinch="servo"))
    c = get_testbed()["I"]
    keep = CutPlan((0, 1, 2), False, (), ((50, 50),) * 3)
    first = Episode(c, keep, servo)
    first.run(lambda ep: (1.0, 0.5), until_stroke=1)
    snap = snapshot(first)
    straight = first.run(lambda ep: (1.0, 0.5))
    branched = Episode(c, keep, servo)
    restore(branched, snap)
    assert branched.run(lambda ep: (1.0, 0.5)).symmetric_difference_mm2 == \
        straight.symmetric_difference_mm2
    moves = Episode(c, CutPlan((0, 1, 2), False, (), ((50, 50), (30, 30), (30, 30))), servo)
    moves.run(until_stroke=2)
    with pytest.raises(ValueError, match="'servo' pinch holds"):
        snapshot(moves)


def test_only_episodes_between_strokes_branch():
    mid = Episode(get_testbed()["I"], CutPlan((0, 1, 2), False), SMALL)
    mid.step()
    with pytest.raises(ValueError, match="between strokes"):
        snapshot(mid)


@pytest.mark.parametrize("name", ["H", "I", "L"])
def test_the_beam_search_returns_the_exhaustive_optimum_on_small_contours(name):
    c = get_testbed()[name]
    exhaustive = dict(choose_order(c, SMALL, search="exhaustive")[1])
    best, tried = choose_order(c, SMALL, search="beam")
    assert exhaustive[best] == min(exhaustive.values())
    for plan, score in tried:  # branched prefixes score every plan exactly as a whole episode
        assert score == exhaustive[plan]


def test_the_beam_search_simulates_what_it_estimates_and_less_than_exhaustive():
    c = get_testbed()["B"]  # 4 segments
    n = len(split_segments(c))
    sim, tried = CuttingSim(SMALL), {}
    for rollout in (True, False):
        tried[rollout], stats = beam_search(c, SMALL, sim, width=1, rollout=rollout, polish=0)
        assert stats.strokes == beam_strokes(n, 1, rollout, polish=0) < exhaustive_strokes(n)
        assert 0 < len(tried[rollout]) < 2 * 24 and stats.points > 0
    polished, stats = beam_search(c, SMALL, sim, width=1, polish=2)
    assert stats.strokes <= beam_strokes(n, 1, polish=2) < exhaustive_strokes(n)
    assert set(polished) > set(tried[True])  # the same beam, then its best plan's neighbours
    cost = order_search_cost(c, "beam-1")
    assert cost["strokes"] == beam_strokes(n, 1) and cost["exhaustive_episodes"] == 48


def test_auto_is_exhaustive_up_to_four_segments_and_can_be_forced():
    assert order_search_kind(4) == "exhaustive"
    assert order_search_kind(5) == order_search_kind(2, "beam") == "beam-8"
    assert order_search_kind(7, "exhaustive") == "exhaustive"
    assert order_search_kind(6, "beam", beam_width=8) == "beam-8"
    with pytest.raises(MdrltError, match="unknown order search"):
        order_search_kind(3, "greedy")


def test_the_environment_forces_the_search_kind(monkeypatch):
    monkeypatch.setenv("MDRLT_ORDER_SEARCH", "exhaustive")
    assert order_search_kind(6) == "exhaustive"
    c = get_testbed()["I"]
    assert _order_cache(c, SMALL) == _order_cache(c, SMALL, "exhaustive")


def test_the_regrasp_time_is_not_part_of_the_key_other_cut_settings_are():
    """The order search's NTB cuts hold no gripper, so no regrasp time can change them."""
    from dataclasses import replace
    c = get_testbed()["I"]
    slow = replace(SMALL, cut=replace(SMALL.cut, regrasp_s=0.4))
    assert _order_cache(c, slow) == _order_cache(c, SMALL)
    assert _order_cache(c, replace(SMALL, cut=replace(SMALL.cut, kerf_mm=2.0))) != \
        _order_cache(c, SMALL)


def test_cache_keys_differ_between_kinds_and_a_beam_result_never_answers_exhaustive():
    c = get_testbed()["I"]
    keys = {_order_cache(c, SMALL, k) for k in ("exhaustive", "beam-4", "beam-2")}
    assert len(keys) == 3
    _, beam = choose_order(c, SMALL, search="beam", beam_width=1)
    assert len(beam) < 12
    assert _order_cache(c, SMALL, "beam-1").exists()
    _, full = choose_order(c, SMALL, search="exhaustive")
    assert len(full) == 12
    _, again = choose_order(c, SMALL, search="beam", beam_width=2)  # answered by the exhaustive
    assert again == full and not _order_cache(c, SMALL, "beam-2").exists()


def test_a_search_says_what_it_will_simulate_unless_quiet(capsys):
    c = get_testbed()["I"]
    choose_order(c, SMALL, search="beam", quiet=False, cache=False)
    err = capsys.readouterr().err
    assert f"beam-8 search over 3 segments: at most {beam_strokes(3, 8)} strokes" in err
    assert "(exhaustive: 12)" in err
    choose_order(c, SMALL, search="beam", quiet=True, cache=False)
    assert capsys.readouterr().err == ""


def test_code_fingerprint_changes_with_the_physics_not_with_the_file_readers(tmp_path,
                                                                             monkeypatch):
    import shutil

    from mdrlt import fingerprint
    pkg = tmp_path / "mdrlt"
    shutil.copytree(Path(fingerprint.__file__).parent, pkg,
                    ignore=shutil.ignore_patterns("__pycache__", "*.zip"))
    monkeypatch.setattr(fingerprint, "_PACKAGE", pkg)
    before = fingerprint.code_fingerprint.__wrapped__()
    (pkg / "contours" / "io.py").write_text("# another reader\n")
    assert fingerprint.code_fingerprint.__wrapped__() == before
    (pkg / "sim" / "sheet.py").write_text("# other physics\n")
    edited = fingerprint.code_fingerprint.__wrapped__()
    assert edited != before
    import mujoco
    monkeypatch.setattr(mujoco, "__version__", "0.0.0")  # another physics engine
    assert fingerprint.code_fingerprint.__wrapped__() != edited
