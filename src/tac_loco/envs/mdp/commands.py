"""Command terms."""

from __future__ import annotations

from typing import TYPE_CHECKING

import torch

from tac_loco.envs.mdp.observations import base_ang_vel, base_lin_vel
from tac_loco.managers import CommandTerm
from tac_loco.utils.masked import assign_where, masked_mean

if TYPE_CHECKING:
    from tac_loco.envs.manager_based_rl_env import ManagerBasedRlEnv
    from tac_loco.managers import CommandTermCfg


class UniformVelocityCommand(CommandTerm):
    """A base-frame (v_x, omega_z) command drawn uniformly; logs the mean absolute tracking error per episode."""

    def __init__(self, cfg: CommandTermCfg, env: ManagerBasedRlEnv) -> None:
        super().__init__(cfg, env)
        self.command = torch.zeros(env.num_envs, 2, device=env.device)
        self._error_sum = torch.zeros_like(self.command)
        self._steps = torch.zeros(env.num_envs, device=env.device)

    def resample(self, env_mask: torch.Tensor, lin_vel_x: tuple[float, float], ang_vel_z: tuple[float, float]) -> None:
        draws = torch.empty_like(self.command)
        draws[:, 0].uniform_(*lin_vel_x)
        draws[:, 1].uniform_(*ang_vel_z)
        assign_where(self.command, env_mask, draws)

    def update(self) -> None:
        measured = torch.stack((base_lin_vel(self.env)[:, 0], base_ang_vel(self.env)[:, 2]), dim=1)
        self._error_sum += (measured - self.command).abs()
        self._steps += 1.0

    def reset(self, env_mask: torch.Tensor) -> dict[str, torch.Tensor]:
        mean_error = masked_mean(self._error_sum / self._steps.clamp(min=1.0).unsqueeze(1), env_mask)
        self._error_sum.masked_fill_(env_mask[:, None], 0.0)
        self._steps.masked_fill_(env_mask, 0.0)
        return {"error_lin_vel_x": mean_error[0], "error_ang_vel_z": mean_error[1]}


class UniformPlanarVelocityCommand(CommandTerm):
    """A base-frame (v_x, v_y, omega_z) command drawn uniformly (m/s, m/s, rad/s), as legged-robot velocity tasks
    use; logs the mean absolute tracking error of each component per episode."""

    def __init__(self, cfg: CommandTermCfg, env: ManagerBasedRlEnv) -> None:
        super().__init__(cfg, env)
        self.command = torch.zeros(env.num_envs, 3, device=env.device)
        self._error_sum = torch.zeros_like(self.command)
        self._steps = torch.zeros(env.num_envs, device=env.device)

    def resample(
        self,
        env_mask: torch.Tensor,
        lin_vel_x: tuple[float, float],
        lin_vel_y: tuple[float, float],
        ang_vel_z: tuple[float, float],
    ) -> None:
        draws = torch.empty_like(self.command)
        for column, value_range in enumerate((lin_vel_x, lin_vel_y, ang_vel_z)):
            draws[:, column].uniform_(*value_range)
        assign_where(self.command, env_mask, draws)

    def update(self) -> None:
        measured = torch.cat((base_lin_vel(self.env)[:, :2], base_ang_vel(self.env)[:, 2:3]), dim=1)
        self._error_sum += (measured - self.command).abs()
        self._steps += 1.0

    def reset(self, env_mask: torch.Tensor) -> dict[str, torch.Tensor]:
        mean_error = masked_mean(self._error_sum / self._steps.clamp(min=1.0).unsqueeze(1), env_mask)
        self._error_sum.masked_fill_(env_mask[:, None], 0.0)
        self._steps.masked_fill_(env_mask, 0.0)
        return {"error_lin_vel_x": mean_error[0], "error_lin_vel_y": mean_error[1], "error_ang_vel_z": mean_error[2]}
