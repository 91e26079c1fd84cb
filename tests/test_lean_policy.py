"""The lean policy is SB3's MlpPolicy bit for bit, for 5-way moves and Gaussian and gSDE
offsets: the same passes, the same random numbers, the same training."""

import numpy as np
import pytest
import torch
from sb3_contrib import TRPO
from stable_baselines3.common.vec_env import DummyVecEnv

from mdrlt.config import Config
from mdrlt.contours import Contour
from mdrlt.envs.gym_env import PatternCuttingEnv
from mdrlt.lean_policy import LeanMlpPolicy, sb3_passes

LINE = Contour("line", np.array([[40.0, 100.0], [40.0, 0.0]]), closed=False)
SMALL = Config().with_sheet(vertices=(9, 9)).nominal()
KINDS = ("moves", "gaussian", "gsde")


def _model(policy, kind):
    def make():
        return PatternCuttingEnv(LINE, pinch_mm=(50.0, 50.0), config=SMALL,
                                 discrete=kind == "moves",
                                 **({} if kind == "moves" else dict(offset_mm=8.0)))
    return TRPO(policy, DummyVecEnv([make]), n_steps=64, batch_size=64, seed=0, device="cpu",
                use_sde=kind == "gsde", sde_sample_freq=8 if kind == "gsde" else -1,
                policy_kwargs=dict(net_arch=[8, 8], activation_fn=torch.nn.Tanh))


@pytest.mark.parametrize("kind", KINDS)
def test_the_passes_equal_sb3s_bit_for_bit(kind):
    sb3, lean = _model("MlpPolicy", kind), _model(LeanMlpPolicy, kind)
    assert lean.policy._kind() == kind
    lean.policy.load_state_dict(sb3.policy.state_dict())
    if kind == "gsde":
        lean.policy.action_dist.exploration_mat = sb3.policy.action_dist.exploration_mat
    obs = torch.as_tensor(np.random.default_rng(1).normal(
        size=(1, *sb3.observation_space.shape)), dtype=torch.float32)
    for batch in (obs, obs.repeat(3, 1) * torch.arange(1.0, 4.0)[:, None]):
        for deterministic in (False, True):
            outs = []
            for model in (sb3, lean):
                torch.manual_seed(5)
                with torch.no_grad():
                    outs.append((*model.policy(batch, deterministic),
                                 model.policy._predict(batch, deterministic)))
            for a, b in zip(*outs):
                assert a.shape == b.shape and a.dtype == b.dtype
                assert torch.equal(a, b)


@pytest.mark.parametrize("kind", KINDS)
def test_training_equals_sb3s_bit_for_bit(kind):
    """Two iterations of TRPO end at the same weights, whichever class collects them."""
    params = []
    for policy in ("MlpPolicy", LeanMlpPolicy):
        model = _model(policy, kind)
        model.learn(total_timesteps=128)
        assert (type(model.policy) is LeanMlpPolicy) == (policy is LeanMlpPolicy)
        params.append(model.policy.state_dict())
    for k in params[0]:
        assert torch.equal(params[0][k], params[1][k]), k


def test_sb3_passes_switches_every_lean_policy_to_sb3s_own():
    """Within `sb3_passes` a pass builds SB3's distribution object; outside it none."""
    policy = _model(LeanMlpPolicy, "moves").policy
    obs = torch.zeros((1, *policy.observation_space.shape))
    with torch.no_grad():
        policy(obs)
        assert getattr(policy.action_dist, "distribution", None) is None
        with sb3_passes():
            policy(obs)
            assert policy.action_dist.distribution is not None
        policy.action_dist.distribution = None
        policy(obs)
        assert policy.action_dist.distribution is None
