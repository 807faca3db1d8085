"""Terminations: time-outs versus failures, episode length in seconds, counts in the log."""

from __future__ import annotations

import pytest
import torch
from fakes import FakeSimulation, make_fake_env, small_env_cfg, zero_actions

from tac_loco.envs import ManagerBasedRlEnv, mdp
from tac_loco.managers import TermCfgError, TermError, TerminationTermCfg


def test_episode_length_in_seconds():
    env = ManagerBasedRlEnv(small_env_cfg(episode_length_s=1.0), sim=FakeSimulation(2))
    assert env.max_episode_length == 50
    assert env.max_episode_length_s == 1.0


def test_time_out_is_not_a_failure():
    env = make_fake_env(2)
    for _ in range(env.max_episode_length):
        _, _, dones, extras = env.step(zero_actions(env))
    assert dones.all() and extras["time_outs"].all()
    assert not env.termination_manager.terminated.any()
    log = extras["log"]
    assert log["Episode_Termination/time_out"].item() == 1.0  # the fraction of the reset envs
    assert log["Episode_Termination/base_too_low"].item() == 0.0
    assert log["Episode_Termination/nonfinite"].item() == 0.0
    assert log["Episode_Termination/nonfinite_action"].item() == 0.0
    assert extras["log_counts"]["Episode_Termination/time_out"].item() == 2
    assert env.episode_length_buf.tolist() == [0, 0]


def test_failure_wins_over_a_simultaneous_time_out():
    env = make_fake_env(2)
    crouch = zero_actions(env)
    crouch[0, :12] = -4.0  # the fake sim lowers the base when leg targets go below the default pose
    for _ in range(env.max_episode_length - 1):
        env.step(zero_actions(env))
    _, _, dones, extras = env.step(crouch)
    assert dones.tolist() == [True, True]
    assert extras["time_outs"].tolist() == [False, True]
    assert env.termination_manager.terminated.tolist() == [True, False]
    assert extras["log"]["Episode_Termination/base_too_low"].item() == 0.5


def test_failure_resets_episode_length_of_that_env_only():
    env = make_fake_env(2)
    env.step(zero_actions(env))
    crouch = zero_actions(env)
    crouch[1, :12] = -4.0
    _, _, dones, _ = env.step(crouch)
    assert dones.tolist() == [False, True]
    assert env.episode_length_buf.tolist() == [2, 0]


def test_term_must_return_bool_of_num_envs():
    terms = {"soft": TerminationTermCfg(func=lambda env: torch.zeros(env.num_envs))}
    env = ManagerBasedRlEnv(small_env_cfg(terminations=terms), sim=FakeSimulation(2))
    with pytest.raises(TermError, match="termination term 'soft' must return a bool tensor of shape"):
        env.step(zero_actions(env))


@pytest.mark.parametrize("name", ["nonfinite", "nonfinite_action"])
def test_nonfinite_is_a_reserved_name(name):
    terms = {name: TerminationTermCfg(func=mdp.time_out, time_out=True)}
    with pytest.raises(TermCfgError, match="reserved"):
        ManagerBasedRlEnv(small_env_cfg(terminations=terms), sim=FakeSimulation(2))
