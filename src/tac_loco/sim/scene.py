"""The Newton model of N replicated worlds from a ``SceneCfg`` (``scene_cfg.py``): a robot entity, an optional grasped
object, the ground plane."""

from __future__ import annotations

from pathlib import Path

import newton
import numpy as np
import warp as wp

from tac_loco.sim.entity import GAIN_FIELDS, MimicJointCfg
from tac_loco.sim.objects import add_object
from tac_loco.sim.scene_cfg import SceneCfg


def validate_device(device: str) -> str:
    """Return ``device`` if Warp knows it, else raise naming the devices that exist here."""
    available = [d.alias for d in wp.get_devices()]
    if device not in available:
        raise ValueError(f"device={device!r} is not available; allowed: {available}")
    return device


def build_robot_builder(cfg: SceneCfg) -> newton.ModelBuilder:
    """One world: the robot with its actuation from ``cfg.robot`` and, if configured, the object in its grasp."""
    robot = cfg.robot
    if not Path(robot.mjcf_path).is_file():
        raise FileNotFoundError(f"robot MJCF not found at {robot.mjcf_path}")
    builder = newton.ModelBuilder()
    newton.solvers.SolverMuJoCo.register_custom_attributes(builder)
    builder.rigid_gap = cfg.physics.contact_gap
    builder.add_mjcf(
        str(robot.mjcf_path),
        floating=True,
        parse_visuals=False,
        enable_self_collisions=False,
    )
    joint_index = {label.rsplit("/", 1)[-1]: j for j, label in enumerate(builder.joint_label)}
    unknown = [name for name in robot.joint_names if name not in joint_index]
    if unknown:
        raise ValueError(f"actuated joints {unknown} are not in {robot.mjcf_path}; joints: {sorted(joint_index)}")
    default_pose = robot.default_pose()
    gains = {name: robot.per_joint(name) for name in GAIN_FIELDS}
    for i, name in enumerate(robot.joint_names):
        joint = joint_index[name]
        dof, coord = builder.joint_qd_start[joint], builder.joint_q_start[joint]
        builder.joint_q[coord] = default_pose[i]
        builder.joint_target_q[coord] = default_pose[i]
        builder.joint_target_mode[dof] = int(newton.JointTargetMode.POSITION)
        builder.joint_target_ke[dof] = gains["stiffness"][i]
        builder.joint_target_kd[dof] = gains["damping"][i]
        builder.joint_effort_limit[dof] = gains["effort_limit"][i]
        builder.joint_velocity_limit[dof] = gains["velocity_limit"][i]
        builder.joint_armature[dof] = gains["armature"][i]
    for mimic in robot.mimic_joints:
        _set_mimic_drive(builder, joint_index, mimic)
    if cfg.object is None:
        return builder
    if robot.ee_body is None or robot.grasp_joint is None:
        raise ValueError("a scene with an object needs robot.ee_body and robot.grasp_joint (where it is held)")
    # The grasp is already established: fingers on the object's surface, target squeezed past it.
    grasp = builder.joint_q_start[joint_index[robot.grasp_joint]]
    half_width = cfg.object.grasp_half_width() - cfg.initial_pad_penetration
    builder.joint_q[grasp] = half_width
    builder.joint_target_q[grasp] = gripper_target(cfg)
    for mimic in robot.mimic_joints:
        if mimic.leader == robot.grasp_joint:
            coord = builder.joint_q_start[joint_index[mimic.joint]]
            builder.joint_q[coord] = mimic.ratio * half_width
            builder.joint_target_q[coord] = mimic.ratio * gripper_target(cfg)
    add_object(builder, cfg.object, _body_pose(builder, robot.ee_body))
    return builder


def _set_mimic_drive(builder: newton.ModelBuilder, joint_index: dict[str, int], mimic: MimicJointCfg) -> None:
    """A driven mimic joint gets its leader's gains and limits (its target follows the leader's, see
    ``Simulation._sync_targets``), so it pushes with the full effort limit itself and the MJCF equality only keeps the
    two symmetric; an undriven one is moved by the equality alone."""
    dof, leader = (builder.joint_qd_start[joint_index[name]] for name in (mimic.joint, mimic.leader))
    if not mimic.driven:
        builder.joint_target_mode[dof] = int(newton.JointTargetMode.NONE)
        return
    builder.joint_target_mode[dof] = int(newton.JointTargetMode.POSITION)
    for array in ("joint_target_ke", "joint_target_kd", "joint_effort_limit", "joint_velocity_limit", "joint_armature"):
        getattr(builder, array)[dof] = getattr(builder, array)[leader]


def gripper_target(cfg: SceneCfg) -> float:
    """The grasp joint's default target for this object: its half width minus the initial squeeze."""
    if cfg.object is None:
        raise ValueError("the gripper target is set by the grasped object; this scene has none")
    return cfg.object.grasp_half_width() - cfg.initial_gripper_squeeze


def default_joint_pos(cfg: SceneCfg) -> list[float]:
    """The robot's default pose; with an object, the grasp joint's entry is the object-dependent grasp target."""
    pose = cfg.robot.default_pose()
    if cfg.object is not None:
        pose[cfg.robot.joint_names.index(cfg.robot.grasp_joint)] = gripper_target(cfg)
    return pose


def _body_pose(builder: newton.ModelBuilder, body: str) -> wp.transform:
    """World pose of a body in the builder's current joint configuration."""
    model = builder.finalize(device="cpu")
    state = model.state()
    newton.eval_fk(model, model.joint_q, model.joint_qd, state)
    pose = state.body_q.numpy()[body_index(model.body_label, body)]
    return wp.transform(wp.vec3(*pose[:3]), wp.quat(*pose[3:]))


def body_index(labels: list[str], name: str) -> int:
    """Index of the first body whose label ends with ``/name`` (or equals it)."""
    for i, label in enumerate(labels):
        if label == name or label.endswith("/" + name):
            return i
    raise KeyError(f"body {name!r} not found; bodies: {[label.rsplit('/', 1)[-1] for label in labels]}")


def build_model(cfg: SceneCfg) -> newton.Model:
    """Replicate the one-world builder ``num_envs`` times on a grid and add the ground."""
    if cfg.num_envs < 1:
        raise ValueError(f"num_envs={cfg.num_envs} must be >= 1")
    validate_device(cfg.device)
    world = build_robot_builder(cfg)
    scene = newton.ModelBuilder()
    newton.solvers.SolverMuJoCo.register_custom_attributes(scene)
    scene.rigid_gap = cfg.physics.contact_gap
    scene.replicate(world, cfg.num_envs, spacing=(cfg.env_spacing, cfg.env_spacing, 0.0))
    scene.add_ground_plane(cfg=newton.ModelBuilder.ShapeConfig(mu=cfg.physics.ground_friction))
    return scene.finalize(device=cfg.device)


def env_origins(model: newton.Model, num_envs: int, root_coord: int) -> np.ndarray:
    """(N, 3) world offsets of each replicated world, read from the initial root positions (the free joint's
    coordinates from ``root_coord`` on)."""
    q = model.joint_q.numpy().reshape(num_envs, -1)
    origins = q[:, root_coord : root_coord + 3].copy()
    origins[:, 2] = 0.0
    return origins
