"""Events: randomisation and resets, run once at startup, at every env reset, or on a per-env timer."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import torch

from tac_loco.managers.manager_base import ManagerBase
from tac_loco.managers.manager_term_cfg import ManagerTermCfg
from tac_loco.managers.term_resolution import Term, TermCfgError, TermError, resolve_term

if TYPE_CHECKING:
    from tac_loco.envs.manager_based_rl_env import ManagerBasedRlEnv

EVENT_MODES = ("startup", "reset", "interval")
RESET_STATE_KEYS = ("joint_pos", "joint_vel", "root_pose", "root_vel")
"""What a ``reset`` event may return: initial-state overrides for ``sim.reset_masked``."""


@dataclass(kw_only=True)
class EventTermCfg(ManagerTermCfg):
    """``func(env, env_mask, **params)`` with ``env_mask`` (N,) bool: the envs the event applies to.

    Terms act on all envs and keep the result only where the mask is set (``torch.where``, ``masked_fill_``): on
    CUDA no host check decides whether any env is selected, so reset events run on every step, usually with an
    all-False mask, which must change nothing. Random draws are made for all N envs.

    A ``reset`` event may return a dict of initial-state overrides (keys from ``RESET_STATE_KEYS``, values with one
    row per env, (N, ...)): the env merges them and resets the simulation once, so randomising the initial pose
    costs no second reset. Other events return None.
    """

    mode: str
    """``startup``: once for all envs after construction; ``reset``: for the envs being reset, before the
    simulation is reset; ``interval``: whenever an env's timer runs out."""
    interval_range_s: tuple[float, float] | None = None
    """Seconds between two ``interval`` events, drawn per env after each event and at reset."""


class EventManager(ManagerBase):
    """Runs event terms by mode; ``interval`` terms keep a due step per env, restarted at reset."""

    term_kind = "event term"

    @staticmethod
    def resolve(cfg: dict[str, EventTermCfg]) -> list:
        specs = []
        for name, term in cfg.items():
            label = f"event term '{name}'"
            if term.mode not in EVENT_MODES:
                raise TermCfgError(f"{label}: unknown mode '{term.mode}'; allowed: {list(EVENT_MODES)}")
            if term.mode == "interval":
                if term.interval_range_s is None or not 0.0 < term.interval_range_s[0] <= term.interval_range_s[1]:
                    raise TermCfgError(
                        f"{label}: mode 'interval' needs interval_range_s with 0 < low <= high, "
                        f"got {term.interval_range_s}"
                    )
            elif term.interval_range_s is not None:
                raise TermCfgError(f"{label}: interval_range_s is only used by mode 'interval', not '{term.mode}'")
            specs.append(resolve_term(label, name, term, positional=("env", "env_mask")))
        return specs

    def __init__(self, cfg: dict[str, EventTermCfg], env: ManagerBasedRlEnv) -> None:
        super().__init__(cfg, env, self.resolve(cfg))
        self.terms_by_mode: dict[str, list[Term[EventTermCfg]]] = {
            mode: [t for t in self._bound if t.cfg.mode == mode] for mode in EVENT_MODES
        }
        self._due_step = {
            term.name: torch.zeros(env.num_envs, dtype=torch.long, device=env.device)
            for term in self.terms_by_mode["interval"]
        }
        self._all_envs = torch.ones(env.num_envs, dtype=torch.bool, device=env.device)
        for term in self.terms_by_mode["interval"]:
            self._restart_timer(term, self._all_envs)

    @property
    def term_names(self) -> list[str]:
        return [term.name for terms in self.terms_by_mode.values() for term in terms]

    def apply_startup(self) -> None:
        for term in self.terms_by_mode["startup"]:
            term(self._env, self._all_envs)

    def apply_interval(self) -> bool:
        """Run the interval events on the envs whose timer ran out; True if any ran (the simulation state may then
        have changed). Without host checks (CUDA) every interval term runs on every step, masked."""
        applied = False
        for term in self.terms_by_mode["interval"]:
            due = self._due_step[term.name] <= self._env.step_count
            if self._env.host_checks and not due.any():
                continue
            term(self._env, due)
            self._restart_timer(term, due)
            applied = True
        return applied

    def apply_reset(self, env_mask: torch.Tensor) -> dict[str, torch.Tensor]:
        """Apply the ``reset`` events to ``env_mask``; returns the union of their initial-state overrides."""
        state: dict[str, torch.Tensor] = {}
        for term in self.terms_by_mode["reset"]:
            overrides = term(self._env, env_mask)
            if overrides is None:
                continue
            if not isinstance(overrides, dict) or not set(overrides) <= set(RESET_STATE_KEYS):
                raise TermError(f"{term.label} must return None or a dict with keys from {list(RESET_STATE_KEYS)}")
            short = [key for key, value in overrides.items() if value.shape[0] != self._env.num_envs]
            if short:
                raise TermError(f"{term.label} must return one row per env ({self._env.num_envs}) for {short}")
            clash = set(overrides) & set(state)
            if clash:
                raise TermError(f"{term.label} sets {sorted(clash)} that an earlier reset event already set")
            state.update(overrides)
        return state

    def reset(self, env_mask: torch.Tensor) -> dict[str, torch.Tensor]:
        """Restart the interval timers of the envs in ``env_mask``, then reset the terms (in mode order)."""
        for term in self.terms_by_mode["interval"]:
            self._restart_timer(term, env_mask)
        return self._reset_terms([term for terms in self.terms_by_mode.values() for term in terms], env_mask)

    def _restart_timer(self, term: Term[EventTermCfg], env_mask: torch.Tensor) -> None:
        """Timers count whole control steps, so they are exact and the reset step does not count."""
        interval = term.cfg.interval_range_s
        assert interval is not None, "resolve() requires interval_range_s of every 'interval' term"
        seconds = torch.empty(self._env.num_envs, device=env_mask.device).uniform_(*interval)
        steps = (seconds / self._env.step_dt).round().clamp(min=1).long()
        due = self._due_step[term.name]
        torch.where(env_mask, self._env.step_count + steps, due, out=due)
