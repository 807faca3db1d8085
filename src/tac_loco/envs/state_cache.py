"""Memoising a derived quantity of the simulation state in ``env.state_cache`` for the rest of that state."""

from __future__ import annotations

import functools
from collections.abc import Callable
from typing import TYPE_CHECKING

import torch

if TYPE_CHECKING:
    from tac_loco.envs.manager_based_rl_env import ManagerBasedRlEnv


def state_cached(func: Callable[[ManagerBasedRlEnv], torch.Tensor]) -> Callable[[ManagerBasedRlEnv], torch.Tensor]:
    """``func(env)`` computed once per simulation state, for a quantity that several terms of a step read.

    Each torch op of an env step is one kernel on the GPU, and at 4096 envs the number of those small kernels, not
    the arithmetic in them, sets the managers' cost; a value read by five terms is computed once instead of five
    times. The value stays in
    ``env.state_cache`` (under the function's qualified name) until the env empties it: after a physics step, a
    reset, an interval event. Callers must not modify the returned tensor in place.
    """
    key = f"{func.__module__}.{func.__qualname__}"

    @functools.wraps(func)
    def cached(env: ManagerBasedRlEnv) -> torch.Tensor:
        value = env.state_cache.get(key)
        if value is None:
            value = env.state_cache[key] = func(env)
        return value

    return cached
