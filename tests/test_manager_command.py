"""Commands: resampling timers, resampling at reset, per-step update, metrics in the log."""

from __future__ import annotations

import pytest
import torch
from fakes import FakeSimulation, small_env_cfg, stop_env_at, zero_actions

from tac_loco.envs import ManagerBasedRlEnv, mdp
from tac_loco.managers import (
    CommandManager,
    CommandTerm,
    CommandTermCfg,
    ObservationGroupCfg,
    ObservationTermCfg,
    TermCfgError,
    TerminationTermCfg,
)
from tac_loco.utils.masked import masked_mean


class CountingCommand(CommandTerm):
    """command[:, 0] counts resamplings per env, command[:, 1] counts updates."""

    def __init__(self, cfg, env):
        super().__init__(cfg, env)
        self.command = torch.zeros(env.num_envs, 2)

    def resample(self, env_mask, increment: float = 1.0):
        self.command[:, 0] += increment * env_mask

    def update(self):
        self.command[:, 1] += 1.0

    def reset(self, env_mask):
        return {"updates": masked_mean(self.command[:, 1], env_mask)}


def build(commands, num_envs=3, **overrides) -> ManagerBasedRlEnv:
    return ManagerBasedRlEnv(small_env_cfg(commands=commands, **overrides), sim=FakeSimulation(num_envs))


@pytest.mark.parametrize("host_checks", [True, False], ids=["host_checked", "masked"])
def test_resampled_on_timer_and_at_reset(host_checks):
    stop = {"stop": TerminationTermCfg(func=stop_env_at, params={"env_id": 1, "step": 2})}
    env = build(
        {"count": CommandTermCfg(func=CountingCommand, resampling_time_range=(0.06, 0.06))},
        terminations=stop,
        episode_length_s=10.0,
    )
    env.host_checks = host_checks
    command = env.command_manager.get_command("count")
    assert command[:, 0].tolist() == [1.0, 1.0, 1.0]
    _, _, _, extras = env.step(zero_actions(env))
    _, _, _, extras = env.step(zero_actions(env))
    assert extras["log"]["Metrics/count/updates"].item() == 1.0
    assert command[:, 0].tolist() == [1.0, 2.0, 1.0]
    env.step(zero_actions(env))
    assert command[:, 0].tolist() == [2.0, 2.0, 2.0]
    assert command[:, 1].tolist() == [3.0, 3.0, 3.0]
    for _ in range(2):
        env.step(zero_actions(env))
    assert command[:, 0].tolist() == [2.0, 3.0, 2.0]  # env 1's timer restarted at its reset in step 2


def test_params_reach_resample_and_are_checked():
    env = build(
        {"count": CommandTermCfg(func=CountingCommand, resampling_time_range=(1.0, 1.0), params={"increment": 5.0})}
    )
    assert env.command_manager.get_command("count")[:, 0].tolist() == [5.0] * 3
    with pytest.raises(TermCfgError, match=r"command term 'count': unknown params key\(s\) \['incr'\]"):
        build({"count": CommandTermCfg(func=CountingCommand, resampling_time_range=(1.0, 1.0), params={"incr": 5.0})})


def test_command_func_must_be_a_command_term_and_range_valid():
    with pytest.raises(TermCfgError, match="func must be a subclass of CommandTerm"):
        build({"bad": CommandTermCfg(func=mdp.is_alive, resampling_time_range=(1.0, 1.0))})
    with pytest.raises(TermCfgError, match="resampling_time_range must satisfy 0 < low <= high"):
        build({"bad": CommandTermCfg(func=CountingCommand, resampling_time_range=(2.0, 1.0))})
    with pytest.raises(KeyError, match=r"unknown command 'nope'; allowed: \['count'\]"):
        build(
            {"count": CommandTermCfg(func=CountingCommand, resampling_time_range=(1.0, 1.0))}
        ).command_manager.get_command("nope")


def test_uniform_velocity_command_in_range_and_observed():
    commands = {
        "base_velocity": CommandTermCfg(
            func=mdp.UniformVelocityCommand,
            resampling_time_range=(0.02, 0.02),
            params={"lin_vel_x": (0.1, 0.8), "ang_vel_z": (-0.5, 0.5)},
        )
    }
    observations = {
        "policy": ObservationGroupCfg(
            terms={"cmd": ObservationTermCfg(func=mdp.generated_command, params={"command_name": "base_velocity"})}
        )
    }
    env = build(commands, num_envs=256, observations=observations)
    before = env.get_observations()["policy"].clone()
    obs, _, _, _ = env.step(zero_actions(env))
    assert not torch.equal(before, obs["policy"])
    assert obs["policy"][:, 0].min() >= 0.1 and obs["policy"][:, 0].max() <= 0.8
    assert obs["policy"][:, 1].min() >= -0.5 and obs["policy"][:, 1].max() <= 0.5
    for _ in range(env.max_episode_length - 1):
        _, _, _, extras = env.step(zero_actions(env))
    assert extras["log"]["Metrics/base_velocity/error_lin_vel_x"].item() == pytest.approx(0.45, abs=0.05)


@pytest.mark.parametrize("host_checks", [True, False], ids=["host_checked", "masked"])
def test_timers_count_on_the_device_and_the_masked_path_resamples_every_step(monkeypatch, host_checks):
    """The masked path launches the same work at every step (what a captured CUDA graph replays); the host-checked
    path resamples only when a timer ran out. Both follow ``env.step_count``."""
    env = build({"count": CommandTermCfg(func=CountingCommand, resampling_time_range=(0.1, 0.2))},
                episode_length_s=10.0)
    env.host_checks = host_checks
    manager = env.command_manager
    checks = []
    original = CommandManager._resample
    monkeypatch.setattr(CommandManager, "_resample", lambda *a: checks.append(1) or original(*a))
    for _ in range(20):
        env.step(zero_actions(env))
    assert int(env.step_count) == env.common_step_counter == 20
    assert (manager._due_step["count"] > env.step_count).all()  # every timer was restarted when it ran out
    command = manager.get_command("count")
    assert (command[:, 0] >= 1 + 20 // 10).all()  # resampled every 5-10 steps
    # The masked path draws once per step, the step's reset envs folded into the timers' mask (none end here).
    if host_checks:  # the first timer can be due at step 4 (0.1 s at dt 0.02, less one for float32 draws)
        assert 0 < sum(checks) <= 20 - 3
    else:
        assert sum(checks) == 20
