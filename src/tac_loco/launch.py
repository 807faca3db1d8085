"""Shared by train.py, play.py and the benchmarks: device and rank resolution, building a registered task."""

from __future__ import annotations

import os
from collections.abc import Callable
from typing import TYPE_CHECKING, NamedTuple

import gymnasium
import torch
import warp as wp

if TYPE_CHECKING:
    from tac_loco.envs import ManagerBasedRlEnvCfg


def resolve_device(device: str) -> str:
    """``auto`` picks ``cuda:0`` when both torch and Warp see a GPU, else ``cpu``; other names pass through."""
    if device == "auto":
        return "cuda:0" if torch.cuda.is_available() and wp.is_cuda_available() else "cpu"
    return device


class Ranks(NamedTuple):
    """This process's place in a ``torchrun`` job (rank 0 of 1 outside one)."""

    rank: int
    local_rank: int
    world_size: int


def torchrun_ranks() -> Ranks:
    """Read from the variables ``torchrun`` sets; a rank outside the world is an error, not a silent default."""
    ranks = Ranks(*(int(os.environ.get(name, default)) for name, default in
                    (("RANK", "0"), ("LOCAL_RANK", "0"), ("WORLD_SIZE", "1"))))  # fmt: skip
    if not (0 <= ranks.rank < ranks.world_size and 0 <= ranks.local_rank < ranks.world_size):
        raise ValueError(
            f"RANK={ranks.rank} and LOCAL_RANK={ranks.local_rank} must lie in [0, WORLD_SIZE={ranks.world_size})"
        )
    return ranks


def rank_device(device: str, ranks: Ranks) -> str:
    """The resolved device, moved to ``cuda:<local rank>`` when several ranks share a host's GPUs."""
    device = resolve_device(device)
    if device.startswith("cuda") and ranks.world_size > 1:
        return f"cuda:{ranks.local_rank}"
    return device


def task_ids() -> list[str]:
    """Every gymnasium id registered through ``register_task`` (importing ``tac_loco.tasks`` registers ours)."""
    import tac_loco.tasks  # noqa: F401
    from tac_loco.envs.registry import make_env

    return sorted(task_id for task_id, spec in gymnasium.registry.items() if spec.entry_point is make_env)


def make_task_env(
    task_id: str,
    num_envs: int,
    device: str,
    seed: int | None = None,
    cfg_transform: Callable[[ManagerBasedRlEnvCfg], None] | None = None,
):
    """Build the ``ManagerBasedRlEnv`` of a registered task id; ``cfg_transform`` edits its config first."""
    known = task_ids()
    if task_id not in known:
        raise ValueError(f"task id {task_id!r} is not registered; allowed: {known}")
    if seed is not None:
        torch.manual_seed(seed)
    return gymnasium.make(task_id, num_envs=num_envs, device=device, cfg_transform=cfg_transform).unwrapped
