"""TAC-LOCO observation terms beyond the generic ones: the end effector, the grasp and the tactile maps.

Frames: "body frame" is the trunk frame; EE-relative object quantities are in the EE frame (``fingers_link``, the
frame midway between the pad faces); grasp forces are in each pad's tactile frame (+z toward the object).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import torch
import warp as wp

from tac_loco.envs.mdp.observations import contact_forces
from tac_loco.managers import ObservationTermCfg
from tac_loco.robots.go2_wx250s import TACTILE_SITES
from tac_loco.utils.math import frame_relative_position, quat_apply_inverse, quat_mul

if TYPE_CHECKING:
    from tac_loco.envs.manager_based_rl_env import ManagerBasedRlEnv


def ee_position_b(env: ManagerBasedRlEnv) -> torch.Tensor:
    """(N, 3) EE position in the body frame, the frame of the EE command."""
    data = env.sim.data
    return frame_relative_position(data.root_pose, data.body_pose[:, env.sim.ee_body, :3])


def ee_orientation_b(env: ManagerBasedRlEnv) -> torch.Tensor:
    """(N, 4) EE quaternion (x, y, z, w) in the body frame, sign fixed to w >= 0 so one rotation has one value."""
    data = env.sim.data
    root_quat = data.root_pose[:, 3:7]
    root_conjugate = torch.cat((-root_quat[:, :3], root_quat[:, 3:4]), dim=1)
    quat = quat_mul(root_conjugate, data.body_pose[:, env.sim.ee_body, 3:7])
    return torch.where(quat[:, 3:4] < 0.0, -quat, quat)


def ee_lin_vel_b(env: ManagerBasedRlEnv) -> torch.Tensor:
    """(N, 3) EE world linear velocity expressed in the body frame (as ``base_lin_vel`` is for the trunk)."""
    data = env.sim.data
    return quat_apply_inverse(data.root_pose[:, 3:7], data.body_vel[:, env.sim.ee_body, :3])


def ee_ang_vel_b(env: ManagerBasedRlEnv) -> torch.Tensor:
    """(N, 3) EE world angular velocity expressed in the body frame."""
    data = env.sim.data
    return quat_apply_inverse(data.root_pose[:, 3:7], data.body_vel[:, env.sim.ee_body, 3:6])


def object_position_ee(env: ManagerBasedRlEnv) -> torch.Tensor:
    """(N, 3) object position relative to the EE, in the EE frame: retention and drift along the pads."""
    data = env.sim.data
    return frame_relative_position(data.body_pose[:, env.sim.ee_body], data.object_pose[:, :3])


def object_velocity_ee(env: ManagerBasedRlEnv) -> torch.Tensor:
    """(N, 3) object minus EE world linear velocity, in the EE frame: the slip velocity the slip reward reads."""
    data = env.sim.data
    ee_quat = data.body_pose[:, env.sim.ee_body, 3:7]
    return quat_apply_inverse(ee_quat, data.object_vel[:, :3] - data.body_vel[:, env.sim.ee_body, :3])


def grasp_forces(env: ManagerBasedRlEnv) -> torch.Tensor:
    """(N, 6) per pad (left, right): the normal and the two shear components (x along the finger, y across) of the
    force the pad exerts on the object, in the pad's tactile frame; the normal is positive when squeezing.

    The simulation reports the force on each pad, so the force on the object is its negative (Newton's third law).
    """
    site = env.sim.site_pose(TACTILE_SITES)
    local = quat_apply_inverse(site[..., 3:7], -contact_forces(env, group="pads"))
    return local.roll(1, dims=-1).reshape(env.num_envs, 6)  # (x, y, z) -> (z, x, y) without a host index


def tactile_maps(env: ManagerBasedRlEnv, sensor: str = "tactile") -> torch.Tensor:
    """(N, 768) the two normalised 12 x 32 pad maps of a tactile sensor (it draws its own noise and dropout)."""
    return env.sim.sensor(sensor).normalized()


class BodyMass:
    """(N, 1) current mass (kg) of one body per env, the randomised offset included.

    The zero-copy view of the model's mass array is taken once: the mass randomisation writes that array in place.
    """

    def __init__(self, cfg: ObservationTermCfg, env: ManagerBasedRlEnv) -> None:
        sim = env.sim
        self._mass = wp.to_torch(sim.model.body_mass).view(env.num_envs, -1)
        self._index = sim.body_names.index(cfg.params["body"])

    def __call__(self, env: ManagerBasedRlEnv, body: str) -> torch.Tensor:
        return self._mass[:, self._index : self._index + 1]
