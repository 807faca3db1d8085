"""Policies from files, for play.py and evaluation: a training checkpoint (``model_<it>.pt``) or an exported
TorchScript policy (``policy.pt`` with its ``policy.json`` beside it)."""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path

import torch
from tensordict import TensorDict

Policy = Callable[[TensorDict], torch.Tensor]


def load_inference_policy(path: Path, env) -> Policy:
    """A deterministic ``obs -> actions`` callable for ``env`` from ``path``."""
    path = Path(path)
    try:
        scripted = torch.jit.load(str(path), map_location=env.device)
    except RuntimeError:
        return _from_training_checkpoint(path, env)
    return _from_exported(scripted, path, env)


def runner_from_checkpoint(path: Path, env):
    """A ``TacLocoRunner`` for ``env`` holding the actor (with its observation normalisation) of a training
    checkpoint; the critic and optimizer are not needed to act or to export."""
    from tac_loco.rl.config import tac_loco_train_cfg
    from tac_loco.rl.runner import TacLocoRunner

    checkpoint = torch.load(path, map_location=env.device, weights_only=False)
    if not isinstance(checkpoint, dict) or "actor_state_dict" not in checkpoint:
        raise ValueError(f"{str(path)!r} is neither a TorchScript policy nor an rsl_rl training checkpoint")
    train_cfg = tac_loco_train_cfg(tactile="tactile" in env.get_observations().keys(), gripper=env.num_actions == 19)
    runner = TacLocoRunner(env, train_cfg, log_dir=None, device=env.device, run_config={})
    runner.load(str(path), load_cfg={"actor": True}, map_location=env.device)
    return runner


def checkpoint_task_id(path: Path) -> str:
    """The gymnasium id of the task a training checkpoint was trained on (from its saved run config)."""
    checkpoint = torch.load(path, map_location="cpu", weights_only=False)
    task = ((checkpoint.get("infos") or {}).get("config") or {}).get("task") if isinstance(checkpoint, dict) else None
    if not task or "id" not in task:
        raise ValueError(f"{str(path)!r} holds no run config with a task id (was it written by train.py?)")
    return task["id"]


def _from_training_checkpoint(path: Path, env) -> Policy:
    policy = runner_from_checkpoint(path, env).get_inference_policy(device=env.device)
    return lambda obs: policy(obs)


def _from_exported(scripted: torch.jit.ScriptModule, path: Path, env) -> Policy:
    spec_path = path.with_name("policy.json")
    if not spec_path.is_file():
        raise FileNotFoundError(
            f"{str(path)!r} is a TorchScript policy but {str(spec_path)!r} (its input spec) is missing"
        )
    segments = json.loads(spec_path.read_text())["input"]["segments"]
    groups = [group for segment in segments for group in segment["groups"]]

    def policy(obs: TensorDict) -> torch.Tensor:
        return scripted(torch.cat([obs[group].flatten(1) for group in groups], dim=1))

    return policy
