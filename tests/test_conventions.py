"""The package's conventions: a light `import mdrlt` that registers the Gymnasium ids, dm_control's
spelling (`from mdrlt import suite`, keyword constructors, `visualize_reward`) and contract
(`get_reward` and `get_observation` only read state), plans built outside the env layer."""

import json
import os
import subprocess
import sys

import numpy as np
import pytest

from mdrlt.cli import main
from mdrlt.config import Config, SheetConfig
from mdrlt.contours import load_contour
from mdrlt.errors import MdrltError
from mdrlt.plan import default_pinch, make_plan

SMALL = Config(sheet=SheetConfig(vertices=(13, 13)))
TASK = dict(pinch_mm=(60.0, 50.0), config=SMALL)


def _python(code: str, cwd=None, env=None) -> dict:
    """Run `code` in a fresh interpreter; it prints one JSON object."""
    out = subprocess.run([sys.executable, "-c", code], cwd=cwd, env=env, capture_output=True,
                         text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout.splitlines()[-1])


def test_import_mdrlt_registers_the_ids_without_mujoco_or_torch():
    r = _python("""
import json, sys, time
t = time.perf_counter(); import mdrlt; dt = time.perf_counter() - t
loaded = {m: m in sys.modules for m in ("mujoco", "torch", "dm_control", "mdrlt.envs")}
import gymnasium
from mdrlt.config import Config, SheetConfig
env = gymnasium.make("mdrlt/PatternCutting-v0", contour="H", pinch_mm=(60.0, 50.0),
                     config=Config(sheet=SheetConfig(vertices=(13, 13))))
obs, _ = env.reset(seed=0)
print(json.dumps(dict(loaded=loaded, seconds=dt, obs=len(obs),
                      continuous="mdrlt/PatternCuttingContinuous-v0" in gymnasium.registry)))
""")
    assert not any(r["loaded"].values()), r["loaded"]
    assert r["obs"] > 0 and r["continuous"]


def test_a_folder_named_mdrlt_in_the_working_directory_keeps_the_gl_defaults(tmp_path):
    """`mdrlt` is then an empty namespace package: `mdrlt/__init__.py` never runs, but the
    modules that simulate or render still set MUJOCO_GL and register the ids."""
    (tmp_path / "mdrlt").mkdir()
    (tmp_path / "mdrlt" / "README.md").write_text("a clone\n")
    env = {k: v for k, v in os.environ.items() if k != "MUJOCO_GL"}
    r = _python("""
import ctypes.util, json, os
import mdrlt
shadowed = getattr(mdrlt, "__file__", None) is None
import mdrlt.envs, gymnasium
print(json.dumps(dict(shadowed=shadowed, gl=os.environ.get("MUJOCO_GL"),
                      egl=bool(ctypes.util.find_library("EGL")),
                      registered="mdrlt/PatternCutting-v0" in gymnasium.registry)))
""", cwd=tmp_path, env=env)
    assert r["registered"]
    if r["egl"]:
        assert r["gl"] == "egl"


def test_suite_spelled_like_dm_control():
    from mdrlt import suite
    assert {"contour_a", "contour_h", "contour_file"} <= set(suite.ALL_TASKS)
    by_keyword = suite.load("contour_h", **TASK)
    by_dict = suite.load("contour_h", task_kwargs=TASK)
    direct = suite.SUITE["contour_h"](segment=0, **TASK)
    assert by_keyword.task.cfg == by_dict.task.cfg
    assert direct.task.cfg.segment == 0 and direct.task.cfg.pinch_mm == (60.0, 50.0)
    with pytest.raises(MdrltError, match="unknown task"):
        suite.load("contour_z")


def _episode_rewards(env, actions):
    env.task._random = np.random.RandomState(3)  # noqa: SLF001 (same sheet in both runs)
    ts, rewards, red, k = env.reset(), [], [], 0
    while not ts.last():
        ts = env.step(actions[k % len(actions)])
        rewards.append(ts.reward)
        red.append(env.physics.named.model.mat_rgba["steel"][0])  # the scissor's red
        k += 1
    return np.array(rewards), np.array(red), env


def test_visualize_reward_leaves_the_rewards_and_the_return_unchanged():
    from mdrlt import suite
    actions = [1, 3, 0, 2, 4]
    plain, red_plain, _ = _episode_rewards(suite.load("contour_h", **TASK), actions)
    shown, red, env = _episode_rewards(suite.load("contour_h", visualize_reward=True, **TASK),
                                       actions)
    np.testing.assert_array_equal(plain, shown)
    score = env.physics.episode.result().symmetric_difference_mm2
    assert shown.sum() == pytest.approx(-score, rel=1e-9, abs=1e-6)
    assert np.ptp(red_plain) == 0 and red[shown < -1.0].min() > red_plain[0]  # deviation: redder


