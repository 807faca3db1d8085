"""The manager-based RL env: an rsl_rl ``VecEnv`` with gymnasium spaces, stepping the simulation in batch."""

from __future__ import annotations

import math
from typing import Any, ClassVar

import gymnasium
import numpy as np
import torch
from rsl_rl.env import VecEnv
from tensordict import TensorDict

from tac_loco.envs.compiled_managers import compile_managers
from tac_loco.envs.manager_based_rl_env_cfg import ManagerBasedRlEnvCfg
from tac_loco.managers import (
    ActionManager,
    CommandManager,
    CurriculumManager,
    EventManager,
    ObservationManager,
    RewardManager,
    TermCfgError,
    TerminationManager,
)
from tac_loco.utils.cuda_graph import CapturedGraph
from tac_loco.utils.masked import as_env_mask


class ManagerBasedRlEnv(VecEnv, gymnasium.Env):
    """``num_envs`` copies of a task, stepped together on the simulation's device.

    ``step`` follows rsl_rl (``obs, reward, dones, extras``), not gymnasium's five-tuple: rsl_rl is the trainer and
    resets done envs itself, inside the step. One step is:

    1. actions: the action manager writes joint targets into the simulation (an env's NaN/inf action becomes
       zeros and fails the env as ``nonfinite_action``);
    2. ``sim.step()``: ``decimation`` physics substeps in one captured graph (the PD targets hold throughout);
    3. terminations, then rewards, on the post-step state;
    4. reset of the done envs (curriculum, reset events, one simulation reset, manager buffers), driven by the
       dones mask on the device: no host check decides whether any env is done (see ``host_checks``);
    5. commands (timers and resampling), then interval events;
    6. observations, cached for ``get_observations``.

    The managers' graph (``graph_managers``, CUDA only): steps 3-6 launch several hundred small torch kernels, which
    the host issues one by one. With it they are captured once as a CUDA graph after ``managers_graph_warmup_steps``
    eager steps (one, which loads every kernel; more with compiled managers) and replayed from then on, while step 2
    keeps the simulation's own Warp graph; a whole-step capture instead records the physics' kernels into the torch
    graph as well. A reset outside ``step`` (``reset``, ``_reset_idx``) runs eagerly and drops the graph, so the next
    step captures it again.
    """

    metadata: ClassVar[dict[str, Any]] = {"render_modes": []}  # type: ignore[misc]  # gymnasium.Env's is not a ClassVar

    def __init__(self, cfg: ManagerBasedRlEnvCfg, sim: Any = None) -> None:
        """Check the whole config, build the simulation from ``cfg.scene`` unless one is given, then the managers.

        Config mistakes raise ``TermCfgError`` before the simulation is built.
        """
        self.validate_cfg(cfg)
        self.cfg = cfg
        if cfg.seed is not None:
            torch.manual_seed(cfg.seed)
        if sim is None:
            from tac_loco.sim import Simulation  # the heavy Newton import stays out of config-only use and tests

            sim = Simulation(cfg.scene)
        self.sim = sim
        self.num_envs: int = sim.num_envs
        self.device: str = sim.device
        self.physics_dt: float = sim.physics_dt
        self.step_dt: float = sim.control_dt
        self.max_episode_length_s = cfg.episode_length_s
        self.max_episode_length = math.ceil(cfg.episode_length_s / self.step_dt - 1e-6)
        self.episode_length_buf = torch.zeros(self.num_envs, dtype=torch.long, device=self.device)
        self.common_step_counter = 0
        self.step_count = torch.zeros((), dtype=torch.long, device=self.device)
        """``common_step_counter`` on the device, advanced in place: what the command and event timers compare with,
        so a step captured as a CUDA graph counts on in every replay (a Python number would stay as captured)."""
        self.host_checks: bool = torch.device(self.device).type == "cpu"
        """Whether the host may read device values to skip idle work (no env done, no timer due). True on the CPU,
        where such a read is free; False on CUDA, where it would stall the GPU queue: every step then runs the
        masked reset path for all envs. Tests set it False on the CPU to run the CUDA path."""
        self.graph_managers: bool = cfg.graph_managers
        """Whether ``step`` replays its post-physics part as a CUDA graph (``cfg.graph_managers``; see the class
        docstring). Like ``host_checks`` a device policy, not state: snapshots leave it out."""
        self._managers_graph: CapturedGraph | None = None
        self.managers_graph_warmup_steps: int = 1
        """Eager steps of the managers before their graph is first captured: the first loads every kernel;
        ``compile_managers`` raises it to its ``COMPILED_WARMUP_STEPS``, since compiled managers may still compile in
        their first steps and a compile cannot run inside a capture."""
        self._eager_managers_steps = 0
        self.extras: dict[str, Any] = {"log": {}, "log_counts": {}}
        self.state_cache: dict[str, Any] = {}
        """Quantities derived from the simulation state that several terms read (e.g. base-frame velocities),
        memoised by the terms; emptied whenever the state changes (step, reset, interval events). Terms must not
        modify what they find there in place."""
        self._all_envs = torch.ones(self.num_envs, dtype=torch.bool, device=self.device)
        self._no_count = torch.zeros((), dtype=torch.long, device=self.device)
        self._no_mean = torch.zeros((), device=self.device)
        self._episode_keys: tuple[str, ...] = ()
        """The episode-based log keys (those of the manager reset hooks), known after the first reset."""
        self._curriculum_log: dict[str, Any] = {}

        # Built in dependency order: observation terms read actions and commands, the alive reward reads terminations.
        self.command_manager = CommandManager(cfg.commands, self)
        self.action_manager = ActionManager(cfg.actions, self)
        self.termination_manager = TerminationManager(cfg.terminations, self)
        self.reward_manager = RewardManager(cfg.rewards, self)
        self.event_manager = EventManager(cfg.events, self)
        self.curriculum_manager = CurriculumManager(cfg.curriculum, self)
        self.observation_manager = ObservationManager(cfg.observations, self)
        self.num_actions = self.action_manager.action_dim
        self._reset_order = (
            self.event_manager,
            self.reward_manager,
            self.termination_manager,
            self.command_manager,
            self.action_manager,
            self.observation_manager,
        )
        """Managers whose reset hooks run after the simulation reset, in this order (episode statistics are read
        before the state they depend on is reset: terminations read the commands' progress)."""

        self.single_observation_space = self.observation_manager.single_observation_space
        self.observation_space = gymnasium.vector.utils.batch_space(self.single_observation_space, self.num_envs)
        self.single_action_space = self.action_manager.single_action_space
        self.action_space = gymnasium.vector.utils.batch_space(self.single_action_space, self.num_envs)

        if cfg.compile_managers:
            compile_managers(self)
        self.event_manager.apply_startup()
        self.obs_buf: TensorDict
        self.reset()

    @staticmethod
    def validate_cfg(cfg: ManagerBasedRlEnvCfg) -> None:
        """The checks that need no simulation: every term resolves and its params fit, groups are non-empty."""
        if not cfg.episode_length_s > 0.0:
            raise TermCfgError(f"episode_length_s must be positive, got {cfg.episode_length_s}")
        device = getattr(cfg.scene, "device", "cpu")
        if cfg.graph_managers and torch.device(device).type != "cuda":
            raise TermCfgError(
                "graph_managers=true replays the managers as a CUDA graph and needs a CUDA device "
                f"(sim.device=cuda:N), got device {device!r}; allowed on this device: graph_managers=false"
            )
        ActionManager.resolve(cfg.actions)
        ObservationManager.resolve(cfg.observations)
        RewardManager.resolve(cfg.rewards)
        TerminationManager.resolve(cfg.terminations)
        CommandManager.resolve(cfg.commands)
        EventManager.resolve(cfg.events)
        CurriculumManager.resolve(cfg.curriculum)

    def get_observations(self) -> TensorDict:
        return self.obs_buf

    def graph_state_roots(self) -> dict[str, Any]:
        """The objects whose tensors a captured CUDA graph of ``step`` carries from one replay to the next
        (``tac_loco.utils.cuda_graph.CapturedGraph``): the env with its managers, the simulation and its sensors."""
        return {"env": self, "sim": self.sim, "sensors": self.sim.sensors}

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[TensorDict, dict[str, Any]]:
        """Reset every env (gymnasium signature); rsl_rl never needs it since ``step`` resets done envs."""
        if seed is not None:
            torch.manual_seed(seed)
        self._managers_graph = None  # an eager reset may rebind the state the graph replays
        log, counts = self._reset(self._all_envs)
        self.extras = {"log": log, "log_counts": counts}
        self.obs_buf = self.observation_manager.compute()
        return self.obs_buf, self.extras

    def step(  # type: ignore[override]  # rsl_rl's four-tuple, not gymnasium's five (see the class docstring)
        self, action: torch.Tensor | np.ndarray
    ) -> tuple[TensorDict, torch.Tensor, torch.Tensor, dict[str, Any]]:
        """One control step for all envs; ``action`` (num_envs, num_actions), a tensor or a numpy array (e.g.
        ``env.action_space.sample()``), moved to the env's device as float32.

        Returns:
            The observation groups, the reward (num_envs,), the dones (num_envs,) bool and the extras:
            ``time_outs`` (num_envs,) bool, ``reward_groups`` (num_envs, num_reward_groups), ``log`` (every key at
            every step, 0-dim tensors: episode-based entries are means over the envs reset in this step, 0 when
            none) and ``log_counts`` (per episode-based key, the 0-dim count of envs it averages).
        """
        self.action_manager.process(self._as_action(action))
        self.sim.step()
        self.common_step_counter += 1
        if not self.graph_managers:
            return self._after_physics()
        return self._replay_after_physics()

    def _replay_after_physics(self) -> tuple[TensorDict, torch.Tensor, torch.Tensor, dict[str, Any]]:
        """``_after_physics`` through the managers' graph: eager at the first step, captured at the second, replayed
        after. The outputs are the graph's tensors, overwritten by the next replay; the extras dicts are fresh copies,
        so a caller that edits them does not edit the next step's."""
        if torch.cuda.is_available() and torch.cuda.is_current_stream_capturing():
            raise RuntimeError(
                "env.graph_managers=true replays the managers as their own CUDA graph, which cannot run inside "
                "another capture (train.cuda_graph=true captures the whole rollout, managers included): set one of "
                "the two false"
            )
        if self._managers_graph is None:
            outputs = self._after_physics()
            self._eager_managers_steps += 1
            if self._eager_managers_steps >= self.managers_graph_warmup_steps:
                self._managers_graph = CapturedGraph(self._after_physics, self.device, self.graph_state_roots)
            return outputs
        obs, reward, dones, extras = self._managers_graph()
        self.state_cache.clear()  # entries memoised while capturing; a replay ran no Python to refresh them
        extras = {**extras, "log": dict(extras["log"]), "log_counts": dict(extras["log_counts"])}
        return obs, reward, dones, extras

    def _after_physics(self) -> tuple[TensorDict, torch.Tensor, torch.Tensor, dict[str, Any]]:
        """Steps 3-6 of the class docstring on the state ``sim.step()`` left; ``step``'s return value. With the
        managers' graph it ends by telling the solver of the model changes the interval events recorded (a reset's
        are told inside ``reset_masked``), which the next ``sim.step()`` does otherwise: the notification is then
        replayed with the events, not left to a host flag that a replay never sets."""
        self.state_cache.clear()
        self.episode_length_buf += 1
        self.step_count += 1

        nonfinite = self.sim.nonfinite_envs()
        nonfinite_action = self.action_manager.nonfinite
        self.reset_buf = self.termination_manager.compute(nonfinite, nonfinite_action)
        self.reward_buf = self.reward_manager.compute(valid=~(nonfinite | nonfinite_action))

        if self.host_checks and not self.reset_buf.any():
            log, counts = self._idle_log()
        else:
            log, counts = self._reset(self.reset_buf, resample_commands=False)
        self.command_manager.compute(self.reset_buf)  # the new episodes' commands, with the timers' resample
        if self.event_manager.apply_interval():
            self.state_cache.clear()
        self.obs_buf = self.observation_manager.compute()

        self.extras = {
            "log": log,
            "log_counts": counts,
            "time_outs": self.termination_manager.time_outs,
            "reward_groups": self.reward_manager.group_reward,
        }
        if self.graph_managers:
            self.sim.apply_model_changes()
        return self.obs_buf, self.reward_buf, self.reset_buf, self.extras

    def _reset_idx(self, env_ids: torch.Tensor) -> None:
        """Start new episodes in ``env_ids`` (an index tensor); their episode logs go to ``extras``."""
        self._managers_graph = None  # an eager reset may rebind the state the graph replays
        log, counts = self._reset(as_env_mask(env_ids, self.num_envs, self.device))
        self.extras.setdefault("log", {}).update(log)
        self.extras.setdefault("log_counts", {}).update(counts)

    def _reset(
        self, env_mask: torch.Tensor, resample_commands: bool = True
    ) -> tuple[dict[str, Any], dict[str, torch.Tensor]]:
        """Start new episodes in the envs of ``env_mask`` (num_envs,) bool, reading nothing back to the host.

        Every manager hook acts on all envs and keeps its result where the mask is set, so an all-False mask
        changes no state. Returns the log (the curriculum's per-step states and the managers' episode means) and
        the counts of the episode-based entries. The new episodes' commands are drawn after every reset hook (none
        reads a command), or, with ``resample_commands`` False, by the step's ``command_manager.compute(env_mask)``.
        """
        count = env_mask.sum()
        log = dict(self.curriculum_manager.compute(env_mask))
        self._curriculum_log = dict(log)
        self.sim.reset_masked(env_mask, **self.event_manager.apply_reset(env_mask))
        self.state_cache.clear()  # the managers' resets below read the new state (the EE command starts from it)
        episode: dict[str, torch.Tensor] = {}
        for manager in self._reset_order:
            episode.update(manager.reset(env_mask))
        if resample_commands:
            self.command_manager.resample(env_mask)
        self.episode_length_buf.masked_fill_(env_mask, 0)
        self.state_cache.clear()
        self._episode_keys = tuple(episode)
        log.update(episode)
        return log, dict.fromkeys(episode, count)

    def _idle_log(self) -> tuple[dict[str, Any], dict[str, torch.Tensor]]:
        """The log of a step without resets (host-checked path): every episode-based key at 0 with count 0, the
        curriculum states of the last reset. The shared zero tensors are read-only."""
        log = {**self._curriculum_log, **dict.fromkeys(self._episode_keys, self._no_mean)}
        return log, dict.fromkeys(self._episode_keys, self._no_count)

    def _as_action(self, action: torch.Tensor | np.ndarray) -> torch.Tensor:
        """A float32 tensor on the env's device; the action manager checks its shape."""
        if isinstance(action, np.ndarray):
            action = torch.from_numpy(action)
        elif not isinstance(action, torch.Tensor):
            raise TypeError(f"action must be a torch.Tensor or a numpy array, got {type(action).__name__}")
        return action.to(device=self.device, dtype=torch.float32)
