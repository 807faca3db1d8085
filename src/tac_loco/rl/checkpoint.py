"""Policies from files, for play.py and evaluation: a training checkpoint (``model_<it>.pt``) or an exported
TorchScript policy (``policy.pt`` with its ``policy.json`` beside it); and the one safe loader of checkpoints.

Checkpoints are read with ``torch.load(weights_only=True)``: unpickling runs no code, only tensors, containers,
numbers, strings and the allow-listed types below can be built. Those are what a tac-loco checkpoint holds besides
tensors: the numpy arrays of the env state's Warp arrays (``tac_loco.envs.snapshot.capture``) and their dtypes.
"""

from __future__ import annotations

import json
import os
import pickle
import sys
import warnings
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import torch
from numpy._core.multiarray import _reconstruct
from tensordict import TensorDict

Policy = Callable[[TensorDict], torch.Tensor]

WARP_ARRAY_DTYPES = (
    "bool",
    "int8",
    "int16",
    "int32",
    "int64",
    "uint8",
    "uint16",
    "uint32",
    "uint64",
    "float16",
    "float32",
    "float64",
)
CHECKPOINT_SAFE_GLOBALS: list[Any] = [
    _reconstruct,
    np.ndarray,
    np.dtype,
    *(type(np.dtype(kind)) for kind in WARP_ARRAY_DTYPES),
]
"""The non-tensor types of a checkpoint: numpy arrays (env state's Warp arrays), with the dtypes Warp arrays use."""
CHECKPOINT_KEYS = ("actor_state_dict", "iter", "infos")
MAX_REPORTED_DIFFERENCES = 8
"""Env-setting differences named when a checkpoint's policy acts in an env unlike its training env."""


def load_checkpoint(path: str | os.PathLike[str], key: str = "checkpoint", map_location: Any = "cpu") -> dict:
    """The dict of an rsl_rl / tac-loco training checkpoint, loaded without running pickled code.

    ``key`` is the config key or argument the path came from (``train.resume``), named in the errors: a file that
    is no checkpoint (random bytes, text, an exported TorchScript policy) or one holding other types.
    """
    where = f"{key}={str(path)!r}"
    if not Path(path).is_file():
        raise FileNotFoundError(f"{where} does not exist")
    try:
        with torch.serialization.safe_globals(CHECKPOINT_SAFE_GLOBALS), warnings.catch_warnings():
            warnings.filterwarnings("ignore", message=".*looks like a TorchScript archive")  # reported below
            loaded = torch.load(path, map_location=map_location, weights_only=True)
    except RuntimeError as error:
        if "TorchScript" in str(error):
            message = f"{where} is an exported TorchScript policy, not a training checkpoint (model_<it>.pt)"
            raise ValueError(message) from None
        raise ValueError(f"{where} is not a training checkpoint: torch.load failed ({error})") from None
    except (pickle.UnpicklingError, EOFError, KeyError, ValueError, TypeError, AttributeError, IndexError) as error:
        text = str(error)
        if "WeightsUnpickler error:" in text:  # the type it refused, without torch's advice to load unsafely
            text = text.split("WeightsUnpickler error:", 1)[1].split(". ", 1)[0]
        detail = text.strip().splitlines()[0] if text.strip() else ""
        message = f"{where} is not a training checkpoint (safe torch.load: {type(error).__name__}: {detail})"
        raise ValueError(message) from None
    missing = [name for name in CHECKPOINT_KEYS if not isinstance(loaded, dict) or name not in loaded]
    if missing:
        raise ValueError(f"{where} is not an rsl_rl training checkpoint: it has no {missing}")
    return loaded


LATENTS = ("history", "privileged")
"""Where a TAC-LOCO actor's environment latent comes from when it acts: ``history``, the encoder of the last
observations that a deployed policy runs (an export holds only this path); ``privileged``, the encoder of the
privileged observations that the PPO phase of Regularized Online Adaptation acts with (a training checkpoint only).
Evaluating a checkpoint both ways separates what the history encoder's imitation costs from what the policy does."""


def load_inference_policy(path: Path, env, latent: str = "history") -> Policy:
    """A deterministic ``obs -> actions`` callable for ``env`` from ``path``, its environment latent from ``latent``
    (one of ``LATENTS``).

    Loading draws nothing from the global generators the env samples its episodes from (building a checkpoint's
    networks initialises their weights before the saved ones replace them), so under one seed every policy starts
    from the same draws and a checkpoint meets exactly the episodes of its export.
    """
    if latent not in LATENTS:
        raise ValueError(f"latent={latent!r} is not one of {list(LATENTS)}")
    path = Path(path)
    try:
        scripted = torch.jit.load(str(path), map_location=env.device)
    except RuntimeError:
        return _from_training_checkpoint(path, env, latent)
    if latent != "history":
        raise ValueError(
            f"the {latent} latent needs a training checkpoint (model_<it>.pt): an exported policy holds the history "
            "encoder only; allowed for an export: history"
        )
    return _from_exported(scripted, path, env)


