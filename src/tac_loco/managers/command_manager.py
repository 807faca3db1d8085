"""Commands: per-env goals (body velocity, end-effector trajectory, ...) resampled on a timer and at reset."""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import torch

from tac_loco.managers.manager_base import ManagerBase
from tac_loco.managers.manager_term_cfg import ManagerTermCfg
from tac_loco.managers.term_resolution import Term, TermCfgError, resolve_term

if TYPE_CHECKING:
    from tac_loco.envs.manager_based_rl_env import ManagerBasedRlEnv


class CommandTerm(ABC):
    """Per-env command state. Built as ``Term(cfg, env)``; subclasses set ``self.command`` (num_envs, dim).

    ``resample`` and ``reset`` get ``env_mask`` (N,) bool: they draw for all envs and keep the draws where the mask
    is set, without reading the mask back to the host (on CUDA they run on every step, usually with an all-False
    mask, which must change nothing)."""

    command: torch.Tensor

    def __init__(self, cfg: CommandTermCfg, env: ManagerBasedRlEnv) -> None:
        self.cfg = cfg
        self.env = env

    @abstractmethod
    def resample(self, env_mask: torch.Tensor, *args: Any, **params: Any) -> None:  # any params: subclasses name theirs
        """Draw new commands for the envs of ``env_mask``; the config's ``params`` arrive as keyword arguments."""

    def update(self) -> None:  # noqa: B027  (an optional hook: constant commands keep the no-op)
        """Advance time-varying commands (e.g. a trajectory) by one control step; constant commands keep theirs."""

    def reset(self, env_mask: torch.Tensor) -> dict[str, torch.Tensor]:
        """Episode metrics of the ending episodes (0-dim means over ``env_mask``, e.g. the mean tracking error),
        logged as ``Metrics/<name>/<key>``."""
        return {}


@dataclass(kw_only=True)
class CommandTermCfg(ManagerTermCfg):
    """A command term: ``func`` is a ``CommandTerm`` subclass; ``params`` go to its ``resample``."""

    resampling_time_range: tuple[float, float]
    """Seconds between resamplings, drawn per env; a range past the episode length samples once per episode."""


class CommandManager(ManagerBase):
    """Keeps a due step per term and env and resamples the envs whose step has come."""

    term_kind = "command"

    @staticmethod
    def resolve(cfg: dict[str, CommandTermCfg]) -> list:
        specs = []
        for name, term in cfg.items():
            label = f"command term '{name}'"
            low, high = term.resampling_time_range
            if not 0.0 < low <= high:
                raise TermCfgError(f"{label}: resampling_time_range must satisfy 0 < low <= high, got {(low, high)}")
            specs.append(resolve_term(label, name, term, positional=("env_mask",), method="resample", base=CommandTerm))
        return specs

    def __init__(self, cfg: dict[str, CommandTermCfg], env: ManagerBasedRlEnv) -> None:
        super().__init__(cfg, env, self.resolve(cfg))
        self._terms: list[Term[CommandTermCfg]] = self._bound
        self._due_step = {
            term.name: torch.zeros(env.num_envs, dtype=torch.long, device=env.device) for term in self._terms
        }

    def get_command(self, name: str) -> torch.Tensor:
        return self.get_term(name).command

    def compute(self, reset_mask: torch.Tensor | None = None) -> None:
        """Resample the envs whose timer ran out and those of ``reset_mask`` (N,) bool (the envs the step's reset
        started), in one masked draw; then advance every command by one step.

        Without host checks (CUDA) every term resamples on every step, masked: the same work at every step, so the
        step can be captured as a CUDA graph (the timers count on the device, ``env.step_count``). Folding the reset
        envs into the timer's draw halves that work: the env step's resample ran twice per step before."""
        for term in self._terms:
            due_mask = self._due_step[term.name] <= self._env.step_count
            if reset_mask is not None:
                due_mask |= reset_mask
            if not self._env.host_checks or due_mask.any():
                self._resample(term, due_mask)
            term.invoke("update")

    def resample(self, env_mask: torch.Tensor) -> None:
        """Fresh commands (and timers) for the envs of ``env_mask``, term by term. ``reset`` (the base manager's)
        only logs the ending episodes' metrics: the new commands come from here (a reset outside a step) or from
        the step's ``compute(reset_mask)``."""
        for term in self._terms:
            self._resample(term, env_mask)

    def _resample(self, term: Term[CommandTermCfg], env_mask: torch.Tensor) -> None:
        """Timers count whole control steps, so they are exact and the reset step does not count."""
        seconds = torch.empty(self._env.num_envs, device=env_mask.device).uniform_(*term.cfg.resampling_time_range)
        steps = (seconds / self._env.step_dt).round().clamp(min=1).long()
        due = self._due_step[term.name]
        torch.where(env_mask, self._env.step_count + steps, due, out=due)
        term(env_mask)
