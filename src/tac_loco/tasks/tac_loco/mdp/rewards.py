"""TAC-LOCO reward terms, each exactly its equation in the paper's reward table, unweighted.

Weights and constants come from ``TacLocoRewardCfg``; terms the generic ``tac_loco.envs.mdp`` already has (base
height, orientation, vertical and roll-pitch velocity, joint acceleration, leg torques, joint deviations, action
rate) are reused from there by the reward config.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import torch

from tac_loco.envs.mdp.observations import base_ang_vel, base_lin_vel, contact_forces
from tac_loco.managers import RewardTermCfg
from tac_loco.tasks.tac_loco.mdp.foot_timers import FootTimers
from tac_loco.tasks.tac_loco.mdp.observations import ee_position_b, grasp_relative_velocity

if TYPE_CHECKING:
    from tac_loco.envs.manager_based_rl_env import ManagerBasedRlEnv

FL, FR, RL, RR = range(4)
SYNC_PAIRS = ((FR, RL), (FL, RR))
"""C_1, C_2: the diagonal pairs that move together in a trot."""
ANTI_PAIRS = ((FR, FL), (RL, RR), (FL, RL), (FR, RR))
"""C_fr, C_re, C_L, C_R: front, rear, left and right pairs, which alternate in a trot."""


# ---------------------------------------------------------------------- manipulation
def object_retention(env: ManagerBasedRlEnv, distance: float, sharpness: float) -> torch.Tensor:
    """0.5 (-tanh(alpha (d - d_c)) - 1), d = ||p_obj - p_ee||: ~0 while held, -> -1 once the object is gone."""
    data = env.sim.data
    d = (data.object_pose[:, :3] - data.body_pose[:, env.sim.ee_body, :3]).norm(dim=1)
    return 0.5 * (-torch.tanh(sharpness * (d - distance)) - 1.0)


def object_slip(env: ManagerBasedRlEnv, velocity: float) -> torch.Tensor:
    """1[||v_obj - v_ee|| > v_c], v_ee the velocity of the gripper-fixed point where the object is
    (``grasp_relative_velocity``): a rigid hold reads no slip however fast the wrist turns."""
    return (grasp_relative_velocity(env).norm(dim=1) > velocity).float()


def grasp_force_norm(env: ManagerBasedRlEnv) -> torch.Tensor:
    """sum over the two pads of ||F_b||, the contact force on each pad."""
    return contact_forces(env, group="pads").norm(dim=-1).sum(dim=1)


def ee_position_exp(env: ManagerBasedRlEnv, command_name: str, sigma: float) -> torch.Tensor:
    """exp(-2 ||p_cmd - p_ee||_1 / sigma^2), both in the body frame."""
    error = (env.command_manager.get_command(command_name) - ee_position_b(env)).abs().sum(dim=1)
    return torch.exp(-2.0 * error / sigma**2)


def ee_position_l1(env: ManagerBasedRlEnv, command_name: str) -> torch.Tensor:
    """-||p_cmd - p_ee||_1 (the table's sign: negative here, positive weight)."""
    return -(env.command_manager.get_command(command_name) - ee_position_b(env)).abs().sum(dim=1)


def action_terms_rate_l2(env: ManagerBasedRlEnv, action_terms: tuple[str, ...]) -> torch.Tensor:
    """sum_j (a_t,j - a_t-1,j)^2 over the joints of several action terms (e.g. arm and gripper)."""
    return (_action_change(env, action_terms) ** 2).sum(dim=1)


def action_smoothness(env: ManagerBasedRlEnv, action_terms: tuple[str, ...]) -> torch.Tensor:
    """||a_t - a_t-1||_2 over the joints of the given action terms (the unsquared norm, as printed)."""
    return _action_change(env, action_terms).norm(dim=1)


def _action_change(env: ManagerBasedRlEnv, action_terms: tuple[str, ...]) -> torch.Tensor:
    manager = env.action_manager
    columns = [manager.term_slices[name] for name in action_terms]
    return torch.cat([manager.action[:, c] - manager.prev_action[:, c] for c in columns], dim=1)


# ---------------------------------------------------------------------- locomotion
def lin_vel_x_exp(env: ManagerBasedRlEnv, command_name: str, sigma: float) -> torch.Tensor:
    """exp(-(v_cmd - v_x)^2 / sigma^2), v_x the forward body-frame velocity."""
    command = env.command_manager.get_command(command_name)[:, 0]
    return torch.exp(-((command - base_lin_vel(env)[:, 0]) ** 2) / sigma**2)


def yaw_rate_exp(env: ManagerBasedRlEnv, command_name: str, sigma: float) -> torch.Tensor:
    """exp(-(omega_cmd - omega_z)^2 / sigma^2), omega_z the body-frame yaw rate."""
    command = env.command_manager.get_command(command_name)[:, 1]
    return torch.exp(-((command - base_ang_vel(env)[:, 2]) ** 2) / sigma**2)


def feet_contact_force_min(env: ManagerBasedRlEnv, force_cap: float) -> torch.Tensor:
    """clip(min_i ||F_i||, 0, F_c): rewards every foot carrying at least F_c."""
    return contact_forces(env, group="feet").norm(dim=-1).amin(dim=1).clamp(0.0, force_cap)


class FeetAirTime:
    """max(1 - s sum_i c_i (t_i - t*)^2 / max(sum_i c_i, 1), 0).

    c_i = 1 when foot i touches down in this step and t_i is the duration of the swing it just ended (legged_gym's
    ``feet_air_time`` convention). A step without touchdown scores 1: the term only judges swing durations.
    """

    def __init__(self, cfg: RewardTermCfg, env: ManagerBasedRlEnv) -> None:
        self.timers = FootTimers.of(env, cfg.params["threshold"])

    def __call__(self, env: ManagerBasedRlEnv, threshold: float, target: float, scale: float) -> torch.Tensor:
        self.timers.update()
        touchdown = self.timers.touchdown.float()
        error = (touchdown * (self.timers.last_air_time - target) ** 2).sum(dim=1)
        return (1.0 - scale * error / touchdown.sum(dim=1).clamp(min=1.0)).clamp(min=0.0)

    def reset(self, env_mask: torch.Tensor) -> None:
        self.timers.reset(env_mask)


class FeetGait:
    """S(C_1) S(C_2) A(C_fr) A(C_re) A(C_L) A(C_R) on the current air times T^a and contact times T^c.

    S(i, j) = exp(-(clip((T^a_i - T^a_j)^2, 0, c_m^2) + clip((T^c_i - T^c_j)^2, 0, c_m^2)) / sigma) asks a pair to
    swing and stand together; A(i, j) swaps one foot's air and contact time, asking the pair to alternate. The product
    is 1 for a trot with equal swing and stance durations and small for a pace, bound or pronk.
    """

    def __init__(self, cfg: RewardTermCfg, env: ManagerBasedRlEnv) -> None:
        self.timers = FootTimers.of(env, cfg.params["threshold"])
        air, contact = 0, self.timers.air_time.shape[1]  # offsets of the two halves of [air times | contact times]
        left, right = [], []
        for i, j in SYNC_PAIRS:  # S(i, j): T^a_i - T^a_j and T^c_i - T^c_j
            left += [air + i, contact + i]
            right += [air + j, contact + j]
        for i, j in ANTI_PAIRS:  # A(i, j): T^a_i - T^c_j and T^c_i - T^a_j
            left += [air + i, contact + i]
            right += [contact + j, air + j]
        self._left = torch.tensor(left, device=env.device)
        self._right = torch.tensor(right, device=env.device)
        """Indices into the (N, 2 * feet) [air | contact] times of each squared difference's two sides."""

    def __call__(self, env: ManagerBasedRlEnv, threshold: float, sigma: float, max_error: float) -> torch.Tensor:
        """The product of the six exponentials as one exponential of the sum of their twelve clipped terms."""
        self.timers.update()
        times = torch.cat((self.timers.air_time, self.timers.contact_time), dim=1)
        clipped = (times[:, self._left] - times[:, self._right]).square().clamp(max=max_error**2)
        return torch.exp(clipped.sum(dim=1) * (-1.0 / sigma))

    def reset(self, env_mask: torch.Tensor) -> None:
        self.timers.reset(env_mask)
