"""Event terms: ``func(env, env_mask, **params)`` with ``env_mask`` (N,) bool. Draws are made for every env; the
simulation keeps them where the mask is set. Reset events return initial-state overrides (one row per env) for the
one simulation reset; randomisation goes through the simulation's per-env setters, which change Newton's model
arrays in place (no model rebuild)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import torch

from tac_loco.managers import joint_index

if TYPE_CHECKING:
    from tac_loco.envs.manager_based_rl_env import ManagerBasedRlEnv


def _uniform(value_range: tuple[float, float], shape: tuple[int, ...], device: str) -> torch.Tensor:
    return torch.empty(shape, device=device).uniform_(*value_range)


def reset_joints_around_default(
    env: ManagerBasedRlEnv,
    env_mask: torch.Tensor,
    position_range: tuple[float, float],
    velocity_range: tuple[float, float],
    joint_names: tuple[str, ...] | None = None,
) -> dict[str, torch.Tensor]:
    """Default pose plus uniform offsets on ``joint_names`` (None: all; clamped to the limits), uniform velocities
    there."""
    sim, index, count = env.sim, joint_index(env, joint_names), env.num_envs
    joint_pos = sim.default_joint_pos.expand(count, -1).clone()
    joint_vel = torch.zeros_like(joint_pos)
    selected = joint_pos[:, index]
    joint_pos[:, index] = selected + _uniform(position_range, tuple(selected.shape), env.device)
    joint_vel[:, index] = _uniform(velocity_range, tuple(selected.shape), env.device)
    lower, upper = sim.joint_limits.unbind(-1)
    return {"joint_pos": joint_pos.clamp(lower, upper), "joint_vel": joint_vel}


def randomize_friction(
    env: ManagerBasedRlEnv, env_mask: torch.Tensor, group: str, mu_range: tuple[float, float]
) -> None:
    """Friction coefficient of one of the robot's shape groups (e.g. ``ground``: the feet), one draw per env."""
    env.sim.set_friction(env_mask, group, _uniform(mu_range, (env.num_envs,), env.device))


def randomize_body_mass(
    env: ManagerBasedRlEnv, env_mask: torch.Tensor, body: str, delta_range: tuple[float, float]
) -> None:
    """Mass offset (kg) of one body from its nominal mass, one draw per env. Use it at ``startup``: a mass change
    reruns MuJoCo's constants, and on CUDA ``reset`` events run on every step."""
    env.sim.set_body_mass_offset(env_mask, body, _uniform(delta_range, (env.num_envs,), env.device))


def randomize_pd_gains(
    env: ManagerBasedRlEnv, env_mask: torch.Tensor, joint_group: str, scale_range: tuple[float, float]
) -> None:
    """One multiplier of the nominal stiffness and damping of one of the robot's actuator groups (e.g. ``legs``)."""
    env.sim.set_pd_gain_scale(env_mask, joint_group, _uniform(scale_range, (env.num_envs,), env.device))
