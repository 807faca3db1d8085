"""Scene configuration and the Newton model of N replicated worlds: robot, grasped object, ground plane."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import warp as wp

import newton
from tac_loco.robots import go2_wx250s
from tac_loco.sim.objects import ObjectCfg, add_object
from tac_loco.tactile import TactileSensorCfg


@dataclass
class PhysicsCfg:
    """Solver and contact settings; the values and their reasons are in docs/physics.md."""

    physics_dt: float = 0.005
    decimation: int = 4
    iterations: int = 10
    ls_iterations: int = 10
    cone: str = "elliptic"
    impratio: float = 10.0
    enable_multiccd: bool = True
    """Up to four contact points per pad-object pair: a contact patch instead of a pivot point."""
    nconmax: int = 32
    njmax: int = 192
    contact_gap: float = 0.005
    ground_friction: float = 0.8
    use_graph: bool = True
    solver_options: dict[str, Any] = field(default_factory=dict)
    """Further ``SolverMuJoCo`` keyword arguments (e.g. ``{"solver": "cg", "ls_tolerance": 0.01}``), for option
    sweeps (``benchmarks/physics.py --solver-option``); empty keeps Newton's defaults."""
    warn_on_iteration_limits: bool = False
    """Print mujoco_warp's warnings when a step hits the solver or line-search iteration cap. Off by default: the
    caps are a deliberate speed trade-off. Capacity overflows (contacts, constraints) are always reported."""
    max_joint_speed: float = 1000.0
    """A joint velocity above this (rad/s or m/s) marks the env's state as exploded. A released 50 g object can
    legitimately spin at a few hundred rad/s, so the bound sits well above that and far below a diverged solve."""


@dataclass
class SceneCfg:
    """Everything needed to build the simulation: how many worlds, where, and with what in the hand."""

    num_envs: int = 1
    device: str = "cpu"
    env_spacing: float = 2.0
    physics: PhysicsCfg = field(default_factory=PhysicsCfg)
    object: ObjectCfg = field(default_factory=ObjectCfg)
    robot: go2_wx250s.RobotCfg = field(default_factory=go2_wx250s.RobotCfg)
    tactile: TactileSensorCfg | None = field(default_factory=TactileSensorCfg)
    """The two taxel arrays, updated inside the captured step; None leaves them out (faster, proprio-only)."""
    mjcf_path: Path = go2_wx250s.MJCF_PATH
    initial_gripper_squeeze: float = 0.004
    """How far the gripper target closes past the object's surface at reset (m): the initial grip, and the target
    of gripper action 0. On the 30 mm cylinder: ~13 N per pad and a 23.5 mm pad gap at the mean pad stiffness,
    ~2 N at the softest, enough to hold it at the lowest randomised friction (docs/physics.md, "Gripper")."""
    initial_pad_penetration: float = 0.001
    """How far the pads start inside the object's surface (m), near the squeeze's equilibrium, so the grip holds
    from the first substep instead of the object dropping while the contact builds up."""


def validate_device(device: str) -> str:
    """Return ``device`` if Warp knows it, else raise naming the devices that exist here."""
    available = [d.alias for d in wp.get_devices()]
    if device not in available:
        raise ValueError(f"device={device!r} is not available; allowed: {available}")
    return device


