"""Reward groups: weight * value * dt, per-group rewards, episodic sums at (partial) resets, non-finite masking."""

from __future__ import annotations

import pytest
import torch
from fakes import FakeSimulation, constant, small_env_cfg, stop_env_at, zero_actions

from tac_loco.envs import ManagerBasedRlEnv, mdp
from tac_loco.managers import RewardGroupCfg, RewardTermCfg, TerminationTermCfg

REWARDS = {
    "loco": RewardGroupCfg(
        terms={
            "a": RewardTermCfg(func=constant, weight=3.0, params={"value": 2.0}),
            "b": RewardTermCfg(func=constant, weight=-1.0, params={"value": 0.5}),
        }
    ),
    "manip": RewardGroupCfg(terms={"c": RewardTermCfg(func=constant, weight=10.0)}),
}


def build(num_envs: int = 3, **overrides) -> ManagerBasedRlEnv:
    return ManagerBasedRlEnv(small_env_cfg(rewards=REWARDS, **overrides), sim=FakeSimulation(num_envs))


def test_weights_times_dt_per_group_and_total():
    env = build()
    _, reward, _, extras = env.step(zero_actions(env))
    dt = env.step_dt
    assert dt == pytest.approx(0.02)
    groups = extras["reward_groups"]
    assert groups.shape == (3, 2)
    assert torch.allclose(groups[:, 0], torch.full((3,), (3.0 * 2.0 - 0.5) * dt))
    assert torch.allclose(groups[:, 1], torch.full((3,), 10.0 * dt))
    assert torch.allclose(reward, groups.sum(dim=1))
    assert env.reward_manager.group_names == ["loco", "manip"]


def test_episodic_sums_logged_at_time_out():
    env = build()
    for _ in range(env.max_episode_length - 1):
        _, _, dones, extras = env.step(zero_actions(env))
        assert not dones.any() and set(extras["log"]) == set(extras["log_counts"])
        assert all(extras["log_counts"][key] == 0 and extras["log"][key] == 0.0 for key in extras["log"])
    _, _, dones, extras = env.step(zero_actions(env))
    assert dones.all()
    log = extras["log"]
    steps = env.max_episode_length
    assert log["Episode_Reward/loco/a"].item() == pytest.approx(steps * 6.0 * env.step_dt)
    assert log["Episode_Reward/loco/b"].item() == pytest.approx(steps * -0.5 * env.step_dt)
    assert log["Episode_Reward/manip/c"].item() == pytest.approx(steps * 10.0 * env.step_dt)
    assert torch.all(env.reward_manager.episode_sums == 0.0)


def test_partial_reset_only_clears_reset_envs():
    stop = {"stop": TerminationTermCfg(func=stop_env_at, params={"env_id": 2, "step": 2})}
    env = build(terminations=stop, episode_length_s=10.0)
    env.step(zero_actions(env))
    _, _, dones, extras = env.step(zero_actions(env))
    assert dones.tolist() == [False, False, True]
    assert extras["log"]["Episode_Reward/manip/c"].item() == pytest.approx(2 * 10.0 * env.step_dt)
    sums = env.reward_manager.episode_sums[:, 2]
    assert sums.tolist() == pytest.approx([2 * 10.0 * env.step_dt, 2 * 10.0 * env.step_dt, 0.0])


def test_nonfinite_envs_get_zero_reward_and_are_reset():
    env = ManagerBasedRlEnv(small_env_cfg(episode_length_s=10.0), sim=FakeSimulation(3))
    env.sim.poison(torch.tensor([1]))
    obs, reward, dones, extras = env.step(zero_actions(env))
    assert dones.tolist() == [False, True, False]
    assert torch.isfinite(reward).all() and reward[1] == 0.0
    assert env.termination_manager.term_dones[:, -2].tolist() == [False, True, False]  # the nonfinite column
    assert extras["log"]["Episode_Termination/nonfinite"].item() == 1.0
    assert extras["log_counts"]["Episode_Termination/nonfinite"].item() == 1
    assert not extras["time_outs"].any()
    assert torch.isfinite(obs["policy"]).all()
    assert torch.isfinite(env.reward_manager.episode_sums).all()


def test_is_alive_reads_this_steps_failures():
    rewards = {"loco": RewardGroupCfg(terms={"alive": RewardTermCfg(func=mdp.is_alive, weight=1.0)})}
    stop = {"stop": TerminationTermCfg(func=stop_env_at, params={"env_id": 0, "step": 1})}
    env = ManagerBasedRlEnv(small_env_cfg(rewards=rewards, terminations=stop), sim=FakeSimulation(2))
    _, reward, _, _ = env.step(zero_actions(env))
    assert reward.tolist() == pytest.approx([0.0, env.step_dt])
