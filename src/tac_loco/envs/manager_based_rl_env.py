"""The manager-based RL env: an rsl_rl ``VecEnv`` with gymnasium spaces, stepping the simulation in batch."""

from __future__ import annotations

import math
from typing import Any

import gymnasium
import torch
from rsl_rl.env import VecEnv
from tensordict import TensorDict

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


class ManagerBasedRlEnv(VecEnv, gymnasium.Env):
    """``num_envs`` copies of a task, stepped together on the simulation's device.

    ``step`` follows rsl_rl (``obs, reward, dones, extras``), not gymnasium's five-tuple: rsl_rl is the trainer and
    resets done envs itself, inside the step. One step is:

    1. actions: the action manager writes joint targets into the simulation;
    2. ``sim.step()``: ``decimation`` physics substeps in one captured graph (the PD targets hold throughout);
    3. terminations, then rewards, on the post-step state;
    4. reset of the done envs (curriculum, reset events, one simulation reset, manager buffers);
    5. commands (timers and resampling), then interval events;
    6. observations, cached for ``get_observations``.
    """

    metadata = {"render_modes": []}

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
        self.extras: dict[str, Any] = {"log": {}}
        self.state_cache: dict[str, Any] = {}
        """Quantities derived from the simulation state that several terms read (e.g. base-frame velocities),
        memoised by the terms; emptied whenever the state changes (step, reset, interval events). Terms must not
        modify what they find there in place."""
        self._all_env_ids = torch.arange(self.num_envs, device=self.device)

        # Built in dependency order: observation terms read actions and commands, the alive reward reads terminations.
        self.command_manager = CommandManager(cfg.commands, self)
        self.action_manager = ActionManager(cfg.actions, self)
        self.termination_manager = TerminationManager(cfg.terminations, self)
        self.reward_manager = RewardManager(cfg.rewards, self)
        self.event_manager = EventManager(cfg.events, self)
        self.curriculum_manager = CurriculumManager(cfg.curriculum, self)
        self.observation_manager = ObservationManager(cfg.observations, self)
        self.num_actions = self.action_manager.action_dim

        self.single_observation_space = self.observation_manager.single_observation_space
        self.observation_space = gymnasium.vector.utils.batch_space(self.single_observation_space, self.num_envs)
        self.single_action_space = self.action_manager.single_action_space
        self.action_space = gymnasium.vector.utils.batch_space(self.single_action_space, self.num_envs)

        self.event_manager.apply_startup()
        self.obs_buf: TensorDict
        self.reset()

    @staticmethod
    def validate_cfg(cfg: ManagerBasedRlEnvCfg) -> None:
        """The checks that need no simulation: every term resolves and its params fit, groups are non-empty."""
        if not cfg.episode_length_s > 0.0:
            raise TermCfgError(f"episode_length_s must be positive, got {cfg.episode_length_s}")
        ActionManager.resolve(cfg.actions)
        ObservationManager.resolve(cfg.observations)
        RewardManager.resolve(cfg.rewards)
        TerminationManager.resolve(cfg.terminations)
        CommandManager.resolve(cfg.commands)
        EventManager.resolve(cfg.events)
        CurriculumManager.resolve(cfg.curriculum)

    def get_observations(self) -> TensorDict:
        return self.obs_buf

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[TensorDict, dict[str, Any]]:
        """Reset every env (gymnasium signature); rsl_rl never needs it since ``step`` resets done envs."""
        if seed is not None:
            torch.manual_seed(seed)
        self.extras = {"log": {}}
        self._reset_idx(self._all_env_ids)
        self.obs_buf = self.observation_manager.compute()
        return self.obs_buf, self.extras

    def step(self, action: torch.Tensor) -> tuple[TensorDict, torch.Tensor, torch.Tensor, dict[str, Any]]:
        """One control step for all envs.

        Returns:
            The observation groups, the reward (num_envs,), the dones (num_envs,) bool and the extras:
            ``time_outs`` (num_envs,) bool, ``reward_groups`` (num_envs, num_reward_groups) and ``log``, a dict of
            per-episode sums and counts of the envs reset in this step (tensors, averaged by rsl_rl's logger).
        """
        self.action_manager.process(action.to(self.device))
        self.sim.step()
        self.state_cache.clear()
        self.episode_length_buf += 1
        self.common_step_counter += 1

        nonfinite = self.sim.nonfinite_envs()
        self.reset_buf = self.termination_manager.compute(nonfinite)
        self.reward_buf = self.reward_manager.compute(valid=~nonfinite)

        self.extras = {"log": {}}
        reset_ids = self.reset_buf.nonzero().squeeze(-1)
        if reset_ids.numel() > 0:
            self._reset_idx(reset_ids)
        self.command_manager.compute()
        if self.event_manager.apply_interval():
            self.state_cache.clear()
        self.obs_buf = self.observation_manager.compute()

        self.extras["time_outs"] = self.termination_manager.time_outs
        self.extras["reward_groups"] = self.reward_manager.group_reward
        return self.obs_buf, self.reward_buf, self.reset_buf, self.extras

    def _reset_idx(self, env_ids: torch.Tensor) -> None:
        """Start new episodes in ``env_ids``; the managers' episode logs go to ``extras["log"]`` first."""
        log = self.extras["log"]
        log.update(self.curriculum_manager.compute(env_ids))
        self.sim.reset_envs(env_ids, **self.event_manager.apply_reset(env_ids))
        log.update(self.event_manager.reset(env_ids))
        log.update(self.reward_manager.reset(env_ids))
        log.update(self.termination_manager.reset(env_ids))
        log.update(self.command_manager.reset(env_ids))
        log.update(self.action_manager.reset(env_ids))
        log.update(self.observation_manager.reset(env_ids))
        self.episode_length_buf.index_fill_(0, env_ids, 0)
        self.state_cache.clear()
