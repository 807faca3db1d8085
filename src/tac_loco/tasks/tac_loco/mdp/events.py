"""TAC-LOCO domain randomisation and the randomised initial grasp configuration: event terms
``func(env, env_mask, **params)``, drawing for every env (the simulation keeps the draws where the mask is set)."""

from __future__ import annotations

import functools
from typing import TYPE_CHECKING

import torch

from tac_loco.robots.go2_wx250s import ACTUATED_JOINTS, ARM_JOINTS

if TYPE_CHECKING:
    from tac_loco.envs.manager_based_rl_env import ManagerBasedRlEnv


def _uniform(value_range: tuple[float, float], count: int, device: str) -> torch.Tensor:
    return torch.empty(count, device=device).uniform_(*value_range)


def randomize_static_dynamic_friction(
    env: ManagerBasedRlEnv,
    env_mask: torch.Tensor,
    group: str,
    static_range: tuple[float, float],
    dynamic_range: tuple[float, float],
) -> None:
    """Draw a static and a dynamic coefficient per env (the paper's PhysX pair) and give MuJoCo, which has one
    Coulomb coefficient for sticking and sliding, their mean, clamping dynamic <= static as PhysX requires."""
    static = _uniform(static_range, env.num_envs, env.device)
    dynamic = torch.minimum(_uniform(dynamic_range, env.num_envs, env.device), static)
    env.sim.set_friction(env_mask, group, 0.5 * (static + dynamic))


def reset_arm_configuration(
    env: ManagerBasedRlEnv, env_mask: torch.Tensor, offset_range: dict[str, tuple[float, float]]
) -> dict[str, torch.Tensor]:
    """Initial pose: default legs, each arm joint offset uniformly (clamped to its limits), the gripper at the
    established grasp (pads just inside the object's surface); the simulation then places the object at the EE."""
    unknown = set(offset_range) - set(ARM_JOINTS)
    if unknown:
        raise ValueError(f"offset_range names unknown arm joints {sorted(unknown)}; allowed: {list(ARM_JOINTS)}")
    sim = env.sim
    low, high = _offset_bounds(tuple((k, tuple(v)) for k, v in sorted(offset_range.items())), env.device)
    offsets = low + (high - low) * torch.rand(env.num_envs, len(ACTUATED_JOINTS), device=env.device)
    joint_pos = sim.initial_joint_pos + offsets
    lower, upper = sim.joint_limits.unbind(-1)
    return {"joint_pos": joint_pos.clamp(lower, upper)}


@functools.cache
def _offset_bounds(offset_range: tuple[tuple[str, tuple[float, float]], ...], device: str) -> torch.Tensor:
    """(2, NUM_ACTUATED) low and high offsets, made once per range: copying them to a GPU every reset would make
    the host wait for it."""
    ranges = dict(offset_range)
    bounds = [ranges.get(name, (0.0, 0.0)) for name in ACTUATED_JOINTS]
    return torch.tensor(bounds, dtype=torch.float32, device=device).T.contiguous()


def randomize_tactile(env: ManagerBasedRlEnv, env_mask: torch.Tensor) -> None:
    """Pad compliant-contact stiffness and taxel penetration allowance per env (see docs/tactile.md)."""
    env.sim.randomize_tactile(env_mask)
