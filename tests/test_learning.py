"""Learned tension: a short training run beats holding still where a pull helps; most-likely
evaluation is repeatable; observations stay bounded; selection never sees the test trials."""

from dataclasses import replace

import numpy as np
import pytest

from mdrlt.config import Config
from mdrlt.contours import Contour, load_contour
from mdrlt.envs.suite import OBS_CLIP, TensionTaskConfig
from mdrlt.episode import CutPlan, Episode
from mdrlt.train import TrainConfig, evaluate_policy, load_policy, train_policy

# a straight cut beside the gripper (tests/test_oracle.py: an offset there beats holding still)
LINE = Contour("line", np.array([[40.0, 100.0], [40.0, 0.0]]), closed=False)
PINCH = (50.0, 50.0)
_c = Config().with_sheet(vertices=(13, 13)).nominal()
SMALL = replace(_c, sim=replace(_c.sim, jaw_radius_mm=12.0))  # the 3 x 3 patch at 8.3 mm spacing
TARGETS = TensionTaskConfig(pinch_mm=PINCH, config=SMALL, discrete=False, offset_mm=8.0)


@pytest.fixture(scope="module")
def line_policy(tmp_path_factory):
    out = tmp_path_factory.mktemp("line")
    train_policy(LINE, TARGETS, TrainConfig(iterations=5, batch=200, log_std_init=-1.5, n_envs=1),
                 out, quiet=True)
    return load_policy(out)


def test_short_training_beats_holding_still(line_policy):
    hold = Episode(LINE, CutPlan((0,), False).with_pinch(PINCH), SMALL).run()
    learned = evaluate_policy(line_policy, LINE, TARGETS, 1, 0, deterministic=True)[0]
    assert learned.symmetric_difference_mm2 < 0.95 * hold.symmetric_difference_mm2


def test_most_likely_evaluation_is_repeatable_bit_for_bit(line_policy):
    runs = [evaluate_policy(line_policy, LINE, TARGETS, 2, 3, deterministic=True) for _ in range(2)]
    for a, b in zip(*runs):
        assert a.symmetric_difference_mm2 == b.symmetric_difference_mm2
        np.testing.assert_array_equal(a.material_path, b.material_path)


def test_observation_stays_bounded_when_pieces_fall_free():
    import mujoco

    from mdrlt.envs.gym_env import PatternCuttingEnv

    env = PatternCuttingEnv(LINE, pinch_mm=PINCH, config=SMALL)
    env.reset(seed=0)
    for _ in range(5):
        obs, *_ = env.step(0)
    sim, task = env.episode.sim, env.task
    jnt = sim.mesh.vert_jnt[task._fiducials[:3]]  # three tracked vertices fall ~1 m
    sim.data.qpos[sim.model.jnt_qposadr[jnt] + 2] = -1.0
    mujoco.mj_forward(sim.model, sim.data)
    obs, *_ = env.step(0)
    assert np.abs(obs).max() <= OBS_CLIP and np.isclose(np.abs(obs).max(), OBS_CLIP)


def test_selection_and_evaluation_use_disjoint_episodes(tmp_path, monkeypatch):
    """Candidates and combinations are scored on the nominal sheet; the trials that evaluate
    the selection vary it: no trial a method is evaluated on was used to select it."""
    from mdrlt.search import multipoint

    seen = []
    init = Episode.__init__

    def record(self, contour, plan, config=None, seed=0, trial=0, sim=None):
        init(self, contour, plan, config, seed, trial, sim)
        seen.append((self.config.variation != self.config.variation.none(), seed, trial))

    monkeypatch.setattr(Episode, "__init__", record)
    tiny = multipoint.SearchProfile(m_two=2, m_more=2, sdrlt_candidates=2, iterations=1, batch=40,
                                    max_combinations=2)
    monkeypatch.setitem(multipoint.PROFILES, "tiny", tiny)
    monkeypatch.setenv("MDRLT_CACHE", str(tmp_path / "cache"))
    cfg = Config().with_sheet(vertices=(9, 9))
    h = load_contour("H")
    multipoint.run_search(h, "mdrlt1", tmp_path / "run", profile="tiny", config=cfg, workers=1,
                          quiet=True)
    selecting, seen[:] = list(seen), []
    multipoint.cut_with_run(h, tmp_path / "run", "mdrlt1", trials=3, seed=0, config=cfg)
    assert selecting and not any(varied for varied, _, _ in selecting)
    assert len(seen) == 3 and all(varied for varied, _, _ in seen)
