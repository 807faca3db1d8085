"""Command terms."""

from __future__ import annotations

from typing import TYPE_CHECKING

import torch

from tac_loco.envs.mdp.observations import base_ang_vel, base_lin_vel
from tac_loco.managers import CommandTerm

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

    def resample(self, env_ids: torch.Tensor, lin_vel_x: tuple[float, float], ang_vel_z: tuple[float, float]) -> None:
        self.command[env_ids, 0] = torch.empty(len(env_ids), device=self.env.device).uniform_(*lin_vel_x)
        self.command[env_ids, 1] = torch.empty(len(env_ids), device=self.env.device).uniform_(*ang_vel_z)

    def update(self) -> None:
        measured = torch.stack((base_lin_vel(self.env)[:, 0], base_ang_vel(self.env)[:, 2]), dim=1)
        self._error_sum += (measured - self.command).abs()
        self._steps += 1.0

    def reset(self, env_ids: torch.Tensor) -> dict[str, torch.Tensor]:
        mean_error = (self._error_sum[env_ids] / self._steps[env_ids].clamp(min=1.0).unsqueeze(1)).mean(dim=0)
        self._error_sum.index_fill_(0, env_ids, 0.0)
        self._steps.index_fill_(0, env_ids, 0.0)
        return {"error_lin_vel_x": mean_error[0], "error_ang_vel_z": mean_error[1]}
