"""Terminations: failure terms and time-out terms, plus the envs whose simulated state went non-finite."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import torch

from tac_loco.managers.manager_term_cfg import ManagerTermCfg
from tac_loco.managers.term_resolution import Term, TermCfgError, TermError, resolve_term

if TYPE_CHECKING:
    from tac_loco.envs.manager_based_rl_env import ManagerBasedRlEnv

NONFINITE = "nonfinite"
"""The built-in failure for envs whose physics state went NaN/inf; logged like a term."""


@dataclass(kw_only=True)
class TerminationTermCfg(ManagerTermCfg):
    """``func(env, **params) -> (num_envs,) bool``."""

    time_out: bool = False
    """A time-out ends the episode without a terminal state, so PPO bootstraps the value there."""


class TerminationManager:
    """Combines the terms into ``terminated`` (failures) and ``time_outs``; ``dones`` is their union.

    An env that both fails and times out counts as failed only, so its value is never bootstrapped.
    """

    @staticmethod
    def resolve(cfg: dict[str, TerminationTermCfg]) -> list:
        specs = []
        for name, term in cfg.items():
            if name == NONFINITE:
                raise TermCfgError(f"termination term '{name}': the name is reserved for non-finite simulation states")
            specs.append(resolve_term(f"termination term '{name}'", name, term, positional=("env",)))
        return specs

    def __init__(self, cfg: dict[str, TerminationTermCfg], env: ManagerBasedRlEnv) -> None:
        self.cfg = cfg
        self._env = env
        self._terms: list[Term] = [spec.build(env) for spec in self.resolve(cfg)]
        self.term_names = [term.name for term in self._terms] + [NONFINITE]
        num_envs = env.num_envs
        self._is_time_out = torch.tensor([t.cfg.time_out for t in self._terms] + [False], device=env.device)
        self.term_dones = torch.zeros(num_envs, len(self.term_names), dtype=torch.bool, device=env.device)
        """The last step's value of every term (the last column is ``nonfinite``), (num_envs, num_terms + 1)."""
        self.terminated = torch.zeros(num_envs, dtype=torch.bool, device=env.device)
        self.time_outs = torch.zeros_like(self.terminated)

    @property
    def dones(self) -> torch.Tensor:
        return self.terminated | self.time_outs

    def get_term(self, name: str) -> object:
        """The instance of a class term (e.g. a stateful monitor other code reads), by name."""
        for term in self._terms:
            if term.name == name:
                return term.instance
        raise KeyError(f"unknown termination term '{name}'; allowed: {[term.name for term in self._terms]}")

    def compute(self, nonfinite: torch.Tensor) -> torch.Tensor:
        """The dones of this step; ``nonfinite`` (num_envs,) bool comes from the simulation."""
        shape = (self._env.num_envs,)
        values = []
        for term in self._terms:
            value = term(self._env)
            if value.shape != shape or value.dtype != torch.bool:
                raise TermError(
                    f"{term.label} must return a bool tensor of shape {shape}, got {value.dtype} {tuple(value.shape)}"
                )
            values.append(value)
        self.term_dones = torch.stack([*values, nonfinite], dim=1)
        self.terminated = (self.term_dones & ~self._is_time_out).any(dim=1)
        self.time_outs = (self.term_dones & self._is_time_out).any(dim=1) & ~self.terminated
        return self.dones

    def reset(self, env_ids: torch.Tensor) -> dict[str, torch.Tensor]:
        """Counts of resetting envs per term as ``Episode_Termination/<name>``, non-finite env ids, and the episode
        metrics a class term's ``reset`` returns, as ``Metrics/<name>/<key>``."""
        dones = self.term_dones[env_ids]
        counts = dones.sum(dim=0)
        log = {f"Episode_Termination/{name}": counts[index] for index, name in enumerate(self.term_names)}
        nonfinite_ids = env_ids[dones[:, -1]]
        if nonfinite_ids.numel() > 0:
            log["Sim/nonfinite_env_ids"] = nonfinite_ids
        for term in self._terms:
            for key, value in (term.reset(env_ids) or {}).items():
                log[f"Metrics/{term.name}/{key}"] = value
        return log
