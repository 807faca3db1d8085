"""A small demo task: stand still on zero velocity commands holding the arm in its default pose.

It exercises every manager on the real robot (19 joint-position actions in three terms, proprio observations, the
``loco``/``manip`` reward groups, a time-out and a failure, startup and reset events) and is what the env smoke test,
``python -m tac_loco.inspect`` and ``benchmarks/env.py`` run. The TAC-LOCO task itself lives elsewhere.
"""

from __future__ import annotations

from tac_loco.envs import ManagerBasedRlEnvCfg, mdp
from tac_loco.managers import (
    ActionTermCfg,
    CommandTermCfg,
    EventTermCfg,
    ObservationGroupCfg,
    ObservationTermCfg,
    RewardGroupCfg,
    RewardTermCfg,
    TerminationTermCfg,
    UniformNoiseCfg,
)
from tac_loco.robots.go2_wx250s import ARM_JOINTS, GRIPPER_JOINT, LEG_JOINTS, NOMINAL_TRUNK_HEIGHT

STAND_TASK_ID = "TacLoco-Go2-WX250s-Stand-v0"


def _proprio_terms() -> dict[str, ObservationTermCfg]:
    """Shared by actor and critic; the noise applies only in the group with corruption enabled."""
    return {
        "base_ang_vel": ObservationTermCfg(func=mdp.base_ang_vel, noise=UniformNoiseCfg(low=-0.2, high=0.2)),
        "projected_gravity": ObservationTermCfg(
            func=mdp.projected_gravity, noise=UniformNoiseCfg(low=-0.05, high=0.05)
        ),
        "joint_pos": ObservationTermCfg(func=mdp.joint_pos_rel, noise=UniformNoiseCfg(low=-0.01, high=0.01)),
        "joint_vel": ObservationTermCfg(func=mdp.joint_vel, noise=UniformNoiseCfg(low=-1.5, high=1.5), scale=0.05),
        "last_action": ObservationTermCfg(func=mdp.last_action),
        "velocity_command": ObservationTermCfg(func=mdp.generated_command, params={"command_name": "base_velocity"}),
    }


def stand_env_cfg() -> ManagerBasedRlEnvCfg:
    from tac_loco.robots.entities import go2_wx250s_scene_cfg  # lazily: registering task ids must not need the sim

    return ManagerBasedRlEnvCfg(
        scene=go2_wx250s_scene_cfg(),
        episode_length_s=10.0,
        actions={
            "legs": ActionTermCfg(joint_names=LEG_JOINTS, scale=0.25),
            "arm": ActionTermCfg(joint_names=ARM_JOINTS, scale=0.25),
            "gripper": ActionTermCfg(joint_names=(GRIPPER_JOINT,), scale=0.005),
        },
        commands={
            "base_velocity": CommandTermCfg(
                func=mdp.UniformVelocityCommand,
                resampling_time_range=(10.0, 10.0),
                params={"lin_vel_x": (0.0, 0.0), "ang_vel_z": (0.0, 0.0)},
            )
        },
        observations={
            "policy": ObservationGroupCfg(terms=_proprio_terms(), enable_corruption=True),
            "critic": ObservationGroupCfg(
                terms={
                    **_proprio_terms(),
                    "base_lin_vel": ObservationTermCfg(func=mdp.base_lin_vel),
                    "base_height": ObservationTermCfg(func=mdp.base_height),
                    "joint_torque": ObservationTermCfg(func=mdp.joint_torque, scale=0.05),
                    "foot_contact": ObservationTermCfg(func=mdp.foot_contact),
                }
            ),
        },
        rewards={
            "loco": RewardGroupCfg(
                terms={
                    "track_velocity": RewardTermCfg(
                        func=mdp.track_velocity_command_exp,
                        weight=1.0,
                        params={"command_name": "base_velocity", "std": 0.25},
                    ),
                    "base_height": RewardTermCfg(
                        func=mdp.base_height_l2, weight=-20.0, params={"target_height": NOMINAL_TRUNK_HEIGHT}
                    ),
                    "flat_orientation": RewardTermCfg(func=mdp.flat_orientation_l2, weight=-2.0),
                    "leg_torques": RewardTermCfg(
                        func=mdp.joint_torques_l2, weight=-1e-4, params={"joint_names": LEG_JOINTS}
                    ),
                    "leg_action_rate": RewardTermCfg(
                        func=mdp.action_rate_l2, weight=-0.01, params={"action_term": "legs"}
                    ),
                }
            ),
            "manip": RewardGroupCfg(
                terms={
                    "arm_pose": RewardTermCfg(
                        func=mdp.joint_deviation_l1, weight=-0.5, params={"joint_names": ARM_JOINTS}
                    ),
                    "arm_action_rate": RewardTermCfg(
                        func=mdp.action_rate_l2, weight=-0.01, params={"action_term": "arm"}
                    ),
                }
            ),
        },
        terminations={
            "time_out": TerminationTermCfg(func=mdp.time_out, time_out=True),
            "base_too_low": TerminationTermCfg(func=mdp.base_height_below, params={"min_height": 0.12}),
        },
        events={
            "reset_joints": EventTermCfg(
                func=mdp.reset_joints_around_default,
                mode="reset",
                params={
                    "position_range": (-0.1, 0.1),
                    "velocity_range": (-0.1, 0.1),
                    "joint_names": LEG_JOINTS + ARM_JOINTS,
                },
            ),
        },
    )