def build_robot_builder(cfg: SceneCfg) -> newton.ModelBuilder:
    """One world: the robot with its actuation from ``RobotCfg`` and the object grasped between the pads."""
    if not Path(cfg.mjcf_path).is_file():
        raise FileNotFoundError(f"robot MJCF not found at {cfg.mjcf_path}; expected robots/go2_wx250s/go2_wx250s.xml")
    builder = newton.ModelBuilder()
    newton.solvers.SolverMuJoCo.register_custom_attributes(builder)
    builder.rigid_gap = cfg.physics.contact_gap
    builder.add_mjcf(
        str(cfg.mjcf_path),
        floating=True,
        parse_visuals=False,
        enable_self_collisions=False,
    )
    joint_index = {label.rsplit("/", 1)[-1]: j for j, label in enumerate(builder.joint_label)}
    default_pose = cfg.robot.default_pose()
    stiffness, damping = cfg.robot.per_joint("stiffness"), cfg.robot.per_joint("damping")
    effort, velocity = cfg.robot.per_joint("effort_limit"), cfg.robot.per_joint("velocity_limit")
    armature = cfg.robot.per_joint("armature")
    for i, name in enumerate(go2_wx250s.ACTUATED_JOINTS):
        joint = joint_index[name]
        dof, coord = builder.joint_qd_start[joint], builder.joint_q_start[joint]
        builder.joint_q[coord] = default_pose[i]
        builder.joint_target_q[coord] = default_pose[i]
        builder.joint_target_mode[dof] = int(newton.JointTargetMode.POSITION)
        builder.joint_target_ke[dof] = stiffness[i]
        builder.joint_target_kd[dof] = damping[i]
        builder.joint_effort_limit[dof] = effort[i]
        builder.joint_velocity_limit[dof] = velocity[i]
        builder.joint_armature[dof] = armature[i]
    # The grasp is already established: fingers on the object's surface, target squeezed past it.
    gripper, mimic = joint_index[go2_wx250s.GRIPPER_JOINT], joint_index[go2_wx250s.MIMIC_JOINT]
    half_width = cfg.object.grasp_half_width() - cfg.initial_pad_penetration
    builder.joint_q[builder.joint_q_start[gripper]] = half_width
    builder.joint_target_q[builder.joint_q_start[gripper]] = gripper_target(cfg)
    builder.joint_q[builder.joint_q_start[mimic]] = -half_width
    builder.joint_target_q[builder.joint_q_start[mimic]] = -gripper_target(cfg)
    # Each finger has its own drive with the gripper's gains, so each pad gets the full effort limit; the joint
    # equality only keeps the two symmetric (a linkage), it no longer carries the right pad's load.
    gripper_dof, mimic_dof = builder.joint_qd_start[gripper], builder.joint_qd_start[mimic]
    builder.joint_target_mode[mimic_dof] = int(newton.JointTargetMode.POSITION)
    for array in ("joint_target_ke", "joint_target_kd", "joint_effort_limit", "joint_velocity_limit", "joint_armature"):
        getattr(builder, array)[mimic_dof] = getattr(builder, array)[gripper_dof]

    ee_pose = _ee_pose(builder)
    add_object(builder, cfg.object, ee_pose)
    return builder


def gripper_target(cfg: SceneCfg) -> float:
    """The gripper's default target for this object: its half width minus the initial squeeze."""
    return cfg.object.grasp_half_width() - cfg.initial_gripper_squeeze


def default_joint_pos(cfg: SceneCfg) -> list[float]:
    """``RobotCfg``'s default pose with the gripper entry replaced by the object-dependent grasp target."""
    pose = cfg.robot.default_pose()
    pose[go2_wx250s.ACTUATED_JOINTS.index(go2_wx250s.GRIPPER_JOINT)] = gripper_target(cfg)
    return pose


def _ee_pose(builder: newton.ModelBuilder) -> wp.transform:
    """World pose of the end-effector body in the builder's current joint configuration."""
    model = builder.finalize(device="cpu")
    state = model.state()
    newton.eval_fk(model, model.joint_q, model.joint_qd, state)
    ee = body_index(model.body_label, go2_wx250s.EE_BODY)
    pose = state.body_q.numpy()[ee]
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


def env_origins(model: newton.Model, num_envs: int) -> np.ndarray:
    """(N, 3) world offsets of each replicated world, read from the initial root positions."""
    q = model.joint_q.numpy().reshape(num_envs, -1)
    origins = q[:, :3].copy()
    origins[:, 2] = 0.0
    return origins
