"""The tensioning MDP: dm_control and Gymnasium environments, TRPO training and resuming."""

import json
import os
import signal
import subprocess
import sys
import time
from dataclasses import replace

import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import mdrlt.envs  # noqa: F401  (registers the Gymnasium ids)
from mdrlt.cli import main
from mdrlt.config import Config, SheetConfig, TrialVariation
from mdrlt.envs import PatternCuttingEnv, suite
from mdrlt.errors import MdrltError

SMALL = Config(sheet=SheetConfig(vertices=(13, 13)))
TASK = dict(pinch_mm=(60.0, 50.0), config=SMALL)


@pytest.mark.parametrize("discrete", [True, False])
def test_gymnasium_and_sb3_checkers_pass(discrete):
    env = PatternCuttingEnv("H", discrete=discrete, **TASK)
    check_env(env, skip_render_check=True)
    sb3_check_env(env)


def test_dm_control_specs_match_what_the_env_emits():
    assert {"contour_a", "contour_n", "contour_file"} <= set(suite.ALL_TASKS)
    env = suite.load("contour_h", task_kwargs=TASK)
    ts = env.reset()
    specs = env.observation_spec()
    assert set(specs) == set(ts.observation)
    for _ in range(3):
        for k, spec in specs.items():
            spec.validate(ts.observation[k])
        a = env.action_spec().generate_value() + 1
        env.action_spec().validate(a)
        ts = env.step(a)
    assert env.physics.cut_progress()[0] > 0


def run_episode(env, actions, seed):
    obs, _ = env.reset(seed=seed)
    rewards, k, done = [], 0, False
    while not done:
        obs, r, done, _, info = env.step(actions[k % len(actions)])
        rewards.append(r)
        k += 1
    return np.array(rewards), obs, info


def test_same_seed_same_episode_and_return_is_minus_the_score():
    actions = [1, 1, 3, 0, 2, 4, 4]
    a = run_episode(PatternCuttingEnv("H", **TASK), actions, seed=5)
    b = run_episode(PatternCuttingEnv("H", **TASK), actions, seed=5)
    assert np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1])
    env = PatternCuttingEnv("H", **TASK)
    rewards, _, info = run_episode(env, actions, seed=5)
    score = env.episode.result().symmetric_difference_mm2
    assert rewards.sum() == pytest.approx(-score, abs=1e-6) and info["score_mm2"] == pytest.approx(score)
    assert (rewards[:-1] <= 1e-12).all() and (rewards[:-1] < 0).any()  # dense penalties


def test_final_reward_is_the_seeds_same_return_on_the_last_step():
    actions = [1, 1, 3, 0, 2, 4, 4]
    dense, *_ = run_episode(PatternCuttingEnv("H", **TASK), actions, seed=5)
    env = PatternCuttingEnv("H", reward="final", **TASK)
    final, *_ = run_episode(env, actions, seed=5)
    assert len(final) == len(dense) and (final[:-1] == 0).all()
    assert final[-1] == pytest.approx(dense.sum(), abs=1e-6)
    assert final[-1] == pytest.approx(-env.episode.result().symmetric_difference_mm2)
    with pytest.raises(MdrltError, match="reward 'sparse'"):
        PatternCuttingEnv("H", reward="sparse", **TASK).reset(seed=0)


def test_segment_episode_cuts_one_segment_after_the_earlier_ones():
    env = PatternCuttingEnv("I", segment=1, **TASK)
    env.reset(seed=0)
    e = env.episode
    assert e.stroke == 1 and len(e.stroke_material(0)) == len(e.trajectory[0])
    done = False
    while not done:
        *_, done, _, _ = env.step(0)
    assert e.stroke == 2 and not e.done


def train_tiny(tmp_path, iterations=6, **train):
    """A few TRPO iterations on nominal episodes (trial variation off: a clean signal)."""
    from mdrlt.contours import load_contour
    from mdrlt.envs.suite import TensionTaskConfig
    from mdrlt.train import TrainConfig, train_policy
    task = TensionTaskConfig(pinch_mm=TASK["pinch_mm"], discrete=False, offset_mm=8.0,
                             config=replace(SMALL, variation=TrialVariation.none()))
    cfg = TrainConfig(iterations=iterations, batch=480 if iterations > 3 else 120, n_envs=1,
                      seed=0, log_std_init=-1.5, **train)
    return task, train_policy(load_contour("H"), task, cfg, tmp_path / "run", quiet=True)


