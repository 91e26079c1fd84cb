"""The lean discrete policy is SB3's MlpPolicy bit for bit: the same passes, the same
random numbers, the same training."""

import numpy as np
import pytest
import torch
from sb3_contrib import TRPO
from stable_baselines3.common.policies import ActorCriticPolicy
from stable_baselines3.common.vec_env import DummyVecEnv

from mdrlt.config import Config
from mdrlt.contours import Contour
from mdrlt.envs.gym_env import PatternCuttingEnv
from mdrlt.lean_policy import LeanMlpPolicy

LINE = Contour("line", np.array([[40.0, 100.0], [40.0, 0.0]]), closed=False)
SMALL = Config().with_sheet(vertices=(9, 9)).nominal()


def _model(policy, discrete=True, seed=0):
    def make():
        return PatternCuttingEnv(LINE, pinch_mm=(50.0, 50.0), config=SMALL, discrete=discrete,
                                 **({} if discrete else dict(offset_mm=8.0)))
    venv = DummyVecEnv([make])
    return TRPO(policy, venv, n_steps=64, batch_size=64, seed=seed, device="cpu",
                policy_kwargs=dict(net_arch=[8, 8], activation_fn=torch.nn.Tanh))


@pytest.mark.parametrize("discrete", [True, False])
def test_the_passes_equal_sb3s_bit_for_bit(discrete):
    sb3, lean = _model("MlpPolicy", discrete), _model(LeanMlpPolicy, discrete)
    lean.policy.load_state_dict(sb3.policy.state_dict())
    obs = torch.as_tensor(np.random.default_rng(1).normal(
        size=(7, *sb3.observation_space.shape)), dtype=torch.float32)
    for deterministic in (False, True):
        outs = []
        for model in (sb3, lean):
            torch.manual_seed(5)
            with torch.no_grad():
                outs.append((*model.policy(obs, deterministic),
                             model.policy._predict(obs, deterministic)))
        for a, b in zip(*outs):
            assert a.shape == b.shape and a.dtype == b.dtype
            assert torch.equal(a, b)


def test_training_equals_sb3s_bit_for_bit():
    """Two iterations of TRPO end at the same weights, whichever class collects them."""
    params = []
    for policy in ("MlpPolicy", LeanMlpPolicy):
        model = _model(policy)
        model.learn(total_timesteps=128)
        params.append(model.policy.state_dict())
    assert type(_model(LeanMlpPolicy).policy) is LeanMlpPolicy
    assert isinstance(_model("MlpPolicy").policy, ActorCriticPolicy)
    for k in params[0]:
        assert torch.equal(params[0][k], params[1][k]), k
