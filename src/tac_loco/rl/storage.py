"""Rollout storage with one column per reward group.

rsl_rl's ``RolloutStorage`` keeps rewards, values, returns, advantages and log-probabilities as (T, N, 1). Here they
are (T, N, G): column g is reward group g for the first four and action head g for the log-probabilities (the heads
are ordered like the groups: legs for "loco", arm + gripper for "manip"). The inherited mini-batch generator flattens
them to (T * N, G) unchanged.
"""

from __future__ import annotations

import torch
from rsl_rl.storage import RolloutStorage
from tensordict import TensorDict


class GroupRolloutStorage(RolloutStorage):
    """Feed-forward RL storage whose reward-side buffers carry ``num_groups`` columns."""

    distribution_params: tuple[torch.Tensor, ...] | None  # set by rsl_rl's constructor, filled on the first step

    def __init__(
        self,
        num_envs: int,
        num_transitions_per_env: int,
        obs: TensorDict,
        actions_shape: tuple[int, ...] | list[int],
        num_groups: int = 2,
        device: str = "cpu",
    ) -> None:
        super().__init__("rl", num_envs, num_transitions_per_env, obs, actions_shape, device)
        self.num_groups = num_groups
        shape = (num_transitions_per_env, num_envs, num_groups)
        self.rewards = torch.zeros(shape, device=device)
        self.values = torch.zeros(shape, device=device)
        self.returns = torch.zeros(shape, device=device)
        self.advantages = torch.zeros(shape, device=device)
        self.actions_log_prob = torch.zeros(shape, device=device)

    def add_transition(self, transition: RolloutStorage.Transition) -> None:
        """Store one step; ``rewards``, ``values`` and ``actions_log_prob`` are (N, G)."""
        if self.step >= self.num_transitions_per_env:
            raise OverflowError("Rollout buffer overflow! You should call clear() before adding new transitions.")
        self.observations[self.step].copy_(transition.observations)
        self.actions[self.step].copy_(transition.actions)
        self.rewards[self.step].copy_(transition.rewards)
        self.dones[self.step].copy_(transition.dones.view(-1, 1))
        self.values[self.step].copy_(transition.values)
        self.actions_log_prob[self.step].copy_(transition.actions_log_prob)
        if self.distribution_params is None:
            self.distribution_params = tuple(
                torch.zeros(self.num_transitions_per_env, *p.shape, device=self.device)
                for p in transition.distribution_params
            )
        for buffer, p in zip(self.distribution_params, transition.distribution_params, strict=True):
            buffer[self.step].copy_(p)
        self.step += 1
