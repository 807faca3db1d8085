"""Command terms."""

from __future__ import annotations

from abc import abstractmethod
from typing import TYPE_CHECKING

import torch

from tac_loco.envs.mdp.observations import base_ang_vel, base_lin_vel
from tac_loco.managers import CommandTerm
from tac_loco.utils.masked import assign_where, masked_mean

if TYPE_CHECKING:
    from tac_loco.envs.manager_based_rl_env import ManagerBasedRlEnv
    from tac_loco.managers import CommandTermCfg


class _TrackedVelocityCommand(CommandTerm):
    """A base-frame velocity command, one column per name of ``components``, drawn uniformly per column; logs the
    per-episode mean absolute tracking error of each column as ``error_<component>``."""

    components: tuple[str, ...]

    def __init__(self, cfg: CommandTermCfg, env: ManagerBasedRlEnv) -> None:
        super().__init__(cfg, env)
        self.command = torch.zeros(env.num_envs, len(self.components), device=env.device)
        self._error_sum = torch.zeros_like(self.command)
        self._steps = torch.zeros(env.num_envs, device=env.device)

    @abstractmethod
    def measured(self) -> torch.Tensor:
        """(num_envs, len(components)) the robot's base-frame velocities the command asks for."""

    def _draw_uniform(self, env_mask: torch.Tensor, ranges: tuple[tuple[float, float], ...]) -> None:
        """Draw every column from its range for all envs and keep the draws where ``env_mask`` is set."""
        draws = torch.empty_like(self.command)
        for column, value_range in enumerate(ranges):
            draws[:, column].uniform_(*value_range)
        assign_where(self.command, env_mask, draws)

    def update(self) -> None:
        self._error_sum += (self.measured() - self.command).abs()
        self._steps += 1.0

    def reset(self, env_mask: torch.Tensor) -> dict[str, torch.Tensor]:
        mean_error = masked_mean(self._error_sum / self._steps.clamp(min=1.0).unsqueeze(1), env_mask)
        self._error_sum.masked_fill_(env_mask[:, None], 0.0)
        self._steps.masked_fill_(env_mask, 0.0)
        return {f"error_{name}": value for name, value in zip(self.components, mean_error.unbind(), strict=True)}


class UniformVelocityCommand(_TrackedVelocityCommand):
    """A base-frame (v_x, omega_z) command (m/s, rad/s) drawn uniformly."""

    components = ("lin_vel_x", "ang_vel_z")

    def resample(self, env_mask: torch.Tensor, lin_vel_x: tuple[float, float], ang_vel_z: tuple[float, float]) -> None:
        self._draw_uniform(env_mask, (lin_vel_x, ang_vel_z))

    def measured(self) -> torch.Tensor:
        return torch.stack((base_lin_vel(self.env)[:, 0], base_ang_vel(self.env)[:, 2]), dim=1)


class UniformPlanarVelocityCommand(_TrackedVelocityCommand):
    """A base-frame (v_x, v_y, omega_z) command (m/s, m/s, rad/s) drawn uniformly, as legged-robot velocity tasks
    use."""

    components = ("lin_vel_x", "lin_vel_y", "ang_vel_z")

    def resample(
        self,
        env_mask: torch.Tensor,
        lin_vel_x: tuple[float, float],
        lin_vel_y: tuple[float, float],
        ang_vel_z: tuple[float, float],
    ) -> None:
        self._draw_uniform(env_mask, (lin_vel_x, lin_vel_y, ang_vel_z))

    def measured(self) -> torch.Tensor:
        return torch.cat((base_lin_vel(self.env)[:, :2], base_ang_vel(self.env)[:, 2:3]), dim=1)
