"""Termination terms: ``func(env, **params) -> (num_envs,) bool``."""

from __future__ import annotations

from typing import TYPE_CHECKING

import torch

if TYPE_CHECKING:
    from tac_loco.envs.manager_based_rl_env import ManagerBasedRlEnv


def time_out(env: ManagerBasedRlEnv) -> torch.Tensor:
    """The episode reached ``episode_length_s``; configure it with ``time_out=True``."""
    return env.episode_length_buf >= env.max_episode_length


def base_height_below(env: ManagerBasedRlEnv, min_height: float) -> torch.Tensor:
    return env.sim.data.root_pose[:, 2] < min_height


def illegal_contact(
    env: ManagerBasedRlEnv, slot: str, threshold: float = 1.0, sensor: str = "contact_forces"
) -> torch.Tensor:
    """A contact sensor slot (e.g. the trunk against the ground) carries more than ``threshold`` newtons."""
    contacts = env.sim.sensor(sensor)
    return contacts.data[:, contacts.slot(slot)].norm(dim=1) > threshold
