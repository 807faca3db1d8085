"""TAC-LOCO terminations and the per-episode grasp metrics they own.

``GraspMonitor`` is a termination term (object loss: the episode ends a grace period after the object left the
gripper) that also accumulates the episode metrics the paper reports: success (the paper's "completing the target EE
motion without losing the grasp": the trajectory ran to its end, the object was never lost and the EE ended within
a tolerance of the target), trajectory progress at the loss, mean grasp force and mean gripper width; and two that
tell the parts of success apart: held (ran to the end without losing the object) and the final EE error.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import torch

from tac_loco.envs.mdp.observations import projected_gravity
from tac_loco.robots.go2_wx250s import ACTUATED_JOINTS, GRIPPER_JOINT
from tac_loco.tasks.tac_loco.mdp.observations import ee_position_b, object_position_ee
from tac_loco.utils.masked import assign_where, masked_mean

if TYPE_CHECKING:
    from tac_loco.envs.manager_based_rl_env import ManagerBasedRlEnv
    from tac_loco.managers import TerminationTermCfg

GRIPPER = ACTUATED_JOINTS.index(GRIPPER_JOINT)
METRICS = ("success", "held", "final_ee_error", "progress_at_failure", "mean_grasp_force", "mean_gripper_width")
"""The per-episode grasp metrics, logged as ``Metrics/object_lost/<name>`` and kept per env in ``last_episode``."""


def trajectory_complete(env: ManagerBasedRlEnv, command_name: str = "ee_position") -> torch.Tensor:
    """The EE trajectory reached its end: the episode's natural time-out."""
    return env.command_manager.get_term(command_name).progress >= 1.0


def robot_fallen(
    env: ManagerBasedRlEnv, min_height: float, max_tilt_cos: float, contact_threshold: float
) -> torch.Tensor:
    """Trunk or arm touching the ground, trunk below ``min_height``, or tilted past acos(``max_tilt_cos``)."""
    data, contacts = env.sim.data, env.sim.sensor("contact_forces")
    trunk_contact = contacts.data[:, contacts.slot("trunk")].norm(dim=1) > contact_threshold
    too_low = data.root_pose[:, 2] < min_height
    tilted = -projected_gravity(env)[:, 2] < max_tilt_cos
    return trunk_contact | too_low | tilted


class GraspMonitor:
    """Object-loss termination plus grasp metrics; ``lost`` latches once the object is ``loss_distance`` from the
    EE, and the env terminates ``grace_period_s`` later. ``reach_tolerance`` (m) is how close to the trajectory's
    target (body frame) the EE must be on the episode's last step for a held episode to count as a success."""

    def __init__(self, cfg: TerminationTermCfg, env: ManagerBasedRlEnv) -> None:
        n, device = env.num_envs, env.device
        self.env = env
        self.lost = torch.zeros(n, dtype=torch.bool, device=device)
        self.time_since_loss = torch.zeros(n, device=device)
        self.progress_at_loss = torch.ones(n, device=device)
        self.target_error = torch.zeros(n, device=device)
        """(N,) distance (m) between the EE and the trajectory's final target after the latest step."""
        self.reached = torch.zeros(n, dtype=torch.bool, device=device)
        self._force_sum = torch.zeros(n, device=device)
        self._width_sum = torch.zeros(n, device=device)
        self._steps = torch.zeros(n, device=device)
        self._last_episode = torch.zeros(n, len(METRICS), device=device)
        self.last_episode: dict[str, torch.Tensor] = {key: self._last_episode[:, i] for i, key in enumerate(METRICS)}
        """Per-env metrics of each env's most recently ended episode (for evaluation): (N,) column views of one
        buffer that a reset updates in place."""

    def __call__(
        self,
        env: ManagerBasedRlEnv,
        loss_distance: float,
        grace_period_s: float,
        reach_tolerance: float,
        command_name: str = "ee_position",
    ) -> torch.Tensor:
        data = env.sim.data
        offset = object_position_ee(env)
        newly_lost = ~self.lost & (offset.norm(dim=1) > loss_distance)
        trajectory = env.command_manager.get_term(command_name)
        progress = trajectory.progress
        self.target_error.copy_((ee_position_b(env) - trajectory.target).norm(dim=1))
        torch.le(self.target_error, reach_tolerance, out=self.reached)
        self.progress_at_loss = torch.where(newly_lost, progress, self.progress_at_loss)
        self.lost |= newly_lost
        self.time_since_loss = torch.where(self.lost, self.time_since_loss + env.step_dt, self.time_since_loss)
        held = ~self.lost
        force = 0.5 * env.sim.sensor("contact_forces").group("pads").norm(dim=-1).sum(dim=1)
        self._force_sum += torch.where(held, force, 0.0)
        self._width_sum += torch.where(held, 2.0 * data.joint_pos[:, GRIPPER], 0.0)
        self._steps += held.float()
        return self.time_since_loss >= grace_period_s

    def episode_metrics(self, command_name: str = "ee_position") -> dict[str, torch.Tensor]:
        """Per-env (N,) metrics of every env's running episode, as if it ended now (``reset`` keeps those of the
        envs it resets)."""
        progress = self.env.command_manager.get_term(command_name).progress
        steps = self._steps.clamp(min=1.0)
        held = ~self.lost & (progress >= 1.0)
        return {
            "success": (held & self.reached).float(),
            "held": held.float(),
            "final_ee_error": self.target_error.clone(),
            "progress_at_failure": torch.where(self.lost, self.progress_at_loss, progress),
            "mean_grasp_force": self._force_sum / steps,
            "mean_gripper_width": self._width_sum / steps,
        }

    def reset(self, env_mask: torch.Tensor) -> dict[str, torch.Tensor]:
        """Keep the metrics of the episodes ending in ``env_mask`` in ``last_episode`` and return their means."""
        ending = self.episode_metrics()
        per_env = torch.stack([ending[key] for key in METRICS], dim=1)
        assign_where(self._last_episode, env_mask, per_env)
        metrics = dict(zip(METRICS, masked_mean(per_env, env_mask).unbind(), strict=True))
        self.lost.masked_fill_(env_mask, False)
        self.time_since_loss.masked_fill_(env_mask, 0.0)
        self.progress_at_loss.masked_fill_(env_mask, 1.0)
        self._force_sum.masked_fill_(env_mask, 0.0)
        self._width_sum.masked_fill_(env_mask, 0.0)
        self._steps.masked_fill_(env_mask, 0.0)
        return metrics
