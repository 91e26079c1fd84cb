"""SB3's MLP actor-critic with a leaner pass for discrete actions, bit for bit the same.

Collecting a rollout calls the policy once per environment step. For a 5-way move SB3 builds
a `torch.distributions.Categorical` each time (argument checks, lazy properties, broadcasting)
around a handful of tensor operations; on a 32 x 32 network that wrapping costs more than the
network. `LeanMlpPolicy` runs the same tensor operations in the same order without it:
the same actions, values and log-probabilities to the bit, drawing the same random numbers
(tests/test_lean_policy.py). Everything else (training, continuous actions) is SB3's own.
"""

from __future__ import annotations

import torch
import torch.nn.functional as F
from stable_baselines3.common.distributions import CategoricalDistribution
from stable_baselines3.common.policies import ActorCriticPolicy


class LeanMlpPolicy(ActorCriticPolicy):
    """`ActorCriticPolicy` ("MlpPolicy") whose rollout and prediction passes skip
    `torch.distributions` for discrete actions."""

    def _lean(self) -> bool:
        return isinstance(self.action_dist, CategoricalDistribution) and \
            self.share_features_extractor

    def _log_probs(self, latent_pi: torch.Tensor) -> torch.Tensor:
        """Log-probabilities of the moves (`Categorical`'s normalised `logits`)."""
        logits = self.action_net(latent_pi)
        return logits - logits.logsumexp(dim=-1, keepdim=True)

    @staticmethod
    def _choose(log_p: torch.Tensor, deterministic: bool) -> torch.Tensor:
        """`Categorical.sample()` (one draw per row) or SB3's mode, from its probabilities."""
        probs = F.softmax(log_p, dim=-1)
        if deterministic:
            return torch.argmax(probs, dim=1)
        return torch.multinomial(probs, 1, True).reshape(-1)

    def forward(self, obs: torch.Tensor, deterministic: bool = False):
        if not self._lean():
            return super().forward(obs, deterministic)
        latent_pi, latent_vf = self.mlp_extractor(self.extract_features(obs))
        log_p = self._log_probs(latent_pi)
        actions = self._choose(log_p, deterministic)
        log_prob = log_p.gather(-1, actions.long().unsqueeze(-1)).squeeze(-1)
        return actions.reshape((-1, *self.action_space.shape)), self.value_net(latent_vf), log_prob

    def _predict(self, observation: torch.Tensor, deterministic: bool = False) -> torch.Tensor:
        if not self._lean():
            return super()._predict(observation, deterministic)
        latent_pi = self.mlp_extractor.forward_actor(self.extract_features(observation))
        return self._choose(self._log_probs(latent_pi), deterministic)
