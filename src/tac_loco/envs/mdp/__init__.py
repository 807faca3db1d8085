"""Reusable term functions and classes (the MDP building blocks tasks are declared from)."""

from tac_loco.envs.mdp.commands import UniformVelocityCommand
from tac_loco.envs.mdp.events import (
    randomize_body_mass,
    randomize_friction,
    randomize_pd_gains,
    reset_joints_around_default,
)
from tac_loco.envs.mdp.observations import (
    base_ang_vel,
    base_height,
    base_lin_vel,
    foot_contact,
    generated_command,
    joint_pos_rel,
    joint_torque,
    joint_vel,
    last_action,
    projected_gravity,
)
from tac_loco.envs.mdp.rewards import (
    action_rate_l2,
    base_height_l2,
    flat_orientation_l2,
    is_alive,
    joint_deviation_l1,
    joint_torques_l2,
    track_velocity_command_exp,
)
from tac_loco.envs.mdp.terminations import base_height_below, time_out

__all__ = [
    "UniformVelocityCommand",
    "action_rate_l2",
    "base_ang_vel",
    "base_height",
    "base_height_below",
    "base_height_l2",
    "base_lin_vel",
    "flat_orientation_l2",
    "foot_contact",
    "generated_command",
    "is_alive",
    "joint_deviation_l1",
    "joint_pos_rel",
    "joint_torque",
    "joint_torques_l2",
    "joint_vel",
    "last_action",
    "projected_gravity",
    "randomize_body_mass",
    "randomize_friction",
    "randomize_pd_gains",
    "reset_joints_around_default",
    "time_out",
    "track_velocity_command_exp",
]
