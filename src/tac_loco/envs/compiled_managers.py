"""``torch.compile`` for the managers whose step is pure torch: terminations, rewards and observations.

At 4096 envs the managers' cost on the GPU is set by the number of small kernels they launch (one per torch op,
docs/benchmarks.md), not by their arithmetic. These three managers dispatch most of the env step's ops and trace
into one graph each with no break (no Warp call, no host read), so TorchInductor can fuse each manager's terms into a
few kernels. The commands, events and resets stay eager: they call Warp kernels, which Dynamo cannot trace.

Random draws inside a compiled graph (observation noise) go through the eager generator
(``torch._inductor.config.fallback_random``), so a compiled env draws exactly the numbers an eager one does and the
env state, checkpoints and resume stay those of the eager env. Results match eager to float rounding (fusion may
reorder a reduction): ``tests/test_compiled_managers.py``.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import torch
import torch._inductor.config

if TYPE_CHECKING:
    from tac_loco.envs.manager_based_rl_env import ManagerBasedRlEnv

COMPILED_MANAGERS = ("termination_manager", "reward_manager", "observation_manager")
"""The env attributes whose ``compute`` is compiled, in step order."""


def compile_managers(env: ManagerBasedRlEnv) -> None:
    """Replace each manager's ``compute`` of ``COMPILED_MANAGERS`` by its compiled version, in place.

    Compilation happens on the first call (seconds per manager; a later process reuses Inductor's on-disk cache).
    Shapes are static (``dynamic=False``): the env count never changes. A term that breaks the graph still runs,
    eagerly, between the compiled pieces.
    """
    torch._inductor.config.fallback_random = True
    for name in COMPILED_MANAGERS:
        manager = getattr(env, name)
        manager.compute = _from_empty_state_cache(env, torch.compile(manager.compute, dynamic=False))


def _from_empty_state_cache(env: ManagerBasedRlEnv, compute: Callable[..., Any]) -> Callable[..., Any]:
    """``compute`` called with ``env.state_cache`` emptied first.

    Dynamo guards on which keys the cache holds when a compiled graph is entered, and that depends on what ran
    before in the step (a reset or an interval event empties it, the host-checked CPU path skips idle resets), so
    each combination would compile a graph of its own. Entered with an empty cache, every call takes one graph; the
    few values that an earlier manager had cached are recomputed inside it, fused with the rest.
    """

    def from_empty_cache(*args: Any, **kwargs: Any) -> Any:
        env.state_cache.clear()
        return compute(*args, **kwargs)

    return from_empty_cache
