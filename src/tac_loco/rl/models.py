"""The paper's actor and critic as rsl_rl models: encoders, a shared backbone and one branch per reward group.

Both classes take rsl_rl's model constructor arguments ``(obs, obs_groups, obs_set, output_dim, **cfg)`` so
``OnPolicyRunner`` builds them from ``"tac_loco.rl.models:Class"`` strings. Branch outputs are concatenated in the
reward-group order ("loco", "manip"): the actor's leg actions come first, then arm + gripper, and the critic returns
one value column per group.
"""

from __future__ import annotations

import copy
from collections.abc import Sequence
from typing import ClassVar

import torch
from rsl_rl.modules import EmpiricalNormalization
from rsl_rl.modules.distribution import GaussianDistribution
from rsl_rl.utils import resolve_class, resolve_nn_activation
from tensordict import TensorDict
from torch import nn


def mlp(input_dim: int, hidden_dims: Sequence[int], output_dim: int | None, activation: str = "elu") -> nn.Sequential:
    """Linear + activation per hidden size, then a linear output layer unless ``output_dim`` is None (a backbone)."""
    layers: list[nn.Module] = []
    for dim in hidden_dims:
        layers += [nn.Linear(input_dim, dim), resolve_nn_activation(activation)]
        input_dim = dim
    if output_dim is not None:
        layers.append(nn.Linear(input_dim, output_dim))
    return nn.Sequential(*layers)


def _normalizer(dim: int, enabled: bool) -> nn.Module:
    return EmpiricalNormalization(dim) if enabled else nn.Identity()


def _update(normalizer: nn.Module, x: torch.Tensor) -> None:
    """Learn ``x``'s statistics; called only with normalization on, when ``normalizer`` is an EmpiricalNormalization."""
    assert isinstance(normalizer, EmpiricalNormalization)
    normalizer.update(x)


def _group_dim(obs: TensorDict, groups: Sequence[str]) -> int:
    for group in groups:
        if obs[group].dim() != 2:
            raise ValueError(f"Observation group '{group}' must be flat (num_envs, dim), got {tuple(obs[group].shape)}")
    return sum(obs[group].shape[-1] for group in groups)


def reparameterised_sample(mean: torch.Tensor, std: torch.Tensor) -> torch.Tensor:
    """A draw from N(mean, std^2) as ``mean + std * randn`` (no gradient).

    ``torch.normal(loc, scale)``, behind ``Normal.sample``, checks ``scale >= 0`` on the host: one GPU sync per
    rollout step, and an error inside a CUDA graph capture. This is the same Gaussian without that check."""
    with torch.no_grad():
        return mean + std * torch.randn_like(mean)


class SyncFreeGaussianDistribution(GaussianDistribution):
    """rsl_rl's Gaussian action distribution whose ``sample`` is ``reparameterised_sample``: for rsl_rl's own models
    (``MLPModel``), as ``"tac_loco.rl.models:SyncFreeGaussianDistribution"`` in a ``distribution_cfg``."""

    def sample(self) -> torch.Tensor:
        return reparameterised_sample(self.mean, self.std)


class BranchedMlp(nn.Module):
    """A shared backbone feeding one MLP head per output block; the head outputs are concatenated."""

    def __init__(
        self,
        input_dim: int,
        backbone_dims: Sequence[int],
        head_dims: Sequence[Sequence[int]],
        head_outputs: Sequence[int],
        activation: str = "elu",
    ) -> None:
        super().__init__()
        self.backbone = mlp(input_dim, backbone_dims, None, activation)
        feature_dim = backbone_dims[-1] if backbone_dims else input_dim
        self.heads = nn.ModuleList(
            mlp(feature_dim, dims, out, activation) for dims, out in zip(head_dims, head_outputs, strict=True)
        )

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        features = self.backbone(x)
        return torch.cat([head(features) for head in self.heads], dim=-1)