def test_get_reward_and_get_observation_only_read_state():
    from mdrlt import suite
    env = suite.load("contour_h", **TASK)
    env.reset()
    for a in (1, 3, 3):
        ts = env.step(a)
    task, physics = env.task, env.physics
    first = task.get_observation(physics)
    assert [task.get_reward(physics) for _ in range(3)] == [ts.reward] * 3
    again = task.get_observation(physics)
    for k in first:
        np.testing.assert_array_equal(first[k], again[k])
    np.testing.assert_array_equal(ts.observation["gripper"], again["gripper"])


def test_plans_are_built_and_checked_outside_the_env_layer():
    r = _python("import json, sys; import mdrlt.plan; "
                "print(json.dumps(sorted(m for m in sys.modules if m.startswith(('mdrlt.envs', "
                "'dm_control.rl')))))")
    assert r == []
    c = load_contour("B")
    plan = make_plan(c)
    assert plan.order == tuple(range(len(plan.order)))
    assert set(plan.pinch_points) == {default_pinch(c)}
    with pytest.raises(MdrltError, match="not a permutation"):
        make_plan(c, order=(0, 0))
    with pytest.raises(MdrltError, match="off the"):
        make_plan(c, pinch=(500.0, 10.0))
    from mdrlt.search.jobs import _episode
    from mdrlt.suite import TensionTask, TensionTaskConfig
    task = TensionTaskConfig(pinch_mm=(40.0, 30.0), fixed_pins_mm=((20.0, 20.0),), config=SMALL)
    assert _episode(c, task, 0, 0).plan == TensionTask(c, task).plan


def test_version(capsys):
    import mdrlt
    with pytest.raises(SystemExit) as e:
        main(["--version"])
    assert e.value.code == 0 and capsys.readouterr().out.strip() == f"mdrlt {mdrlt.__version__}"


def test_one_registry_of_methods_and_profiles_feeds_the_cli_search_and_reproduction():
    from mdrlt import methods, registry
    from mdrlt.cli import build_parser
    from mdrlt.search import multipoint
    p = build_parser()
    cut = p.parse_args(["cut", "A"])
    search = p.parse_args(["search", "A", "--out", "x"])
    repro = p.parse_args(["reproduce", "--out", "x"])
    assert cut.method == registry.METHODS[0] and cut.candidates == registry.DEFAULT_CANDIDATES
    assert registry.DEFAULT_CANDIDATES == registry.baseline_candidates(registry.DEFAULT_PROFILE)
    assert search.variant in registry.LEARNED and search.profile == registry.DEFAULT_PROFILE
    assert tuple(repro.methods) == registry.METHODS
    assert multipoint.PROFILES is registry.PROFILES and multipoint.VARIANTS == registry.LEARNED
    assert methods.BASELINES == registry.BASELINES
    for bad in (["cut", "A", "--method", "xyz"], ["search", "A", "--out", "x", "--profile", "z"]):
        with pytest.raises(SystemExit):
            p.parse_args(bad)
    assert registry.ranking_score(5.0, True) > registry.ranking_score(1e6, False)


def test_a_new_profile_draws_berkeleys_baseline_candidates_unless_listed(monkeypatch):
    """A profile added without a `BASELINE_CANDIDATES` entry reproduces with Berkeley's 30 SFP
    and STP candidates (it was a bare KeyError); an unknown one is a clear error."""
    from mdrlt import registry
    from mdrlt.errors import MdrltError
    monkeypatch.setitem(registry.PROFILES, "unlisted", registry.PROFILES["quick"])
    assert registry.baseline_candidates("unlisted") == registry.BERKELEY_CANDIDATES == 30
    assert registry.baseline_candidates("quick") == 4
    with pytest.raises(MdrltError, match="unknown profile"):
        registry.baseline_candidates("nonesuch")


def test_quick_keeps_the_defaults_setup_and_evaluation_rules():
    """The README's demo (`quick`) tests the fixed pins and may keep a pinch point between
    strokes, as the default does (without them its MDRLT-1 regrasped at every stroke): its
    counted MDRLT-2 work holds the pin test's 2^joints NTB cuts and a kept option per stroke."""
    from dataclasses import replace

    from mdrlt import registry
    from mdrlt.contours import joint_points, load_contour, split_segments
    quick, default = registry.PROFILES["quick"], registry.PROFILES[registry.DEFAULT_PROFILE]
    assert (quick.keep_pinch, quick.choose_pins) == (default.keep_pinch, default.choose_pins)
    a = load_contour("A")
    joints = len(joint_points(a, split_segments(a)))
    assert joints >= 1
    ep = {name: registry.method_cost(a, "mdrlt2", 1, 0, prof)["episodes"] for name, prof in (
        ("quick", quick), ("no_pin_test", replace(quick, choose_pins=False)),
        ("no_keep", replace(quick, keep_pinch=False)))}
    assert ep["quick"] - ep["no_pin_test"] == 2 ** joints
    assert ep["quick"] > ep["no_keep"]
