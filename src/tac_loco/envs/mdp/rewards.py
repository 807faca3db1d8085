"""Reward terms: ``func(env, **params) -> (num_envs,)``, unweighted (weights and dt live in the config)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import torch

from tac_loco.envs.mdp.observations import base_ang_vel, base_lin_vel, contact_forces, projected_gravity
from tac_loco.managers import RewardTermCfg, joint_index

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


def joint_torques_l2(env: ManagerBasedRlEnv, joint_names: tuple[str, ...] | None = None) -> torch.Tensor:
    """Squared actuator torques of ``joint_names`` (None: every actuated joint)."""
    return (env.sim.data.joint_torque[:, joint_index(env, joint_names)] ** 2).sum(dim=1)


def joint_deviation_l1(env: ManagerBasedRlEnv, joint_names: tuple[str, ...] | None = None) -> torch.Tensor:
    index = joint_index(env, joint_names)
    return (env.sim.data.joint_pos[:, index] - env.sim.default_joint_pos[index]).abs().sum(dim=1)


def action_rate_l2(env: ManagerBasedRlEnv, action_term: str | None = None) -> torch.Tensor:
    """Squared change of the raw action since the last step, all of it or one term's slice."""
    manager = env.action_manager
    columns = slice(None) if action_term is None else manager.term_slices[action_term]
    return ((manager.action[:, columns] - manager.prev_action[:, columns]) ** 2).sum(dim=1)


def is_alive(env: ManagerBasedRlEnv) -> torch.Tensor:
    """1 unless the episode failed in this step (time-outs still count as alive)."""
    return (~env.termination_manager.terminated).float()


def track_lin_vel_xy_exp(env: ManagerBasedRlEnv, command_name: str, std: float) -> torch.Tensor:
    """exp(-||v_xy,cmd - v_xy||^2 / std^2): the first two columns of a (v_x, v_y, omega_z) command against the
    base-frame planar velocity."""
    command = env.command_manager.get_command(command_name)[:, :2]
    return torch.exp(-((command - base_lin_vel(env)[:, :2]) ** 2).sum(dim=1) / std**2)


def track_ang_vel_z_exp(env: ManagerBasedRlEnv, command_name: str, std: float) -> torch.Tensor:
    """exp(-(omega_cmd - omega_z)^2 / std^2), the command's last column against the base-frame yaw rate."""
    command = env.command_manager.get_command(command_name)[:, -1]
    return torch.exp(-((command - base_ang_vel(env)[:, 2]) ** 2) / std**2)


def lin_vel_z_l2(env: ManagerBasedRlEnv) -> torch.Tensor:
    """v_z^2 in the base frame (bouncing)."""
    return base_lin_vel(env)[:, 2] ** 2


def ang_vel_xy_l2(env: ManagerBasedRlEnv) -> torch.Tensor:
    """omega_x^2 + omega_y^2 in the base frame (rolling and pitching)."""
    return (base_ang_vel(env)[:, :2] ** 2).sum(dim=1)


class JointAccelerationL2:
    """sum_j qdd_j^2 (rad^2/s^4), qdd by finite difference of the joint velocity over the control step; the previous
    velocity is taken again at reset, so an episode's first step is differenced against its own initial velocity."""

    def __init__(self, cfg: RewardTermCfg, env: ManagerBasedRlEnv) -> None:
        self._index = joint_index(env, cfg.params.get("joint_names"))
        self._previous = env.sim.data.joint_vel[:, self._index].clone()
        self._env = env

    def __call__(self, env: ManagerBasedRlEnv, joint_names: tuple[str, ...] | None = None) -> torch.Tensor:
        velocity = env.sim.data.joint_vel[:, self._index]
        acceleration = (velocity - self._previous) / env.step_dt
        self._previous.copy_(velocity)
        return (acceleration**2).sum(dim=1)

    def reset(self, env_mask: torch.Tensor) -> None:
        velocity = self._env.sim.data.joint_vel[:, self._index]
        torch.where(env_mask[:, None], velocity, self._previous, out=self._previous)


class FeetAirTimeReward:
    """sum_i (t_air,i - threshold) over the feet touching down in this step, zero while the planar command is below
    0.1 m/s (Isaac Lab's ``feet_air_time``): rewards steps longer than ``threshold`` seconds. Feet are the slots of a
    contact sensor's ``group``, in contact above ``contact_force`` newtons."""

    def __init__(self, cfg: RewardTermCfg, env: ManagerBasedRlEnv) -> None:
        feet = contact_forces(env, cfg.params.get("sensor", "contact_forces"), cfg.params.get("group", "feet"))
        self._air_time = torch.zeros(feet.shape[:2], device=env.device)

    def __call__(
        self,
        env: ManagerBasedRlEnv,
        command_name: str,
        threshold: float,
        sensor: str = "contact_forces",
        group: str = "feet",
        contact_force: float = 1.0,
    ) -> torch.Tensor:
        contact = contact_forces(env, sensor, group).norm(dim=-1) > contact_force
        touchdown = contact & (self._air_time > 0.0)
        air_time = self._air_time + env.step_dt
        reward = ((air_time - threshold) * touchdown).sum(dim=1)
        self._air_time = torch.where(contact, 0.0, air_time)
        moving = env.command_manager.get_command(command_name)[:, :2].norm(dim=1) > 0.1
        return reward * moving

    def reset(self, env_mask: torch.Tensor) -> None:
        self._air_time.masked_fill_(env_mask[:, None], 0.0)
