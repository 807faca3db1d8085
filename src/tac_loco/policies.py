"""The action sources of play.py and evaluate.py: a built-in policy name or a checkpoint file.

Both entry points name their key (``play.policy``, ``eval.policy``) in every error, and check the name before the
(slow) env build; loading a checkpoint needs the env, so its errors come after the build but still name the key.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

import torch

from tac_loco.run_checks import RunConfigError

if TYPE_CHECKING:
    from tensordict import TensorDict

    from tac_loco.envs import ManagerBasedRlEnv

BUILTIN_POLICIES = ("zero", "random")
"""``zero``: default-pose targets; ``random``: uniform actions in [-1, 1] from torch's global generator."""
Policy = Callable[["TensorDict"], torch.Tensor]


class PolicyError(RunConfigError):
    """A policy key that names nothing usable, or a checkpoint that does not load; the message names the key."""


def check_policy(key: str, name: object) -> str:
    """``name`` as a string when it is a built-in policy or an existing file, else ``PolicyError`` naming ``key``."""
    if name is None or str(name) == "":
        raise PolicyError(f"{key} is not set; give one of {list(BUILTIN_POLICIES)} or a checkpoint path")
    name = str(name)
    if name not in BUILTIN_POLICIES and not Path(name).is_file():
        raise PolicyError(
            f"{key}={name!r} is neither a built-in policy {list(BUILTIN_POLICIES)} nor an existing checkpoint file"
        )
    return name


def make_policy(key: str, name: str, env: ManagerBasedRlEnv, latent: str = "history") -> Policy:
    """The ``obs -> actions`` callable of ``name`` (checked by ``check_policy``) for ``env``; a checkpoint's actor
    takes its environment latent from ``latent`` (``tac_loco.rl.checkpoint.LATENTS``); loading leaves the env's
    random draws as they were (``load_inference_policy``)."""
    shape = (env.num_envs, env.num_actions)
    if name == "zero":
        return lambda obs: torch.zeros(shape, device=env.device)
    if name == "random":
        return lambda obs: torch.rand(shape, device=env.device) * 2.0 - 1.0
    from tac_loco.rl.checkpoint import load_inference_policy

    try:
        return load_inference_policy(Path(name), env, latent)
    except Exception as error:  # any failure to read the file: say which key named it, keep the cause chained
        raise PolicyError(f"{key}={name!r} could not be loaded as a policy for this task: {error}") from error