def test_tiny_training_beats_a_random_policy(tmp_path):
    from mdrlt.contours import load_contour
    from mdrlt.train import evaluate_policy, load_policy
    task, summary = train_tiny(tmp_path)
    policy = load_policy(summary["policy"])
    learned = [r.symmetric_difference_mm2 for r in
               evaluate_policy(policy, load_contour("H"), task, 4, seed=0)]

    class Random:
        rng = np.random.default_rng(0)

        def predict(self, obs, deterministic=True):
            return self.rng.uniform(-1, 1, 2), None  # a random target offset per action

    rand = [r.symmetric_difference_mm2 for r in
            evaluate_policy(Random(), load_contour("H"), task, 4, seed=0)]
    assert np.mean(learned) < np.mean(rand)


def test_interrupted_training_resumes_from_its_last_checkpoint(tmp_path):
    script = (f"import sys; sys.path.insert(0, {os.getcwd()!r}); from pathlib import Path;"
              "from tests.test_envs import train_tiny;"
              f"print(train_tiny(Path({str(tmp_path)!r}), iterations=3))")
    p = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE,
                         stderr=subprocess.DEVNULL)
    ckpt = tmp_path / "run" / "checkpoints" / "iter_0001.zip"
    t0 = time.time()
    while not ckpt.exists() and time.time() - t0 < 600 and p.poll() is None:
        time.sleep(0.05)
    p.send_signal(signal.SIGKILL)
    p.wait()
    done = len(list(ckpt.parent.glob("iter_*.zip")))
    assert 1 <= done < 3
    _, summary = train_tiny(tmp_path, iterations=3)
    assert summary["resumed_from_iteration"] == done and summary["iterations"] == 3


def test_ppo_trains_loads_and_resumes_like_trpo(tmp_path):
    from stable_baselines3 import PPO

    from mdrlt.train import load_policy
    _, whole = train_tiny(tmp_path / "b", iterations=2, algorithm="ppo")
    train_tiny(tmp_path / "a", iterations=2, algorithm="ppo")
    run = tmp_path / "a" / "run"
    for f in (run / "policy.zip", run / "checkpoints" / "iter_0002.zip"):  # killed after it 1
        f.unlink()
    _, two = train_tiny(tmp_path / "a", iterations=2, algorithm="ppo")
    a, b = load_policy(two["policy"]), load_policy(whole["policy"])
    assert isinstance(a, PPO) and two["resumed_from_iteration"] == 1
    for x, y in zip(a.policy.state_dict().values(), b.policy.state_dict().values()):
        assert np.array_equal(x.numpy(), y.numpy())
    config = json.loads((run / "config.json").read_text())
    assert config["train"]["algorithm"] == "ppo"
    with pytest.raises(MdrltError, match="algorithm 'a2c'"):
        train_tiny(tmp_path / "c", iterations=1, algorithm="a2c")


def test_training_cli_bad_arguments_exit_2(tmp_path, capsys):
    assert main(["train", "H", "--pinch", "150", "3", "--out", str(tmp_path / "a")]) == 2
    assert main(["train", "ZZ", "--pinch", "50", "50", "--out", str(tmp_path / "b")]) == 2
    run = tmp_path / "run"
    (run / "bad").mkdir(parents=True)
    (run / "bad" / "policy.zip").write_text("not a zip")
    (run / "manifest.json").write_text(json.dumps(dict(order=[0, 1], reversed=False,
                                                       fixed_pins=[])))
    (run / "selection.json").write_text(json.dumps(
        dict(variant="sdrlt", contour="H", pinch_points=[[50, 50]], policies=["bad"])))
    assert main(["cut", "H", "--method", "sdrlt", "--run", str(tmp_path / "run")]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 3 and "off the" in lines[0] and "ZZ" in lines[1]
    assert "policy.zip" in lines[2]


def test_training_cli_takes_the_algorithm_and_the_reward(tmp_path, capsys):
    out = tmp_path / "ppo"
    assert main(["train", "H", "--pinch", "60", "50", "--iterations", "1", "--batch", "40",
                 "--workers", "1", "--algorithm", "ppo", "--reward", "final", "--out", str(out),
                 "--json"]) == 0
    config = json.loads((out / "config.json").read_text())
    assert config["train"]["algorithm"] == "ppo" and config["task"]["reward"] == "final"
    assert json.loads(capsys.readouterr().out.strip().splitlines()[-1])["iterations"] == 1
    default = tmp_path / "trpo"  # the defaults are not recorded: older runs still resume
    assert main(["train", "H", "--pinch", "60", "50", "--iterations", "1", "--batch", "40",
                 "--workers", "1", "--out", str(default), "--json"]) == 0
    config = json.loads((default / "config.json").read_text())
    assert "algorithm" not in config["train"] and "reward" not in config["task"]