def runner_from_checkpoint(path: Path, env):
    """A ``TacLocoRunner`` for ``env`` holding the actor (with its observation normalisation) of a training
    checkpoint, built from the learner config registered with the checkpoint's task (``rl_cfg``); the critic and
    optimizer are not needed to act or to export."""
    import tac_loco.tasks  # noqa: F401  (registers the task ids with their learner configs)
    from tac_loco.envs.registry import rl_cfg
    from tac_loco.rl.runner import TacLocoRunner

    checkpoint = load_checkpoint(path, "policy")
    train_cfg = rl_cfg(checkpoint_task_id_of(checkpoint, path))(env.cfg)
    train_cfg.update(saved_tree(checkpoint, "agent"))  # the learner the run trained, with its command-line overrides
    _report_env_differences(path, checkpoint, env)
    runner = TacLocoRunner(env, train_cfg, log_dir=None, device=env.device, run_config={})
    runner.load_checkpoint_dict(checkpoint, load_cfg={"actor": True})
    return runner


def saved_tree(checkpoint: dict, tree: str) -> dict[str, Any]:
    """A tree (``env``, ``agent``) of a loaded checkpoint's run config; empty in one written before it existed."""
    return dict(((checkpoint.get("infos") or {}).get("config") or {}).get(tree) or {})


def _report_env_differences(path: Path, checkpoint: dict, env) -> None:
    """Say on stderr where ``env`` differs from the env settings the checkpoint was trained with (an evaluation
    scenario, or an override): the policy then acts in another env than it learnt, which may be intended."""
    from tac_loco.env_tree import env_settings, env_tree, env_tree_differences

    trained = env_settings(saved_tree(checkpoint, "env"))
    _report_differences(path, env_tree_differences(trained, env_tree(env.cfg)) if trained else [])


def _report_differences(path: Path, differences: list[str]) -> None:
    """One line on stderr naming the first of ``differences`` (``env.<key>: trained <value>, here <value>``)."""
    if differences:
        shown = "; ".join(differences[:MAX_REPORTED_DIFFERENCES])
        more = len(differences) - MAX_REPORTED_DIFFERENCES
        print(
            f"policy: {str(path)!r} was trained with other env settings: {shown}"
            f"{f' (and {more} more)' if more > 0 else ''}; where that is not intended, pass env.<key>=<trained value>",
            file=sys.stderr,
            flush=True,
        )


def checkpoint_task_id_of(checkpoint: dict, path: str | os.PathLike[str]) -> str:
    """The task id in a loaded checkpoint's run config; ``path`` names it in the error."""
    task = ((checkpoint.get("infos") or {}).get("config") or {}).get("task")
    if not task or "id" not in task:
        raise ValueError(f"{str(path)!r} holds no run config with a task id (was it written by train.py?)")
    return task["id"]


def inference_actor(path: Path, env) -> Policy:
    """The actor of a training checkpoint for ``env``, in eval mode, acting through its history latent; building it
    draws nothing from the global generators (``torch.random.fork_rng`` around the weight initialisation)."""
    device = torch.device(env.device)
    with torch.random.fork_rng(devices=[device] if device.type == "cuda" else []):
        return runner_from_checkpoint(path, env).get_inference_policy(device=env.device)


def _from_training_checkpoint(path: Path, env, latent: str) -> Policy:
    policy = inference_actor(path, env)
    if latent == "privileged":
        if not hasattr(policy, "use_privileged_latent"):
            raise ValueError(
                f"the privileged latent needs an actor with a privileged encoder; {str(path)!r} holds a "
                f"{type(policy).__name__}; allowed for it: history"
            )
        policy.use_privileged_latent = True
    return lambda obs: policy(obs)


def _from_exported(scripted: torch.jit.ScriptModule, path: Path, env) -> Policy:
    spec_path = path.with_name("policy.json")
    if not spec_path.is_file():
        raise FileNotFoundError(
            f"{str(path)!r} is a TorchScript policy but {str(spec_path)!r} (its input spec) is missing"
        )
    spec = json.loads(spec_path.read_text())
    groups = [group for segment in spec["input"]["segments"] for group in segment["groups"]]
    if "physics" in spec:  # an export before 2026-12-22 does not record it
        from tac_loco.env_tree import physics_differences

        _report_differences(path, physics_differences(spec["physics"], env.cfg))

    def policy(obs: TensorDict) -> torch.Tensor:
        return scripted(torch.cat([obs[group].flatten(1) for group in groups], dim=1))

    return policy
