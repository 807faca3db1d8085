"""Rewards: named groups (``loco``, ``manip``) of weighted terms, each scaled by the control step."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import torch

from tac_loco.managers.manager_base import ManagerBase
from tac_loco.managers.manager_term_cfg import ManagerTermCfg
from tac_loco.managers.term_resolution import Term, TermCfgError, TermError, resolve_term
from tac_loco.utils.masked import masked_mean

if TYPE_CHECKING:
    from tac_loco.envs.manager_based_rl_env import ManagerBasedRlEnv


@dataclass(kw_only=True)
class RewardTermCfg(ManagerTermCfg):
    """``func(env, **params) -> (num_envs,)``; contributes ``weight * value * step_dt`` to its group."""

    weight: float


@dataclass(kw_only=True)
class RewardGroupCfg:
    """One reward stream; the multi-critic PPO gives each group its own value head."""

    terms: dict[str, RewardTermCfg]


class RewardManager(ManagerBase):
    """Per step: every term into an (num_envs, num_terms) buffer, summed per group and over groups.

    Episodic sums per term are kept so the mean over the envs that reset is logged as
    ``Episode_Reward/<group>/<term>`` (the sum over the episode, not normalised by its length).
    """

    term_kind = "reward term"

    @staticmethod
    def resolve(cfg: dict[str, RewardGroupCfg]) -> list:
        if not cfg:
            raise TermCfgError("rewards: no reward groups")
        specs = []
        for group_name, group in cfg.items():
            if not group.terms:
                raise TermCfgError(f"reward group '{group_name}' has no terms")
            for term_name, term in group.terms.items():
                label = f"reward term '{group_name}/{term_name}'"
                specs.append(resolve_term(label, f"{group_name}/{term_name}", term, positional=("env",)))
        return specs

    def __init__(self, cfg: dict[str, RewardGroupCfg], env: ManagerBasedRlEnv) -> None:
        super().__init__(cfg, env, self.resolve(cfg))
        self._terms: list[Term[RewardTermCfg]] = self._bound
        self.group_names = list(cfg)
        num_envs, device = env.num_envs, env.device
        self._group_of_term = torch.tensor(
            [self.group_names.index(name.split("/")[0]) for name in self.term_names], device=device
        )
        self._scales = torch.tensor([term.cfg.weight * env.step_dt for term in self._terms], device=device)
        self.step_reward = torch.zeros(num_envs, len(self._terms), device=device)
        """The last step's weighted, dt-scaled value of every term, (num_envs, num_terms)."""
        self.episode_sums = torch.zeros_like(self.step_reward)
        self.group_reward = torch.zeros(num_envs, len(self.group_names), device=device)
        """The last step's reward per group, (num_envs, num_groups) in the order of the config."""

    def compute(self, valid: torch.Tensor) -> torch.Tensor:
        """The scalar reward (num_envs,); envs where ``valid`` is False (a state gone non-finite) get zero."""
        shape = (self._env.num_envs,)
        values = []
        for term in self._terms:
            value = term(self._env)
            if value.shape != shape:
                raise TermError(f"{term.label} must return shape {shape}, got {tuple(value.shape)}")
            values.append(value)
        self.step_reward = torch.where(valid.unsqueeze(1), torch.stack(values, dim=1) * self._scales, 0.0)
        self.episode_sums += self.step_reward
        # index_add_ rather than a matrix product: cuBLAS costs ~90 us of launch overhead per call at this size.
        self.group_reward = torch.zeros_like(self.group_reward).index_add_(1, self._group_of_term, self.step_reward)
        return self.group_reward.sum(dim=1)

    def _reset_buffers(self, env_mask: torch.Tensor) -> dict[str, torch.Tensor]:
        """Each term's episode sum, averaged over the envs of ``env_mask``, as ``Episode_Reward/<group>/<term>``."""
        means = masked_mean(self.episode_sums, env_mask).unbind()
        log = {f"Episode_Reward/{name}": mean for name, mean in zip(self.term_names, means, strict=True)}
        self.episode_sums.masked_fill_(env_mask[:, None], 0.0)
        return log
