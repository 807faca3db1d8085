"""Terminations: failure terms and time-out terms, plus the envs whose simulated state went non-finite."""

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

NONFINITE = "nonfinite"
"""The built-in failure for envs whose physics state went NaN/inf; logged like a term."""
NONFINITE_ACTION = "nonfinite_action"
"""The built-in failure for envs whose action held a NaN/inf (replaced by zeros before it reached the simulation)."""
RESERVED = (NONFINITE, NONFINITE_ACTION)


@dataclass(kw_only=True)
class TerminationTermCfg(ManagerTermCfg):
    """``func(env, **params) -> (num_envs,) bool``."""

    time_out: bool = False
    """A time-out ends the episode without a terminal state, so PPO bootstraps the value there."""


class TerminationManager(ManagerBase):
    """Combines the terms into ``terminated`` (failures) and ``time_outs``; ``dones`` is their union.

    An env that both fails and times out counts as failed only, so its value is never bootstrapped.
    """

    term_kind = "termination term"

    @staticmethod
    def resolve(cfg: dict[str, TerminationTermCfg]) -> list:
        specs = []
        for name, term in cfg.items():
            if name in RESERVED:
                raise TermCfgError(
                    f"termination term '{name}': the names {list(RESERVED)} are reserved for non-finite states and "
                    "actions"
                )
            specs.append(resolve_term(f"termination term '{name}'", name, term, positional=("env",)))
        return specs

    def __init__(self, cfg: dict[str, TerminationTermCfg], env: ManagerBasedRlEnv) -> None:
        super().__init__(cfg, env, self.resolve(cfg))
        self._terms: list[Term[TerminationTermCfg]] = self._bound
        num_envs = env.num_envs
        time_outs = [t.cfg.time_out for t in self._terms] + [False] * len(RESERVED)
        self._is_time_out = torch.tensor(time_outs, device=env.device)
        self.term_dones = torch.zeros(num_envs, len(self.term_names), dtype=torch.bool, device=env.device)
        """The last step's value of every term, (num_envs, num_terms + 2); the last two columns are ``nonfinite``
        and ``nonfinite_action``: they tell which envs went non-finite, with no index list read back to the host."""
        self.terminated = torch.zeros(num_envs, dtype=torch.bool, device=env.device)
        self.time_outs = torch.zeros_like(self.terminated)

    @property
    def term_names(self) -> list[str]:
        """The configured terms, then the built-in non-finite failures."""
        return [term.name for term in self._terms] + list(RESERVED)

    @property
    def dones(self) -> torch.Tensor:
        return self.terminated | self.time_outs

    def compute(self, nonfinite: torch.Tensor, nonfinite_action: torch.Tensor) -> torch.Tensor:
        """The dones of this step; ``nonfinite`` (num_envs,) bool comes from the simulation, ``nonfinite_action``
        (num_envs,) bool from the action manager."""
        shape = (self._env.num_envs,)
        values = []
        for term in self._terms:
            value = term(self._env)
            if value.shape != shape or value.dtype != torch.bool:
                raise TermError(
                    f"{term.label} must return a bool tensor of shape {shape}, got {value.dtype} {tuple(value.shape)}"
                )
            values.append(value)
        self.term_dones = torch.stack([*values, nonfinite, nonfinite_action], dim=1)
        self.terminated = (self.term_dones & ~self._is_time_out).any(dim=1)
        self.time_outs = (self.term_dones & self._is_time_out).any(dim=1) & ~self.terminated
        return self.dones

    def _reset_buffers(self, env_mask: torch.Tensor) -> dict[str, torch.Tensor]:
        """The fraction of the envs in ``env_mask`` that each term ended, as ``Episode_Termination/<name>`` (the
        class terms' episode metrics follow, as ``Metrics/<name>/<key>``)."""
        fractions = masked_mean(self.term_dones.float(), env_mask).unbind()
        return {f"Episode_Termination/{name}": value for name, value in zip(self.term_names, fractions, strict=True)}