class TacLocoActor(nn.Module):
    """The deployable policy: proprioception + commands, a tactile latent and an environment latent.

    The environment latent comes from the privileged encoder while ``use_privileged_latent`` is set (the PPO phase of
    Regularized Online Adaptation) and from the history encoder otherwise (adaptation iterations and deployment).
    Observation sets: ``obs_groups[obs_set]`` (here "actor": proprio + commands), ``obs_groups["tactile"]`` (omit the
    key for proprio-only variants), ``obs_groups["history"]`` and ``obs_groups["privileged"]``.
    """

    is_recurrent: bool = False

    def __init__(
        self,
        obs: TensorDict,
        obs_groups: dict[str, list[str]],
        obs_set: str,
        output_dim: int,
        head_outputs: Sequence[int] = (12, 7),
        backbone_dims: Sequence[int] = (256,),
        head_dims: Sequence[Sequence[int]] = ((256, 128), (256, 128)),
        tactile_encoder_dims: Sequence[int] = (128,),
        tactile_latent_dim: int = 32,
        privileged_encoder_dims: Sequence[int] = (256, 128),
        history_encoder_dims: Sequence[int] = (512, 256, 128),
        latent_dim: int = 96,
        activation: str = "elu",
        obs_normalization: bool = True,
        distribution_cfg: dict | None = None,
    ) -> None:
        super().__init__()
        if sum(head_outputs) != output_dim:
            raise ValueError(f"Head outputs {tuple(head_outputs)} do not add up to the {output_dim} actions")
        self.head_outputs = list(head_outputs)
        self.obs_groups = list(obs_groups[obs_set])
        self.tactile_groups = list(obs_groups.get("tactile", []))
        self.history_groups = list(obs_groups["history"])
        self.privileged_groups = list(obs_groups["privileged"])
        self.obs_dim = _group_dim(obs, self.obs_groups)
        self.tactile_dim = _group_dim(obs, self.tactile_groups)
        self.history_dim = _group_dim(obs, self.history_groups)
        self.privileged_dim = _group_dim(obs, self.privileged_groups)
        self.obs_normalization = obs_normalization
        # Tactile maps arrive already normalised to [0, 1] per frame (the paper's sim-to-real scheme): no statistics.
        self.obs_normalizer = _normalizer(self.obs_dim, obs_normalization)
        self.history_normalizer = _normalizer(self.history_dim, obs_normalization)
        self.privileged_normalizer = _normalizer(self.privileged_dim, obs_normalization)
        self.tactile_encoder = (
            mlp(self.tactile_dim, tactile_encoder_dims, tactile_latent_dim, activation) if self.tactile_groups else None
        )
        self.history_encoder = mlp(self.history_dim, history_encoder_dims, latent_dim, activation)
        self.privileged_encoder = mlp(self.privileged_dim, privileged_encoder_dims, latent_dim, activation)
        input_dim = self.obs_dim + (tactile_latent_dim if self.tactile_groups else 0) + latent_dim
        self.mlp = BranchedMlp(input_dim, backbone_dims, head_dims, head_outputs, activation)
        dist_class, dist_cfg = resolve_class(distribution_cfg or {"class_name": "GaussianDistribution"})
        self.distribution = dist_class(output_dim, **dist_cfg)
        if not isinstance(self.distribution, GaussianDistribution):
            raise TypeError("Per-head log-probabilities need a Gaussian action distribution")
        self.use_privileged_latent = False

    def _cat(self, obs: TensorDict, groups: list[str]) -> torch.Tensor:
        return torch.cat([obs[group] for group in groups], dim=-1)

    def privileged_latent(self, obs: TensorDict) -> torch.Tensor:
        return self.privileged_encoder(self.privileged_normalizer(self._cat(obs, self.privileged_groups)))

    def history_latent(self, obs: TensorDict) -> torch.Tensor:
        return self.history_encoder(self.history_normalizer(self._cat(obs, self.history_groups)))

    def policy_context(self, obs: TensorDict) -> torch.Tensor:
        """(batch, obs_dim [+ tactile_latent_dim]) the backbone input before the environment latent: normalised
        proprio + commands, then the tactile latent."""
        parts = [self.obs_normalizer(self._cat(obs, self.obs_groups))]
        if self.tactile_encoder is not None:
            parts.append(self.tactile_encoder(self._cat(obs, self.tactile_groups)))
        return torch.cat(parts, dim=-1)

    def get_latent(self, obs: TensorDict, env_latent: torch.Tensor | None = None) -> torch.Tensor:
        """The backbone input: ``policy_context`` and the environment latent; ``env_latent`` (batch, latent_dim)
        given by the caller is used as is (the PPO update already has the privileged one)."""
        if env_latent is None:
            env_latent = self.privileged_latent(obs) if self.use_privileged_latent else self.history_latent(obs)
        return torch.cat((self.policy_context(obs), env_latent), dim=-1)

    def frozen_mean(self, context: torch.Tensor, env_latent: torch.Tensor) -> torch.Tensor:
        """(batch, actions) means of the policy MLP on detached weights for a ``policy_context`` and a (batch,
        latent_dim) environment latent: a loss on the result trains whatever made its inputs and leaves the policy's
        grads alone."""
        weights = {name: p.detach() for name, p in self.mlp.named_parameters()}
        return torch.func.functional_call(self.mlp, weights, (torch.cat((context, env_latent), dim=-1),))

    def forward(
        self,
        obs: TensorDict,
        masks: torch.Tensor | None = None,
        hidden_state: None = None,
        stochastic_output: bool = False,
    ) -> torch.Tensor:
        mean = self.mlp(self.get_latent(obs))
        if not stochastic_output:
            return mean
        self.distribution.update(mean)
        return reparameterised_sample(mean, self.distribution.std)

    def head_log_prob(self, actions: torch.Tensor) -> torch.Tensor:
        """Log-probabilities (batch, num_heads) under the last distribution: per-dimension terms summed per head."""
        per_dim = torch.distributions.Normal(*self.distribution.params).log_prob(actions)
        return torch.stack([part.sum(dim=-1) for part in per_dim.split(self.head_outputs, dim=-1)], dim=-1)

    def get_output_log_prob(self, outputs: torch.Tensor) -> torch.Tensor:
        return self.distribution.log_prob(outputs)

    def get_kl_divergence(
        self, old_params: tuple[torch.Tensor, ...], new_params: tuple[torch.Tensor, ...]
    ) -> torch.Tensor:
        return self.distribution.kl_divergence(old_params, new_params)

    @property
    def output_mean(self) -> torch.Tensor:
        return self.distribution.mean

    @property
    def output_std(self) -> torch.Tensor:
        return self.distribution.std

    @property
    def output_entropy(self) -> torch.Tensor:
        return self.distribution.entropy

    @property
    def output_distribution_params(self) -> tuple[torch.Tensor, ...]:
        return self.distribution.params

    def update_normalization(self, obs: TensorDict) -> None:
        if self.obs_normalization:
            _update(self.obs_normalizer, self._cat(obs, self.obs_groups))
            _update(self.history_normalizer, self._cat(obs, self.history_groups))
            _update(self.privileged_normalizer, self._cat(obs, self.privileged_groups))

    def reset(self, dones: torch.Tensor | None = None, hidden_state: None = None) -> None:
        """Feed-forward: nothing to reset (rsl_rl calls this after every step)."""

    def get_hidden_state(self) -> None:
        return None

    def detach_hidden_state(self, dones: torch.Tensor | None = None) -> None:
        """Feed-forward: no hidden state."""

    def as_jit(self) -> nn.Module:
        """The deployment policy, for ``OnPolicyRunner.export_policy_to_jit``."""
        return DeployPolicy(self)

    def as_onnx(self, verbose: bool = False) -> nn.Module:
        """The deployment policy, for ``OnPolicyRunner.export_policy_to_onnx``."""
        return DeployPolicy(self)


