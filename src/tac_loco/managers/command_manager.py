"""Commands: per-env goals (body velocity, end-effector trajectory, ...) resampled on a timer and at reset."""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import TYPE_CHECKING

import torch

from tac_loco.managers.manager_term_cfg import ManagerTermCfg
from tac_loco.managers.term_resolution import Term, TermCfgError, resolve_term

if TYPE_CHECKING:
    from tac_loco.envs.manager_based_rl_env import ManagerBasedRlEnv


class CommandTerm(ABC):
    """Per-env command state. Built as ``Term(cfg, env)``; subclasses set ``self.command`` (num_envs, dim)."""

    command: torch.Tensor

    def __init__(self, cfg: CommandTermCfg, env: ManagerBasedRlEnv) -> None:
        self.cfg = cfg
        self.env = env

    @abstractmethod
    def resample(self, env_ids: torch.Tensor) -> None:
        """Draw new commands for ``env_ids``; the config's ``params`` arrive as keyword arguments."""

    def update(self) -> None:
        """Advance time-varying commands (e.g. a trajectory) by one control step; constant commands keep theirs."""

    def reset(self, env_ids: torch.Tensor) -> dict[str, torch.Tensor]:
        """Episode metrics of the ending episodes (e.g. mean tracking error), logged as ``Metrics/<name>/<key>``."""
        return {}


@dataclass(kw_only=True)
class CommandTermCfg(ManagerTermCfg):
    """A command term: ``func`` is a ``CommandTerm`` subclass; ``params`` go to its ``resample``."""

    resampling_time_range: tuple[float, float]
    """Seconds between resamplings, drawn per env; a range past the episode length samples once per episode."""


class CommandManager:
    """Keeps a due step per term and env and resamples the envs whose step has come."""

    @staticmethod
    def resolve(cfg: dict[str, CommandTermCfg]) -> list:
        specs = []
        for name, term in cfg.items():
            label = f"command term '{name}'"
            low, high = term.resampling_time_range
            if not 0.0 < low <= high:
                raise TermCfgError(f"{label}: resampling_time_range must satisfy 0 < low <= high, got {(low, high)}")
            specs.append(resolve_term(label, name, term, positional=("env_ids",), method="resample", base=CommandTerm))
        return specs

    def __init__(self, cfg: dict[str, CommandTermCfg], env: ManagerBasedRlEnv) -> None:
        self.cfg = cfg
        self._terms: list[Term] = [spec.build(env) for spec in self.resolve(cfg)]
        self._env = env
        self._due_step = {
            term.name: torch.zeros(env.num_envs, dtype=torch.long, device=env.device) for term in self._terms
        }
        self._earliest_due = {term.name: 0 for term in self._terms}
        """Host-side lower bound of each term's due steps: below it no env is due, and ``compute`` skips the
        device check, which would otherwise synchronise the host with the GPU every step."""

    @property
    def term_names(self) -> list[str]:
        return [term.name for term in self._terms]

    def get_command(self, name: str) -> torch.Tensor:
        return self.get_term(name).command

    def get_term(self, name: str) -> CommandTerm:
        for term in self._terms:
            if term.name == name:
                return term.instance
        raise KeyError(f"unknown command '{name}'; allowed: {self.term_names}")

    def compute(self) -> None:
        counter = self._env.common_step_counter
        for term in self._terms:
            if counter >= self._earliest_due[term.name]:
                due = self._due_step[term.name]
                env_ids = (due <= counter).nonzero().squeeze(-1)
                if env_ids.numel() > 0:
                    self._resample(term, env_ids)
                self._earliest_due[term.name] = int(due.min())
            term.invoke("update")

    def reset(self, env_ids: torch.Tensor) -> dict[str, torch.Tensor]:
        log = {}
        for term in self._terms:
            for key, value in (term.reset(env_ids) or {}).items():
                log[f"Metrics/{term.name}/{key}"] = value
            self._resample(term, env_ids)
        return log

    def _resample(self, term: Term, env_ids: torch.Tensor) -> None:
        """Timers count whole control steps, so they are exact and the reset step does not count."""
        seconds = torch.empty(len(env_ids), device=env_ids.device).uniform_(*term.cfg.resampling_time_range)
        steps = (seconds / self._env.step_dt).round().clamp(min=1).long()
        self._due_step[term.name][env_ids] = self._env.common_step_counter + steps
        fewest_steps = max(round(term.cfg.resampling_time_range[0] / self._env.step_dt) - 1, 1)  # float32 draws
        bound = self._env.common_step_counter + fewest_steps
        self._earliest_due[term.name] = min(self._earliest_due[term.name], bound)
        term(env_ids)
