"""SB3's MLP actor-critic with leaner rollout and prediction passes, bit for bit the same.

Collecting a rollout calls the policy once per environment step. SB3 builds a
`torch.distributions` object each time (argument checks, lazy properties, broadcasting)
around a handful of tensor operations; on a 32 x 32 network that wrapping is a third of the
pass for moves, a fifth for gSDE (scripts/bench_policy_pass.py). `LeanMlpPolicy` runs the
same tensor operations in the same order without it, for the three action models mdrlt
trains (5-way moves, Gaussian offsets, gSDE offsets): the same actions, values and
log-probabilities to the bit, drawing the same random numbers (tests/test_lean_policy.py).
Anything else (squashed or `expln` gSDE, separate feature extractors) and all of training
are SB3's own.
"""

from __future__ import annotations

import contextlib
import math

import torch
import torch.nn.functional as F
from stable_baselines3.common.distributions import (CategoricalDistribution,
                                                    DiagGaussianDistribution,
                                                    StateDependentNoiseDistribution)
from stable_baselines3.common.policies import ActorCriticPolicy

_LOG_SQRT_2PI = math.log(math.sqrt(2 * math.pi))  # as `torch.distributions.Normal` has it


class LeanMlpPolicy(ActorCriticPolicy):
    """`ActorCriticPolicy` ("MlpPolicy") whose `forward` and `_predict` skip
    `torch.distributions`."""

    def _kind(self) -> str | None:
        """Which lean pass applies: "moves", "gaussian", "gsde", or None (SB3's)."""
        d = self.action_dist
        if not self.share_features_extractor:
            return None
        if type(d) is CategoricalDistribution:
            return "moves"
        if type(d) is DiagGaussianDistribution:  # not its squashed subclass
            return "gaussian"
        if (type(d) is StateDependentNoiseDistribution and d.bijector is None and
                d.full_std and not d.use_expln and not d.learn_features):
            return "gsde"
        return None

    def _act(self, kind: str, latent_pi: torch.Tensor, deterministic: bool):
        """Actions and the distribution's parameters: log-probabilities of the moves, or the
        Gaussian's (mean, std)."""
        if kind == "moves":
            logits = self.action_net(latent_pi)
            log_p = logits - logits.logsumexp(dim=-1, keepdim=True)  # `Categorical`'s logits
            probs = F.softmax(log_p, dim=-1)
            if deterministic:
                return torch.argmax(probs, dim=1), log_p
            return torch.multinomial(probs, 1, True).reshape(-1), log_p
        mean = self.action_net(latent_pi)
        if kind == "gaussian":
            std = torch.ones_like(mean) * self.log_std.exp()
            noise = None if deterministic else torch.empty_like(mean).normal_() * std
        else:  # gSDE: the noise is the latent times the exploration matrix
            latent = latent_pi.detach()
            std = torch.sqrt(torch.mm(latent ** 2, torch.exp(self.log_std) ** 2)
                             + self.action_dist.epsilon)
            noise = None if deterministic else self.action_dist.get_noise(latent)
        return (mean if noise is None else mean + noise), (mean, std)

    @staticmethod
    def _log_prob(kind: str, actions: torch.Tensor, params) -> torch.Tensor:
        if kind == "moves":
            return params.gather(-1, actions.long().unsqueeze(-1)).squeeze(-1)
        mean, std = params
        per_dim = -((actions - mean) ** 2) / (2 * std ** 2) - std.log() - _LOG_SQRT_2PI
        return per_dim.sum(dim=1)

    def forward(self, obs: torch.Tensor, deterministic: bool = False):
        kind = self._kind()
        if kind is None:
            return super().forward(obs, deterministic)
        latent_pi, latent_vf = self.mlp_extractor(self.extract_features(obs))
        actions, params = self._act(kind, latent_pi, deterministic)
        log_prob = self._log_prob(kind, actions, params)
        return (actions.reshape((-1, *self.action_space.shape)), self.value_net(latent_vf),
                log_prob)

    def _predict(self, observation: torch.Tensor, deterministic: bool = False) -> torch.Tensor:
        kind = self._kind()
        if kind is None:
            return super()._predict(observation, deterministic)
        latent_pi = self.mlp_extractor.forward_actor(self.extract_features(observation))
        return self._act(kind, latent_pi, deterministic)[0]


@contextlib.contextmanager
def sb3_passes():
    """Within it, every `LeanMlpPolicy` runs SB3's own passes (for comparisons)."""
    kind = LeanMlpPolicy._kind
    LeanMlpPolicy._kind = lambda self: None
    try:
        yield
    finally:
        LeanMlpPolicy._kind = kind