class DeployPolicy(nn.Module):
    """The actor's history path on one flat vector [actor groups | tactile groups | history groups]: what runs on
    the robot. A deep copy, so exporting never touches the training model."""

    input_names: ClassVar[list[str]] = ["obs"]
    output_names: ClassVar[list[str]] = ["actions"]

    def __init__(self, actor: TacLocoActor) -> None:
        super().__init__()
        self.obs_dim = actor.obs_dim
        self.tactile_dim = actor.tactile_dim
        self.history_dim = actor.history_dim
        self.input_size = actor.obs_dim + actor.tactile_dim + actor.history_dim
        self.obs_normalizer = copy.deepcopy(actor.obs_normalizer)
        self.history_normalizer = copy.deepcopy(actor.history_normalizer)
        self.tactile_encoder = copy.deepcopy(actor.tactile_encoder) if actor.tactile_encoder is not None else None
        self.history_encoder = copy.deepcopy(actor.history_encoder)
        self.mlp = copy.deepcopy(actor.mlp)

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        tactile_end = self.obs_dim + self.tactile_dim
        parts = [self.obs_normalizer(obs[:, : self.obs_dim])]
        if self.tactile_encoder is not None:
            parts.append(self.tactile_encoder(obs[:, self.obs_dim : tactile_end]))
        parts.append(self.history_encoder(self.history_normalizer(obs[:, tactile_end:])))
        return self.mlp(torch.cat(parts, dim=-1))

    @torch.jit.export
    def reset(self) -> None:
        """Stateless; kept for rsl_rl's exported-policy interface."""

    def get_dummy_inputs(self) -> tuple[torch.Tensor]:
        return (torch.zeros(1, self.input_size),)


class TwoHeadCritic(nn.Module):
    """Critic on the ``obs_groups[obs_set]`` observations with one value head per reward group."""

    is_recurrent: bool = False

    def __init__(
        self,
        obs: TensorDict,
        obs_groups: dict[str, list[str]],
        obs_set: str,
        output_dim: int,
        backbone_dims: Sequence[int] = (256,),
        head_dims: Sequence[Sequence[int]] = ((256, 128, 64), (256, 128, 64)),
        activation: str = "elu",
        obs_normalization: bool = True,
    ) -> None:
        super().__init__()
        if len(head_dims) != output_dim:
            raise ValueError(f"{len(head_dims)} value heads for {output_dim} reward groups")
        self.obs_groups = list(obs_groups[obs_set])
        self.obs_dim = _group_dim(obs, self.obs_groups)
        self.obs_normalization = obs_normalization
        self.obs_normalizer = _normalizer(self.obs_dim, obs_normalization)
        self.mlp = BranchedMlp(self.obs_dim, backbone_dims, head_dims, [1] * output_dim, activation)

    def forward(self, obs: TensorDict, masks: torch.Tensor | None = None, hidden_state: None = None) -> torch.Tensor:
        return self.mlp(self.obs_normalizer(torch.cat([obs[group] for group in self.obs_groups], dim=-1)))

    def update_normalization(self, obs: TensorDict) -> None:
        if self.obs_normalization:
            _update(self.obs_normalizer, torch.cat([obs[group] for group in self.obs_groups], dim=-1))

    def reset(self, dones: torch.Tensor | None = None, hidden_state: None = None) -> None:
        """Feed-forward: nothing to reset."""

    def get_hidden_state(self) -> None:
        return None
