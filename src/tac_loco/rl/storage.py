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

from tac_loco.utils.cuda_graph import copy_all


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
        """Store one step; ``rewards``, ``values`` and ``actions_log_prob`` are (N, G). The dozen copies run as one
        ``torch._foreach_copy_`` per dtype (``copy_all``): in a captured rollout, a few kernels a step instead of a
        copy node per buffer."""
        if self.step >= self.num_transitions_per_env:
            raise OverflowError("Rollout buffer overflow! You should call clear() before adding new transitions.")
        if self.distribution_params is None:
            self.distribution_params = tuple(
                torch.zeros(self.num_transitions_per_env, *p.shape, device=self.device)
                for p in transition.distribution_params
            )
        step = self.step
        keys = self.observations.keys(include_nested=True, leaves_only=True)
        copy_all([
            *((self.observations[key][step], transition.observations[key]) for key in keys),
            (self.actions[step], transition.actions),
            (self.rewards[step], transition.rewards),
            (self.dones[step], transition.dones.view(-1, 1)),
            (self.values[step], transition.values),
            (self.actions_log_prob[step], transition.actions_log_prob),
            *((buffer[step], p) for buffer, p in zip(self.distribution_params, transition.distribution_params,
                                                        strict=True)),
        ])
        self.step += 1
