"""The env config: a scene for the simulation plus one config per manager."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from tac_loco.managers import (
    ActionTermCfg,
    CommandTermCfg,
    CurriculumTermCfg,
    EventTermCfg,
    ObservationGroupCfg,
    RewardGroupCfg,
    TerminationTermCfg,
)


@dataclass(kw_only=True)
class ManagerBasedRlEnvCfg:
    """A task, declared as data. Dict order is meaningful: actions are laid out, observation groups listed and
    reward groups stacked in ``extras["reward_groups"]`` in the order given here."""

    scene: Any
    """The scene config handed to ``tac_loco.sim.Simulation`` (``SceneCfg``: a robot entity, an optional object,
    sensors), from a robot module's factory; a dataclass with ``num_envs`` and ``device``."""
    episode_length_s: float
    actions: dict[str, ActionTermCfg]
    observations: dict[str, ObservationGroupCfg]
    rewards: dict[str, RewardGroupCfg]
    terminations: dict[str, TerminationTermCfg]
    commands: dict[str, CommandTermCfg] = field(default_factory=dict)
    events: dict[str, EventTermCfg] = field(default_factory=dict)
    curriculum: dict[str, CurriculumTermCfg] = field(default_factory=dict)
    seed: int | None = None
    """Seeds torch's global generator, which every term samples from."""
    compile_managers: bool = False
    """``torch.compile`` the termination, reward and observation managers (``tac_loco.envs.compiled_managers``):
    fewer, fused kernels per step; the same results to float rounding. Off by default: compiling costs seconds to
    minutes at the first step and needs a C++ compiler (CPU) or Triton (CUDA)."""
    graph_managers: bool = False
    """CUDA only: replay everything an env step does after the physics (terminations, rewards, resets, commands,
    events, observations) as one CUDA graph, captured at the second step, while the physics keeps its own Warp
    graph (``tac_loco.envs.ManagerBasedRlEnv``, "the managers' graph"). Ours, off by default until measured on a GPU;
    a whole-step capture (``train.cuda_graph``) already replays the managers, so the two exclude each other."""
