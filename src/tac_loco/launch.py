"""Shared by train.py and play.py: device resolution and building a registered task."""

from __future__ import annotations

import gymnasium
import torch
import warp as wp


def resolve_device(device: str) -> str:
    """``auto`` picks ``cuda:0`` when both torch and Warp see a GPU, else ``cpu``; other names pass through."""
    if device == "auto":
        return "cuda:0" if torch.cuda.is_available() and wp.is_cuda_available() else "cpu"
    return device


def task_ids() -> list[str]:
    """Every gymnasium id registered through ``register_task`` (importing ``tac_loco.tasks`` registers ours)."""
    import tac_loco.tasks  # noqa: F401
    from tac_loco.envs.registry import make_env

    return sorted(task_id for task_id, spec in gymnasium.registry.items() if spec.entry_point is make_env)


def make_task_env(task_id: str, num_envs: int, device: str, seed: int | None = None):
    """Build the ``ManagerBasedRlEnv`` of a registered task id."""
    known = task_ids()
    if task_id not in known:
        raise ValueError(f"task id {task_id!r} is not registered; allowed: {known}")
    if seed is not None:
        torch.manual_seed(seed)
    return gymnasium.make(task_id, num_envs=num_envs, device=device).unwrapped
