"""The skeleton every manager shares: static checks of its config, terms bound to the env, reset hooks, episode log."""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Iterable
from typing import TYPE_CHECKING, Any, TypeVar

import torch

from tac_loco.managers.term_resolution import Term, TermSpec

if TYPE_CHECKING:
    from tac_loco.envs.manager_based_rl_env import ManagerBasedRlEnv

T = TypeVar("T")


class ManagerBase(ABC):
    """``resolve(cfg)`` checks a config without the simulation (the env calls it first, so mistakes surface before
    the slow build); the constructor binds the resolved terms to the env; ``reset(env_mask)`` runs the manager's own
    reset and every term's, and returns the episode log entries (0-dim tensors, means over ``env_mask``)."""

    term_kind = "term"
    """How lookup errors name this manager's terms (e.g. ``command``, ``event term``)."""

    def __init__(self, cfg: Any, env: ManagerBasedRlEnv, specs: Iterable[TermSpec]) -> None:
        self.cfg = cfg
        self._env = env
        self._bound: list[Term] = [spec.build(env) for spec in specs]

    @staticmethod
    @abstractmethod
    def resolve(cfg: Any) -> Any:
        """The term specs of ``cfg``; raises ``TermCfgError`` naming the bad group, term or key."""

    @property
    def term_names(self) -> list[str]:
        return [term.name for term in self._bound]

    def get_term(self, name: str) -> Any:
        """The instance of a class term (a command, a stateful monitor, the object's pull), by name."""
        for term in self._bound:
            if term.name == name:
                return term.instance
        raise KeyError(f"unknown {self.term_kind} '{name}'; allowed: {[term.name for term in self._bound]}")

    def instances_of(self, cls: type[T]) -> list[T]:
        """The instances of class terms of type ``cls``, in config order (a term found by what it is, not its name)."""
        return [term.instance for term in self._bound if isinstance(term.instance, cls)]

    def reset(self, env_mask: torch.Tensor) -> dict[str, torch.Tensor]:
        """The manager's episode statistics, then its buffers and its terms reset for the envs of ``env_mask``."""
        log = self._reset_buffers(env_mask)
        return log | self._reset_terms(self._bound, env_mask)

    def _reset_buffers(self, env_mask: torch.Tensor) -> dict[str, torch.Tensor]:
        """Log the ending episodes and reset the manager's own per-env state; nothing by default."""
        return {}

    @staticmethod
    def _reset_terms(terms: Iterable[Term], env_mask: torch.Tensor) -> dict[str, torch.Tensor]:
        """Forward the reset to each term; a class term's returned metrics are logged as ``Metrics/<term>/<key>``."""
        log = {}
        for term in terms:
            for key, value in (term.reset(env_mask) or {}).items():
                log[f"Metrics/{term.name}/{key}"] = value
        return log
