"""TAC-LOCO observation terms beyond the generic ones: the end effector, the grasp and the tactile maps.

Frames: "body frame" is the trunk frame; EE-relative object quantities are in the EE frame (``fingers_link``, the
frame midway between the pad faces); grasp forces are in each pad's tactile frame (+z toward the object).

Velocities: the simulation gives each body's centre-of-mass velocity, and the EE body's COM sits 86 mm behind the
EE frame (the finger bracket). Linear velocities of the EE are therefore taken at the points that matter: the EE
frame's origin, and for the object the gripper-fixed point where the object is (``grasp_relative_velocity``).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import torch
import warp as wp

from tac_loco.envs.mdp.observations import contact_forces
from tac_loco.envs.state_cache import state_cached
from tac_loco.managers import ObservationTermCfg
from tac_loco.robots.go2_wx250s import TACTILE_SITES
from tac_loco.utils.math import frame_relative_position, quat_apply, quat_apply_inverse, quat_mul

if TYPE_CHECKING:
    from tac_loco.envs.manager_based_rl_env import ManagerBasedRlEnv


@state_cached
def ee_position_b(env: ManagerBasedRlEnv) -> torch.Tensor:
    """(N, 3) EE position in the body frame, the frame of the EE command (read by an observation, two rewards, the
    command's error and the success check: computed once per state)."""
    data = env.sim.data
    return frame_relative_position(data.root_pose, data.body_pose[:, env.sim.ee_body, :3])


def ee_orientation_b(env: ManagerBasedRlEnv) -> torch.Tensor:
    """(N, 4) EE quaternion (x, y, z, w) in the body frame, sign fixed to w >= 0 so one rotation has one value."""
    data = env.sim.data
    root_quat = data.root_pose[:, 3:7]
    root_conjugate = torch.cat((-root_quat[:, :3], root_quat[:, 3:4]), dim=1)
    quat = quat_mul(root_conjugate, data.body_pose[:, env.sim.ee_body, 3:7])
    return torch.where(quat[:, 3:4] < 0.0, -quat, quat)


@state_cached
def ee_com_position(env: ManagerBasedRlEnv) -> torch.Tensor:
    """(N, 3) world position of the EE body's centre of mass, the point ``body_vel`` gives the velocity of."""
    data, body = env.sim.data, env.sim.ee_body
    pose = data.body_pose[:, body]
    return pose[:, :3] + quat_apply(pose[:, 3:7], data.body_com[:, body])


def gripper_point_velocity(env: ManagerBasedRlEnv, point: torch.Tensor) -> torch.Tensor:
    """(N, 3) world velocity of the gripper-fixed point at world position ``point`` (N, 3): v_com + w x (p - p_com)."""
    ee_vel = env.sim.data.body_vel[:, env.sim.ee_body]
    return ee_vel[:, :3] + torch.linalg.cross(ee_vel[:, 3:6], point - ee_com_position(env), dim=-1)


def grasp_relative_velocity(env: ManagerBasedRlEnv) -> torch.Tensor:
    """(N, 3) world velocity of the object relative to the gripper at the object: v_obj - (v_ee_com + w_ee x (p_obj -
    p_ee_com)). Zero while the object moves rigidly with the gripper, however fast the wrist turns; the speed at which
    it slides along or out of the pads otherwise. The object's frame is its COM (``sim.objects.add_object``)."""
    data = env.sim.data
    return data.object_vel[:, :3] - gripper_point_velocity(env, data.object_pose[:, :3])


def ee_lin_vel_b(env: ManagerBasedRlEnv) -> torch.Tensor:
    """(N, 3) world linear velocity of the EE frame's origin expressed in the body frame (as ``base_lin_vel`` is for
    the trunk)."""
    data = env.sim.data
    ee_velocity = gripper_point_velocity(env, data.body_pose[:, env.sim.ee_body, :3])
    return quat_apply_inverse(data.root_pose[:, 3:7], ee_velocity)


def ee_ang_vel_b(env: ManagerBasedRlEnv) -> torch.Tensor:
    """(N, 3) EE world angular velocity expressed in the body frame."""
    data = env.sim.data
    return quat_apply_inverse(data.root_pose[:, 3:7], data.body_vel[:, env.sim.ee_body, 3:6])


def object_position_ee(env: ManagerBasedRlEnv) -> torch.Tensor:
    """(N, 3) object position relative to the EE, in the EE frame: retention and drift along the pads."""
    data = env.sim.data
    return frame_relative_position(data.body_pose[:, env.sim.ee_body], data.object_pose[:, :3])


def object_velocity_ee(env: ManagerBasedRlEnv) -> torch.Tensor:
    """(N, 3) the object's velocity relative to the gripper (``grasp_relative_velocity``) in the EE frame: the time
    derivative of ``object_position_ee``, and the slip velocity the slip reward reads."""
    ee_quat = env.sim.data.body_pose[:, env.sim.ee_body, 3:7]
    return quat_apply_inverse(ee_quat, grasp_relative_velocity(env))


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
