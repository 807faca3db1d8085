"""Actions: the policy output split into terms (e.g. legs, arm, gripper), each turned into joint targets."""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import TYPE_CHECKING

import gymnasium
import numpy as np
import torch

from tac_loco.managers.manager_base import ManagerBase
from tac_loco.managers.manager_term_cfg import ManagerTermCfg
from tac_loco.managers.term_resolution import TermCfgError, joint_ids, joint_index, resolve_term

if TYPE_CHECKING:
    from tac_loco.envs.manager_based_rl_env import ManagerBasedRlEnv


class ActionTerm(ABC):
    """One slice of the action vector, driving ``cfg.joint_names``.

    Built as ``Term(cfg, env)``; ``apply(actions, **params)`` runs once per control step before ``sim.step()``.
    """

    def __init__(self, cfg: ActionTermCfg, env: ManagerBasedRlEnv) -> None:
        self.cfg = cfg
        self.env = env
        self.joint_index = joint_index(env, cfg.joint_names)

    @property
    def action_dim(self) -> int:
        return len(self.cfg.joint_names)

    @abstractmethod
    def apply(self, actions: torch.Tensor) -> None:
        """Turn this term's (num_envs, action_dim) slice of the raw action into simulation inputs."""


class JointPositionAction(ActionTerm):
    """Joint position targets ``clip(a) * scale + offset``, clamped to the joint limits.

    The offset is the default pose when ``use_default_offset``, so a zero action holds the robot in it. Targets past
    the limits would only build up constraint forces, hence the clamp.
    """

    def __init__(self, cfg: ActionTermCfg, env: ManagerBasedRlEnv) -> None:
        super().__init__(cfg, env)
        sim = env.sim
        self.offset = sim.default_joint_pos[self.joint_index].clone() if cfg.use_default_offset else 0.0
        self.lower, self.upper = sim.joint_limits[self.joint_index].unbind(-1)
        self.targets = torch.zeros(env.num_envs, self.action_dim, device=env.device)

    def apply(self, actions: torch.Tensor) -> None:
        if self.cfg.clip is not None:
            actions = actions.clamp(*self.cfg.clip)
        self.targets = torch.clamp(actions * self.cfg.scale + self.offset, self.lower, self.upper)
        self.env.sim.data.joint_target[:, self.joint_index] = self.targets


@dataclass(kw_only=True)
class ActionTermCfg(ManagerTermCfg):
    """An action term: ``func`` is an ``ActionTerm`` subclass; ``params`` go to its ``apply``."""

    func: type[ActionTerm] | str = JointPositionAction
    joint_names: tuple[str, ...]
    scale: float = 1.0
    use_default_offset: bool = True
    clip: tuple[float, float] | None = None
    """Bounds of the raw policy output, applied before scaling."""


class ActionManager(ManagerBase):
    """Splits the (num_envs, num_actions) action into its terms in config order and keeps the last two actions."""

    term_kind = "action term"

    @staticmethod
    def resolve(cfg: dict[str, ActionTermCfg]) -> list:
        """Static checks; the joint names are checked against the simulation's when the manager is built."""
        if not cfg:
            raise TermCfgError("actions: no action terms")
        specs = []
        owner: dict[str, str] = {}
        for name, term in cfg.items():
            label = f"action term '{name}'"
            if not term.joint_names:
                raise TermCfgError(f"{label}: joint_names is empty")
            for joint in term.joint_names:
                if joint in owner:
                    raise TermCfgError(f"{label}: joint '{joint}' is already driven by action term '{owner[joint]}'")
                owner[joint] = name
            specs.append(resolve_term(label, name, term, positional=("actions",), method="apply", base=ActionTerm))
        return specs

    def __init__(self, cfg: dict[str, ActionTermCfg], env: ManagerBasedRlEnv) -> None:
        specs = self.resolve(cfg)
        for spec in specs:
            joint_ids(spec.label, spec.cfg.joint_names, env.sim.joint_names)
        super().__init__(cfg, env, specs)
        self._terms = self._bound
        self.term_dims = {term.name: self.term(term.name).action_dim for term in self._terms}
        self.action_dim = sum(self.term_dims.values())
        bounds = np.cumsum([0, *self.term_dims.values()])
        self.term_slices = {
            name: slice(int(a), int(b)) for name, a, b in zip(self.term_dims, bounds[:-1], bounds[1:], strict=True)
        }
        self.action = torch.zeros(env.num_envs, self.action_dim, device=env.device)
        self.prev_action = torch.zeros_like(self.action)
        self.nonfinite = torch.zeros(env.num_envs, dtype=torch.bool, device=env.device)
        """(num_envs,) bool: envs whose last raw action held a NaN or inf (replaced by zeros, the default targets)."""
        self._num_envs = env.num_envs

    @property
    def single_action_space(self) -> gymnasium.spaces.Box:
        return gymnasium.spaces.Box(-np.inf, np.inf, shape=(self.action_dim,), dtype=np.float32)

    def term(self, name: str) -> ActionTerm:
        return self.get_term(name)

    def clip_bounds(self) -> tuple[torch.Tensor, torch.Tensor]:
        """(action_dim,) lower and upper bounds of the raw action, each term's ``clip`` over its columns and
        -inf / +inf where a term has none: the range outside which the env sees the clip, not the action."""
        low = torch.full((self.action_dim,), -torch.inf, device=self.action.device)
        high = torch.full((self.action_dim,), torch.inf, device=self.action.device)
        for term in self._terms:
            if term.cfg.clip is not None:
                columns = self.term_slices[term.name]
                low[columns], high[columns] = term.cfg.clip
        return low, high

    def process(self, action: torch.Tensor) -> None:
        """Record the raw action and let every term write its simulation inputs.

        An env whose action holds a NaN or inf gets zeros instead (the default targets, so the simulation stays
        finite) and is flagged in ``nonfinite``, which the env terminates like a non-finite simulation state."""
        if action.shape != (self._num_envs, self.action_dim):
            raise ValueError(
                f"action must have shape (num_envs, num_actions) = ({self._num_envs}, {self.action_dim}), "
                f"got {tuple(action.shape)}"
            )
        finite = torch.isfinite(action).all(dim=1)
        torch.logical_not(finite, out=self.nonfinite)
        self.prev_action.copy_(self.action)
        self.action.copy_(torch.where(finite[:, None], action, 0.0))
        for term in self._terms:
            term(self.action[:, self.term_slices[term.name]])

    def _reset_buffers(self, env_mask: torch.Tensor) -> dict[str, torch.Tensor]:
        """A new episode starts with no previous action (what ``last_action`` observes is then zero)."""
        self.action.masked_fill_(env_mask[:, None], 0.0)
        self.prev_action.masked_fill_(env_mask[:, None], 0.0)
        return {}
