"""The end-effector trajectory command: from where the reset left the EE to a sampled target in the body frame.

The reference follows a minimum-jerk profile s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5, tau = t / T: zero velocity and
acceleration at both ends, so the commanded motion starts and stops smoothly with the grasped object and never
asks for a velocity step at reset. After T the reference stays at the target.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import torch

from tac_loco.managers import CommandTerm
from tac_loco.tasks.tac_loco.mdp.observations import ee_position_b
from tac_loco.utils.masked import assign_where, masked_mean

if TYPE_CHECKING:
    from tac_loco.envs.manager_based_rl_env import ManagerBasedRlEnv
    from tac_loco.managers import CommandTermCfg


def minimum_jerk(tau: torch.Tensor) -> torch.Tensor:
    """Normalised minimum-jerk position profile on [0, 1] (clamped outside)."""
    tau = tau.clamp(0.0, 1.0)
    return tau**3 * (10.0 - 15.0 * tau + 6.0 * tau**2)


class EeTrajectoryCommand(CommandTerm):
    """``command`` (N, 3) is the current EE reference in the body frame; ``progress`` is t / T in [0, 1]."""

    def __init__(self, cfg: CommandTermCfg, env: ManagerBasedRlEnv) -> None:
        super().__init__(cfg, env)
        n, device = env.num_envs, env.device
        self.command = torch.zeros(n, 3, device=device)
        self.start = torch.zeros(n, 3, device=device)
        self.target = torch.zeros(n, 3, device=device)
        self.duration = torch.ones(n, device=device)
        self.elapsed = torch.zeros(n, device=device)
        self._error_sum = torch.zeros(n, device=device)
        self._steps = torch.zeros(n, device=device)

    @property
    def progress(self) -> torch.Tensor:
        return (self.elapsed / self.duration).clamp(0.0, 1.0)

    def resample(
        self,
        env_mask: torch.Tensor,
        x_range: tuple[float, float],
        y_range: tuple[float, float],
        z_range: tuple[float, float],
        duration_range: tuple[float, float],
    ) -> None:
        assign_where(self.start, env_mask, ee_position_b(self.env))
        target = torch.empty_like(self.target)
        for axis, value_range in enumerate((x_range, y_range, z_range)):
            target[:, axis].uniform_(*value_range)
        assign_where(self.target, env_mask, target)
        assign_where(self.duration, env_mask, torch.empty_like(self.duration).uniform_(*duration_range))
        self.elapsed.masked_fill_(env_mask, 0.0)
        assign_where(self.command, env_mask, self.start)

    def update(self) -> None:
        self.elapsed += self.env.step_dt
        blend = minimum_jerk(self.elapsed / self.duration).unsqueeze(1)
        self.command[:] = self.start + blend * (self.target - self.start)
        self._error_sum += (ee_position_b(self.env) - self.command).norm(dim=1)
        self._steps += 1.0

    def reset(self, env_mask: torch.Tensor) -> dict[str, torch.Tensor]:
        mean_error = masked_mean(self._error_sum / self._steps.clamp(min=1.0), env_mask)
        self._error_sum.masked_fill_(env_mask, 0.0)
        self._steps.masked_fill_(env_mask, 0.0)
        return {"error_ee_position": mean_error}
