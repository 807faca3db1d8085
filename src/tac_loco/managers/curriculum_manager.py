"""Curriculum: optional terms that adapt the task (ranges, weights) at every env reset."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import torch

from tac_loco.managers.manager_base import ManagerBase
from tac_loco.managers.manager_term_cfg import ManagerTermCfg
from tac_loco.managers.term_resolution import Term, resolve_term

if TYPE_CHECKING:
    from tac_loco.envs.manager_based_rl_env import ManagerBasedRlEnv


@dataclass(kw_only=True)
class CurriculumTermCfg(ManagerTermCfg):
    """``func(env, env_mask, **params) -> state | None`` with ``env_mask`` (N,) bool, the envs about to reset; a
    returned state (a 0-dim tensor) is logged as ``Curriculum/<name>``, a per-step value.

    On CUDA the term runs on every step, usually with an all-False mask, and must not read the mask back to the
    host; it should return its current state either way."""


class CurriculumManager(ManagerBase):
    """Runs every curriculum term on the envs about to reset, before their state is reset."""

    term_kind = "curriculum term"

    @staticmethod
    def resolve(cfg: dict[str, CurriculumTermCfg]) -> list:
        return [
            resolve_term(f"curriculum term '{name}'", name, term, positional=("env", "env_mask"))
            for name, term in cfg.items()
        ]

    def __init__(self, cfg: dict[str, CurriculumTermCfg], env: ManagerBasedRlEnv) -> None:
        super().__init__(cfg, env, self.resolve(cfg))
        self._terms: list[Term[CurriculumTermCfg]] = self._bound

    def compute(self, env_mask: torch.Tensor) -> dict[str, Any]:
        log = {}
        for term in self._terms:
            state = term(self._env, env_mask)
            if state is not None:
                log[f"Curriculum/{term.name}"] = state
        return log
