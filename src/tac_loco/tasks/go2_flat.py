"""The Go2 (no arm) tracking planar velocity commands on flat ground: the proof that the core is robot-agnostic and a
task whose throughput compares with Isaac Lab's and mjlab's Go2 flat velocity tasks.

Built only from configs on the generic core: the Go2 scene entity (``tac_loco.robots.entities.go2_scene_cfg``), the
generic MDP terms and a plain rsl_rl PPO learner. The reward terms and weights follow Isaac Lab's
``UnitreeGo2FlatEnvCfg`` (its rough-terrain weights with the flat overrides: orientation -2.5, air time 0.25); where
that config relies on what this core lacks, the choice is ours: the yaw-rate command is drawn directly (no heading
command), joints reset to the default pose plus +-0.1 rad, and the base pose is not randomised at reset.
"""

from __future__ import annotations

from typing import Any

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
from tac_loco.robots.go2 import LEG_JOINTS, TRUNK_BODY

GO2_FLAT_TASK_ID = "TacLoco-Go2-Flat-v0"


def _policy_terms() -> dict[str, ObservationTermCfg]:
    """Shared by actor and critic; the noise applies only in the group with corruption enabled. The joint order is
    spelled out for an exported policy's spec."""
    joints = {"joint_names": LEG_JOINTS}
    return {
        "base_lin_vel": ObservationTermCfg(func=mdp.base_lin_vel, noise=UniformNoiseCfg(low=-0.1, high=0.1)),
        "base_ang_vel": ObservationTermCfg(func=mdp.base_ang_vel, noise=UniformNoiseCfg(low=-0.2, high=0.2)),
        "projected_gravity": ObservationTermCfg(
            func=mdp.projected_gravity, noise=UniformNoiseCfg(low=-0.05, high=0.05)
        ),
        "velocity_command": ObservationTermCfg(func=mdp.generated_command, params={"command_name": "base_velocity"}),
        "joint_pos": ObservationTermCfg(
            func=mdp.joint_pos_rel, params=joints, noise=UniformNoiseCfg(low=-0.01, high=0.01)
        ),
        "joint_vel": ObservationTermCfg(func=mdp.joint_vel, params=joints, noise=UniformNoiseCfg(low=-1.5, high=1.5)),
        "last_action": ObservationTermCfg(func=mdp.last_action),
    }


def go2_flat_env_cfg() -> ManagerBasedRlEnvCfg:
    from tac_loco.robots.entities import go2_scene_cfg  # lazily: registering task ids must not need the simulation

    command = {"command_name": "base_velocity"}
    return ManagerBasedRlEnvCfg(
        scene=go2_scene_cfg(num_envs=4096),
        episode_length_s=20.0,
        actions={"legs": ActionTermCfg(joint_names=LEG_JOINTS, scale=0.25)},
        commands={
            "base_velocity": CommandTermCfg(
                func=mdp.UniformPlanarVelocityCommand,
                resampling_time_range=(10.0, 10.0),
                params={"lin_vel_x": (-1.0, 1.0), "lin_vel_y": (-1.0, 1.0), "ang_vel_z": (-1.0, 1.0)},
            )
        },
        observations={
            "policy": ObservationGroupCfg(terms=_policy_terms(), enable_corruption=True),
            "critic": ObservationGroupCfg(terms=_policy_terms()),
        },
        rewards={
            "loco": RewardGroupCfg(
                terms={
                    "track_lin_vel_xy": RewardTermCfg(
                        func=mdp.track_lin_vel_xy_exp, weight=1.5, params={**command, "std": 0.5}
                    ),
                    "track_ang_vel_z": RewardTermCfg(
                        func=mdp.track_ang_vel_z_exp, weight=0.75, params={**command, "std": 0.5}
                    ),
                    "lin_vel_z": RewardTermCfg(func=mdp.lin_vel_z_l2, weight=-2.0),
                    "ang_vel_xy": RewardTermCfg(func=mdp.ang_vel_xy_l2, weight=-0.05),
                    "joint_torques": RewardTermCfg(func=mdp.joint_torques_l2, weight=-2.0e-4),
                    "joint_acc": RewardTermCfg(func=mdp.JointAccelerationL2, weight=-2.5e-7),
                    "action_rate": RewardTermCfg(func=mdp.action_rate_l2, weight=-0.01),
                    "feet_air_time": RewardTermCfg(
                        func=mdp.FeetAirTimeReward, weight=0.25, params={**command, "threshold": 0.5}
                    ),
                    "flat_orientation": RewardTermCfg(func=mdp.flat_orientation_l2, weight=-2.5),
                }
            )
        },
        terminations={
            "time_out": TerminationTermCfg(func=mdp.time_out, time_out=True),
            "base_contact": TerminationTermCfg(func=mdp.illegal_contact, params={"slot": "trunk", "threshold": 1.0}),
        },
        events={
            "base_mass": EventTermCfg(
                func=mdp.randomize_body_mass, mode="startup", params={"body": TRUNK_BODY, "delta_range": (-1.0, 3.0)}
            ),
            "reset_joints": EventTermCfg(
                func=mdp.reset_joints_around_default,
                mode="reset",
                params={"position_range": (-0.1, 0.1), "velocity_range": (0.0, 0.0)},
            ),
        },
    )


def go2_flat_rl_cfg(
    env_cfg: ManagerBasedRlEnvCfg,
    *,
    max_iterations: int = 1500,
    save_interval: int = 50,
    experiment_name: str = "go2_flat",
    run_name: str = "",
    logger: str = "tensorboard",
    print_model: bool = False,
    tf32: bool = False,
    cuda_graph: bool = False,
    cuda_graph_update: bool = False,
) -> dict[str, Any]:
    """Plain rsl_rl PPO with MLP actor and critic (Isaac Lab's ``UnitreeGo2FlatPPORunnerCfg`` sizes and
    hyperparameters); ``env_cfg`` is not read: the observation groups are fixed by ``go2_flat_env_cfg``. ``print_model``
    ``tf32`` and ``cuda_graph`` as in ``tac_loco_train_cfg``; ``cuda_graph_update`` is refused by the runner (rsl_rl's
    PPO has no captured update)."""
    # lazily: registering task ids must not import the learner
    from tac_loco.rl.config import PPO_HYPERPARAMETERS, runner_settings

    run = runner_settings(
        num_steps_per_env=24,
        max_iterations=max_iterations,
        save_interval=save_interval,
        experiment_name=experiment_name,
        run_name=run_name,
        logger=logger,
        print_model=print_model,
        tf32=tf32,
        cuda_graph=cuda_graph,
        cuda_graph_update=cuda_graph_update,
    )
    return {
        **run,
        "obs_groups": {"actor": ["policy"], "critic": ["critic"]},
        "actor": {
            "class_name": "MLPModel",
            "hidden_dims": [128, 128, 128],
            "activation": "elu",
            "obs_normalization": False,
            "distribution_cfg": {
                "class_name": "tac_loco.rl.models:SyncFreeGaussianDistribution", "init_std": 1.0, "std_type": "scalar"
            },
        },
        "critic": {"class_name": "MLPModel", "hidden_dims": [128, 128, 128], "activation": "elu"},
        "algorithm": {"class_name": "PPO", **PPO_HYPERPARAMETERS},
    }
