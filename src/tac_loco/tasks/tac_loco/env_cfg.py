"""The TAC-LOCO task and its ablations, declared as data (numbers from the paper's tables unless noted).

Variants (gymnasium ids in ``TASK_IDS``; Hydra names in ``tasks/task/*.yaml``):

* ``tactile``: the full method.
* ``proprio``: no tactile observation; the gripper width stays observable.
* ``no_force_reward``: without the force-moderation term.
* ``no_slip_retention``: without the slip and retention terms.
* ``fixed_gripper``: Deep Whole-Body Control's setting: the gripper holds its initial target, no gripper action, no
  tactile input.

The variants differ only there: every variant simulates the same scene (the tactile sensor and its pad-stiffness
randomisation included, whether or not the policy observes the maps) with the same events
(``tests/test_variants.py``).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from tac_loco.envs import ManagerBasedRlEnvCfg
from tac_loco.envs import mdp as generic
from tac_loco.managers import ActionTermCfg, CommandTermCfg, EventTermCfg, TerminationTermCfg
from tac_loco.robots.go2_wx250s import ARM_JOINTS, EE_BODY, GRIPPER_JOINT, LEG_JOINTS, TRUNK_BODY
from tac_loco.tasks.tac_loco.constants import TacLocoRewardCfg
from tac_loco.tasks.tac_loco.mdp import commands, events, external_force, terminations
from tac_loco.tasks.tac_loco.observations_cfg import HISTORY_LENGTH, tac_loco_observation_groups
from tac_loco.tasks.tac_loco.rewards_cfg import tac_loco_reward_groups

TASK_IDS = {
    "tactile": "TacLoco-Go2-WX250s-Tactile-v0",
    "proprio": "TacLoco-Go2-WX250s-Proprio-v0",
    "no_force_reward": "TacLoco-Go2-WX250s-NoForceReward-v0",
    "no_slip_retention": "TacLoco-Go2-WX250s-NoSlipRetention-v0",
    "fixed_gripper": "TacLoco-Go2-WX250s-FixedGripper-v0",
}
GRIPPER_ACTION_TERM = "gripper"
"""The gripper's action term: absent in ``fixed_gripper``; the PPO config and the evaluation's gripper offset find it by
this name."""
GRIPPER_ACTION_SCALE = 0.006
"""Gripper target per unit action (m of the left finger's half gap), actions clipped to [-1, 1]. The default target
squeezes 4 mm past the object's surface (``SceneCfg.initial_gripper_squeeze``), so the targets span 10 mm of squeeze
(a = -1: 40 N per pad at every pad stiffness) to 2 mm open (a = +1: the object is let go); on the 30 mm cylinder the
pad gap spans 20.9-28 mm at the mean pad stiffness (docs/physics.md, "Gripper")."""
NO_RESAMPLE = (1.0e6, 1.0e6)
"""Commands are drawn once per episode, at reset."""


@dataclass
class TacLocoTaskCfg:
    """The knobs that distinguish the variants and the ranges from the paper's command and environment tables."""

    tactile: bool = True
    gripper_action: bool = True
    force_moderation: bool = True
    slip_and_retention: bool = True
    num_envs: int = 4096
    history_length: int = HISTORY_LENGTH
    rewards: TacLocoRewardCfg = field(default_factory=TacLocoRewardCfg)
    lin_vel_x: tuple[float, float] = (0.1, 0.8)
    ang_vel_z: tuple[float, float] = (-0.5, 0.5)
    ee_x: tuple[float, float] = (0.28, 0.51)
    ee_y: tuple[float, float] = (-0.35, 0.35)
    ee_z: tuple[float, float] = (-0.07, 0.20)
    trajectory_duration: tuple[float, float] = (4.0, 8.0)
    ground_static_friction: tuple[float, float] = (0.5, 1.5)
    ground_dynamic_friction: tuple[float, float] = (0.4, 1.0)
    gripper_static_friction: tuple[float, float] = (0.4, 1.2)
    gripper_dynamic_friction: tuple[float, float] = (0.3, 1.0)
    body_mass_offset: tuple[float, float] = (-0.5, 1.5)
    ee_mass_offset: tuple[float, float] = (0.0, 0.5)
    leg_gain_scale: tuple[float, float] = (0.9, 1.1)
    arm_gain_scale: tuple[float, float] = (0.8, 1.2)
    pull_stiffness: tuple[float, float] = (0.0, 18.0)
    pull_damping: tuple[float, float] = (0.1, 0.5)
    pull_threshold: tuple[float, float] = (0.5, 10.0)
    arm_reset_offsets: dict[str, tuple[float, float]] = field(
        default_factory=lambda: {
            "waist": (-0.4, 0.4),
            "shoulder": (-0.25, 0.25),
            "elbow": (-0.25, 0.25),
            "forearm_roll": (-0.2, 0.2),
            "wrist_angle": (-0.25, 0.25),
            "wrist_rotate": (-0.2, 0.2),
        }
    )
    """Our choice (the paper randomises the initial arm configuration without ranges): about +-15-25 degrees per
    joint keeps the grasped object in front of the robot and inside the EE command box's neighbourhood."""
    object_loss_distance: float = 0.05
    """Object-EE distance (m) past which the object has left the gripper: beyond the pads' 33 mm half-length."""
    object_loss_grace_s: float = 2.0
    success_reach_tolerance: float = 0.05
    """EE-target distance (m) on the last step within which a held episode counts as a success. Our choice: the
    paper's success is "completing the target EE motion without losing the grasp", with no tolerance given."""
    episode_length_s: float = 8.5
    """A cap just past the longest trajectory (8 s); episodes normally end when the trajectory completes."""


def tac_loco_env_cfg(task: TacLocoTaskCfg | None = None) -> ManagerBasedRlEnvCfg:
    from tac_loco.robots.entities import go2_wx250s_scene_cfg  # lazily: registering ids must not import the sim

    task = task or TacLocoTaskCfg()
    scene = go2_wx250s_scene_cfg(num_envs=task.num_envs)  # the tactile sensor in every variant, observed or not
    actions = {
        "legs": ActionTermCfg(joint_names=LEG_JOINTS, scale=0.25),
        "arm": ActionTermCfg(joint_names=ARM_JOINTS, scale=0.25),
    }
    if task.gripper_action:
        actions[GRIPPER_ACTION_TERM] = ActionTermCfg(
            joint_names=(GRIPPER_JOINT,), scale=GRIPPER_ACTION_SCALE, clip=(-1.0, 1.0)
        )
    return ManagerBasedRlEnvCfg(
        scene=scene,
        episode_length_s=task.episode_length_s,
        actions=actions,
        commands={
            "base_velocity": CommandTermCfg(
                func=generic.UniformVelocityCommand,
                resampling_time_range=NO_RESAMPLE,
                params={"lin_vel_x": task.lin_vel_x, "ang_vel_z": task.ang_vel_z},
            ),
            "ee_position": CommandTermCfg(
                func=commands.EeTrajectoryCommand,
                resampling_time_range=NO_RESAMPLE,
                params={
                    "x_range": task.ee_x,
                    "y_range": task.ee_y,
                    "z_range": task.ee_z,
                    "duration_range": task.trajectory_duration,
                },
            ),
        },
        observations=tac_loco_observation_groups(tactile=task.tactile, history_length=task.history_length),
        rewards=tac_loco_reward_groups(
            task.rewards,
            force_moderation=task.force_moderation,
            slip_and_retention=task.slip_and_retention,
            manip_action_terms=("arm", GRIPPER_ACTION_TERM) if task.gripper_action else ("arm",),
        ),
        terminations={
            "trajectory_complete": TerminationTermCfg(func=terminations.trajectory_complete, time_out=True),
            "time_out": TerminationTermCfg(func=generic.time_out, time_out=True),
            "robot_fallen": TerminationTermCfg(
                func=terminations.robot_fallen,
                params={"min_height": 0.12, "max_tilt_cos": 0.5, "contact_threshold": 1.0},
            ),
            "object_lost": TerminationTermCfg(
                func=terminations.GraspMonitor,
                params={
                    "loss_distance": task.object_loss_distance,
                    "grace_period_s": task.object_loss_grace_s,
                    "reach_tolerance": task.success_reach_tolerance,
                },
            ),
        },
        events=_events(task),
    )


def _events(task: TacLocoTaskCfg) -> dict[str, EventTermCfg]:
    reset = {
        "arm_configuration": EventTermCfg(
            func=events.reset_arm_configuration, mode="reset", params={"offset_range": task.arm_reset_offsets}
        ),
        "ground_friction": EventTermCfg(
            func=events.randomize_static_dynamic_friction,
            mode="reset",
            params={"group": "ground", "static_range": task.ground_static_friction,
                    "dynamic_range": task.ground_dynamic_friction},
        ),
        "gripper_friction": EventTermCfg(
            func=events.randomize_static_dynamic_friction,
            mode="reset",
            params={"group": "gripper", "static_range": task.gripper_static_friction,
                    "dynamic_range": task.gripper_dynamic_friction},
        ),
        "body_mass": EventTermCfg(
            func=generic.randomize_body_mass, mode="startup",
            params={"body": TRUNK_BODY, "delta_range": task.body_mass_offset},
        ),
        "ee_mass": EventTermCfg(
            func=generic.randomize_body_mass, mode="startup",
            params={"body": EE_BODY, "delta_range": task.ee_mass_offset},
        ),
        "leg_gains": EventTermCfg(
            func=generic.randomize_pd_gains, mode="reset",
            params={"joint_group": "legs", "scale_range": task.leg_gain_scale},
        ),
        "arm_gains": EventTermCfg(
            func=generic.randomize_pd_gains, mode="reset",
            params={"joint_group": "arm", "scale_range": task.arm_gain_scale},
        ),
        "object_pull": EventTermCfg(
            func=external_force.ObjectPullForce,
            mode="reset",
            params={"stiffness_range": task.pull_stiffness, "damping_range": task.pull_damping,
                    "threshold_range": task.pull_threshold},
        ),
        "tactile": EventTermCfg(func=events.randomize_tactile, mode="reset"),
    }
    return reset


def variant_cfg(name: str) -> TacLocoTaskCfg:
    """The ``TacLocoTaskCfg`` of a variant name (a key of ``TASK_IDS``)."""
    variants = {
        "tactile": TacLocoTaskCfg(),
        "proprio": TacLocoTaskCfg(tactile=False),
        "no_force_reward": TacLocoTaskCfg(force_moderation=False),
        "no_slip_retention": TacLocoTaskCfg(slip_and_retention=False),
        "fixed_gripper": TacLocoTaskCfg(tactile=False, gripper_action=False),
    }
    if name not in variants:
        raise ValueError(f"unknown TAC-LOCO variant {name!r}; allowed: {sorted(variants)}")
    return variants[name]
