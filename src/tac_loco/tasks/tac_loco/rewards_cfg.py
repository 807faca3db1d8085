"""The paper's reward table as two reward groups, built from ``TacLocoRewardCfg``.

Group order is ``loco`` then ``manip``: the reward manager keeps the config order, so the columns of
``extras["reward_groups"]`` (and the multi-critic value heads) are (loco, manip).
"""

from __future__ import annotations

from tac_loco.envs import mdp
from tac_loco.managers import RewardGroupCfg, RewardTermCfg
from tac_loco.robots.go2_wx250s import LEG_JOINTS
from tac_loco.tasks.tac_loco.constants import TacLocoRewardCfg
from tac_loco.tasks.tac_loco.mdp import rewards

HIP_JOINTS = LEG_JOINTS[0::3]
THIGH_CALF_JOINTS = tuple(joint for joint in LEG_JOINTS if joint not in HIP_JOINTS)


def tac_loco_reward_groups(
    cfg: TacLocoRewardCfg,
    force_moderation: bool = True,
    slip_and_retention: bool = True,
    manip_action_terms: tuple[str, ...] = ("arm", "gripper"),
) -> dict[str, RewardGroupCfg]:
    """``loco`` and ``manip`` groups; the flags drop the grasp terms for the NoForceReward and NoSlipRetention
    ablations, ``manip_action_terms`` lets a variant without a gripper action (FixedGripper) keep only ``arm``."""
    return {
        "loco": RewardGroupCfg(terms=_loco_terms(cfg)),
        "manip": RewardGroupCfg(terms=_manip_terms(cfg, force_moderation, slip_and_retention, manip_action_terms)),
    }


def _manip_terms(
    cfg: TacLocoRewardCfg, force_moderation: bool, slip_and_retention: bool, action_terms: tuple[str, ...]
) -> dict[str, RewardTermCfg]:
    terms = {}
    if slip_and_retention:
        terms["retention"] = RewardTermCfg(
            func=rewards.object_retention,
            weight=cfg.weight_retention,
            params={"distance": cfg.retention_distance, "sharpness": cfg.retention_sharpness},
        )
        terms["slip"] = RewardTermCfg(
            func=rewards.object_slip, weight=cfg.weight_slip, params={"velocity": cfg.slip_velocity}
        )
    if force_moderation:
        terms["force_moderation"] = RewardTermCfg(func=rewards.grasp_force_norm, weight=cfg.weight_force_moderation)
    command = {"command_name": "ee_position"}
    terms["ee_position_exp"] = RewardTermCfg(
        func=rewards.ee_position_exp,
        weight=cfg.weight_ee_position_exp,
        params={**command, "sigma": cfg.ee_position_sigma},
    )
    terms["ee_position_l1"] = RewardTermCfg(
        func=rewards.ee_position_l1, weight=cfg.weight_ee_position_l1, params=command
    )
    terms["action_rate"] = RewardTermCfg(
        func=rewards.action_terms_rate_l2,
        weight=cfg.weight_manip_action_rate,
        params={"action_terms": action_terms},
    )
    terms["action_smoothness"] = RewardTermCfg(
        func=rewards.action_smoothness,
        weight=cfg.weight_manip_action_smoothness,
        params={"action_terms": action_terms},
    )
    return terms


def _loco_terms(cfg: TacLocoRewardCfg) -> dict[str, RewardTermCfg]:
    command = {"command_name": "base_velocity"}
    threshold = {"threshold": cfg.foot_contact_threshold}
    return {
        "lin_vel": RewardTermCfg(
            func=rewards.lin_vel_x_exp, weight=cfg.weight_lin_vel, params={**command, "sigma": cfg.lin_vel_sigma}
        ),
        "yaw_rate": RewardTermCfg(
            func=rewards.yaw_rate_exp, weight=cfg.weight_yaw_rate, params={**command, "sigma": cfg.yaw_rate_sigma}
        ),
        "vertical_velocity": RewardTermCfg(func=mdp.lin_vel_z_l2, weight=cfg.weight_vertical_velocity),
        "roll_pitch_rate": RewardTermCfg(func=mdp.ang_vel_xy_l2, weight=cfg.weight_roll_pitch_rate),
        "leg_torque": RewardTermCfg(
            func=mdp.joint_torques_l2, weight=cfg.weight_leg_torque, params={"joint_names": LEG_JOINTS}
        ),
        "leg_acceleration": RewardTermCfg(
            func=mdp.JointAccelerationL2, weight=cfg.weight_leg_acceleration, params={"joint_names": LEG_JOINTS}
        ),
        "feet_air_time": RewardTermCfg(
            func=rewards.FeetAirTime,
            weight=cfg.weight_feet_air_time,
            params={**threshold, "target": cfg.air_time_target, "scale": cfg.air_time_scale},
        ),
        "feet_contact": RewardTermCfg(
            func=rewards.feet_contact_force_min,
            weight=cfg.weight_feet_contact,
            params={"force_cap": cfg.foot_contact_force_cap},
        ),
        "hip_deviation": RewardTermCfg(
            func=mdp.joint_deviation_l1, weight=cfg.weight_hip_deviation, params={"joint_names": HIP_JOINTS}
        ),
        "thigh_calf_deviation": RewardTermCfg(
            func=mdp.joint_deviation_l1,
            weight=cfg.weight_thigh_calf_deviation,
            params={"joint_names": THIGH_CALF_JOINTS},
        ),
        "action_rate": RewardTermCfg(
            func=mdp.action_rate_l2, weight=cfg.weight_loco_action_rate, params={"action_term": "legs"}
        ),
        "action_smoothness": RewardTermCfg(
            func=rewards.action_smoothness,
            weight=cfg.weight_loco_action_smoothness,
            params={"action_terms": ("legs",)},
        ),
        "base_height": RewardTermCfg(
            func=mdp.base_height_l2, weight=cfg.weight_base_height, params={"target_height": cfg.base_height_target}
        ),
        "base_orientation": RewardTermCfg(func=mdp.flat_orientation_l2, weight=cfg.weight_base_orientation),
        "feet_gait": RewardTermCfg(
            func=rewards.FeetGait,
            weight=cfg.weight_feet_gait,
            params={**threshold, "sigma": cfg.gait_sigma, "max_error": cfg.gait_max_error},
        ),
    }
