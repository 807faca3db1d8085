"""Observation terms: ``func(env, **params) -> (num_envs, ...)``; base quantities in the base (trunk) frame."""

from __future__ import annotations

from typing import TYPE_CHECKING

import torch

from tac_loco.envs.state_cache import state_cached
from tac_loco.managers import joint_index
from tac_loco.utils.math import quat_apply_inverse

if TYPE_CHECKING:
    from tac_loco.envs.manager_based_rl_env import ManagerBasedRlEnv


def base_lin_vel(env: ManagerBasedRlEnv) -> torch.Tensor:
    return _base_frame(env)[:, 0]


def base_ang_vel(env: ManagerBasedRlEnv) -> torch.Tensor:
    return _base_frame(env)[:, 1]


def projected_gravity(env: ManagerBasedRlEnv) -> torch.Tensor:
    """The unit gravity direction in the base frame: (0, 0, -1) when upright."""
    return _base_frame(env)[:, 2]


@state_cached
def _base_frame(env: ManagerBasedRlEnv) -> torch.Tensor:
    """(num_envs, 3, 3): base linear velocity, angular velocity and gravity direction in the base frame, as rows.

    Observation, reward and command terms all read these, so they are rotated together once per simulation state.
    """
    data = env.sim.data
    down = _down(env.device).expand(env.num_envs, 3)
    world = torch.stack((data.root_vel[:, :3], data.root_vel[:, 3:6], down), dim=1)
    return quat_apply_inverse(data.root_pose[:, None, 3:7], world)


def base_height(env: ManagerBasedRlEnv) -> torch.Tensor:
    return env.sim.data.root_pose[:, 2:3]


def joint_pos_rel(env: ManagerBasedRlEnv, joint_names: tuple[str, ...] | None = None) -> torch.Tensor:
    """Joint positions relative to the default pose; ``joint_names`` None: every actuated joint (so below)."""
    index = joint_index(env, joint_names)
    return env.sim.data.joint_pos[:, index] - env.sim.default_joint_pos[index]


def joint_vel(env: ManagerBasedRlEnv, joint_names: tuple[str, ...] | None = None) -> torch.Tensor:
    return env.sim.data.joint_vel[:, joint_index(env, joint_names)]


def joint_torque(env: ManagerBasedRlEnv, joint_names: tuple[str, ...] | None = None) -> torch.Tensor:
    return env.sim.data.joint_torque[:, joint_index(env, joint_names)]


def last_action(env: ManagerBasedRlEnv, action_term: str | None = None) -> torch.Tensor:
    """The raw action of the last step, all of it or one term's slice."""
    manager = env.action_manager
    return manager.action if action_term is None else manager.action[:, manager.term_slices[action_term]]


def generated_command(env: ManagerBasedRlEnv, command_name: str) -> torch.Tensor:
    return env.command_manager.get_command(command_name)


def contact_forces(env: ManagerBasedRlEnv, sensor: str = "contact_forces", group: str | None = None) -> torch.Tensor:
    """(num_envs, k, 3) world-frame contact forces (N) of a contact sensor: a named slot group or every slot."""
    contact = env.sim.sensor(sensor)
    return contact.data if group is None else contact.group(group)


def foot_contact(
    env: ManagerBasedRlEnv, threshold: float = 1.0, sensor: str = "contact_forces", group: str = "feet"
) -> torch.Tensor:
    """1 for each foot (a slot of the sensor's ``group``) whose contact force exceeds ``threshold`` newtons, else 0;
    (num_envs, num_feet)."""
    return (contact_forces(env, sensor, group).norm(dim=-1) > threshold).float()


_DOWN: dict[str, torch.Tensor] = {}


def _down(device: str) -> torch.Tensor:
    """Built once per device: a host-to-device copy every step would stall the GPU queue. (A plain dict rather
    than ``functools.cache``, which ``torch.compile`` traces through with a warning.)"""
    if device not in _DOWN:
        _DOWN[device] = torch.tensor([0.0, 0.0, -1.0], device=device)
    return _DOWN[device]
