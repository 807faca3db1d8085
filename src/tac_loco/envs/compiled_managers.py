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
COMPILED_WARMUP_STEPS = 3
"""Env steps after which the compiled managers compile no more graphs (``tests/test_compiled_managers.py``): the
first steps fill lazily built lookups, which may recompile once. The managers' CUDA graph captures only after them."""
ENTERED_WITH_EMPTY_CACHE = ("observation_manager",)
"""Those whose entry state of ``env.state_cache`` varies from step to step (``_from_empty_state_cache``). The
terminations always follow the physics step's emptying of it and the rewards the terminations, so each of them
meets the same cache keys at every step and keeps reusing what the one before cached."""


def compile_managers(env: ManagerBasedRlEnv) -> None:
    """Replace each manager's ``compute`` of ``COMPILED_MANAGERS`` by its compiled version, in place.

    Compilation happens on the first call (seconds per manager; a later process reuses Inductor's on-disk cache).
    Shapes are static (``dynamic=False``): the env count never changes. A term that breaks the graph still runs,
    eagerly, between the compiled pieces.
    """
    torch._inductor.config.fallback_random = True
    for name in COMPILED_MANAGERS:
        manager = getattr(env, name)
        compiled = torch.compile(manager.compute, dynamic=False)
        manager.compute = _from_empty_state_cache(env, compiled) if name in ENTERED_WITH_EMPTY_CACHE else compiled
    env.managers_graph_warmup_steps = max(env.managers_graph_warmup_steps, COMPILED_WARMUP_STEPS)


def _from_empty_state_cache(env: ManagerBasedRlEnv, compute: Callable[..., Any]) -> Callable[..., Any]:
    """``compute`` called with ``env.state_cache`` emptied first.

    Dynamo guards on which keys the cache holds when a compiled graph is entered. Before the observations that
    depends on what ran in the step (a reset or an interval event empties it; the host-checked CPU path skips idle
    resets and events not due), so each combination would compile a graph of its own. Entered with an empty cache,
    every call takes one graph; the few values the commands had cached are recomputed inside it, fused with the
    rest.
    """

    def from_empty_cache(*args: Any, **kwargs: Any) -> Any:
        env.state_cache.clear()
        return compute(*args, **kwargs)

    return from_empty_cache
