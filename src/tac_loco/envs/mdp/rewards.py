"""Reward terms: ``func(env, **params) -> (num_envs,)``, unweighted (weights and dt live in the config)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import torch

from tac_loco.envs.mdp.observations import base_ang_vel, base_lin_vel, projected_gravity
from tac_loco.managers import joint_index
from tac_loco.robots.go2_wx250s import ACTUATED_JOINTS

if TYPE_CHECKING:
    from tac_loco.envs.manager_based_rl_env import ManagerBasedRlEnv


def track_velocity_command_exp(env: ManagerBasedRlEnv, command_name: str, std: float) -> torch.Tensor:
    """exp(-e^2 / std^2) of the error between a (v_x, omega_z) command and the base-frame velocity."""
    command = env.command_manager.get_command(command_name)
    measured = torch.stack((base_lin_vel(env)[:, 0], base_ang_vel(env)[:, 2]), dim=1)
    return torch.exp(-((measured - command) ** 2).sum(dim=1) / std**2)


def base_height_l2(env: ManagerBasedRlEnv, target_height: float) -> torch.Tensor:
    return (env.sim.data.root_pose[:, 2] - target_height) ** 2


def flat_orientation_l2(env: ManagerBasedRlEnv) -> torch.Tensor:
    """Squared tilt: the horizontal part of gravity in the base frame."""
    return (projected_gravity(env)[:, :2] ** 2).sum(dim=1)


def joint_torques_l2(env: ManagerBasedRlEnv, joint_names: tuple[str, ...] = ACTUATED_JOINTS) -> torch.Tensor:
    return (env.sim.data.joint_torque[:, joint_index(joint_names, env.device)] ** 2).sum(dim=1)


def joint_deviation_l1(env: ManagerBasedRlEnv, joint_names: tuple[str, ...] = ACTUATED_JOINTS) -> torch.Tensor:
    index = joint_index(joint_names, env.device)
    return (env.sim.data.joint_pos[:, index] - env.sim.default_joint_pos[index]).abs().sum(dim=1)


def action_rate_l2(env: ManagerBasedRlEnv, action_term: str | None = None) -> torch.Tensor:
    """Squared change of the raw action since the last step, all of it or one term's slice."""
    manager = env.action_manager
    columns = slice(None) if action_term is None else manager.term_slices[action_term]
    return ((manager.action[:, columns] - manager.prev_action[:, columns]) ** 2).sum(dim=1)


def is_alive(env: ManagerBasedRlEnv) -> torch.Tensor:
    """1 unless the episode failed in this step (time-outs still count as alive)."""
    return (~env.termination_manager.terminated).float()
