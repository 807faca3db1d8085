"""Construction-time validation of term configs and run-time naming of failing terms."""

from __future__ import annotations

import sys

import pytest
import torch
from fakes import FakeSimulation, constant, make_fake_env, small_env_cfg

from tac_loco.envs import ManagerBasedRlEnv, mdp
from tac_loco.managers import (
    ActionTermCfg,
    EventTermCfg,
    ObservationGroupCfg,
    RewardGroupCfg,
    RewardTermCfg,
    TermCfgError,
    TermError,
)
from tac_loco.robots.go2_wx250s import ARM_JOINTS, LEG_JOINTS


def with_reward(term: RewardTermCfg, **overrides: object):
    return small_env_cfg(rewards={"loco": RewardGroupCfg(terms={"probe": term})}, **overrides)


def build(cfg) -> ManagerBasedRlEnv:
    return ManagerBasedRlEnv(cfg, sim=FakeSimulation(2))


def test_unknown_func_string_names_term_and_func():
    with pytest.raises(TermCfgError, match=r"reward term 'loco/probe'.*'tac_loco.envs.mdp:no_such_reward'"):
        build(with_reward(RewardTermCfg(func="tac_loco.envs.mdp:no_such_reward", weight=1.0)))


def test_func_string_resolves():
    env = build(with_reward(RewardTermCfg(func="tac_loco.envs.mdp:is_alive", weight=1.0)))
    assert env.reward_manager.term_names == ["loco/probe"]


def test_malformed_func_string_and_non_callable_are_rejected():
    with pytest.raises(TermCfgError, match="must look like 'package.module:attribute'"):
        build(with_reward(RewardTermCfg(func="is_alive", weight=1.0)))
    with pytest.raises(TermCfgError, match=r"reward term 'loco/probe': func 3 is not callable"):
        build(with_reward(RewardTermCfg(func=3, weight=1.0)))


def test_wrong_params_key_names_group_term_key_and_allowed():
    cfg = with_reward(RewardTermCfg(func=mdp.base_height_l2, weight=1.0, params={"target_heigth": 0.3}))
    with pytest.raises(TermCfgError) as error:
        build(cfg)
    message = str(error.value)
    assert "reward term 'loco/probe'" in message
    assert "'target_heigth'" in message
    assert "allowed: ['target_height']" in message


def test_missing_required_param_is_named():
    with pytest.raises(TermCfgError, match=r"missing \['target_height'\]"):
        build(with_reward(RewardTermCfg(func=mdp.base_height_l2, weight=1.0)))


def test_var_keyword_func_accepts_any_params():
    def loose(env, **params):
        return constant(env, params["value"])

    env = build(with_reward(RewardTermCfg(func=loose, weight=1.0, params={"value": 2.0})))
    _, reward, _, _ = env.step(torch.zeros(2, env.num_actions))
    assert torch.allclose(reward, torch.full((2,), 2.0 * env.step_dt))


def test_class_term_params_are_checked_against_call():
    class Scaled:
        def __init__(self, cfg, env):
            self.ones = torch.ones(env.num_envs)

        def __call__(self, env, factor: float):
            return self.ones * factor

    env = build(with_reward(RewardTermCfg(func=Scaled, weight=1.0, params={"factor": 3.0})))
    assert env.reward_manager.term_names == ["loco/probe"]
    with pytest.raises(TermCfgError, match=r"unknown params key\(s\) \['factr'\].*allowed: \['factor'\]"):
        build(with_reward(RewardTermCfg(func=Scaled, weight=1.0, params={"factr": 3.0})))


def test_class_without_call_is_rejected():
    class NotATerm:
        def __init__(self, cfg, env):
            pass

    with pytest.raises(TermCfgError, match=r"class .*NotATerm defines no __call__\(\)"):
        build(with_reward(RewardTermCfg(func=NotATerm, weight=1.0)))


def test_event_func_must_take_env_mask():
    cfg = small_env_cfg(events={"bad": EventTermCfg(func=mdp.is_alive, mode="reset")})
    with pytest.raises(TermCfgError, match=r"event term 'bad'.*must take \(env, env_mask\)"):
        build(cfg)


def test_groups_without_terms_are_named():
    with pytest.raises(TermCfgError, match="reward group 'manip' has no terms"):
        build(small_env_cfg(rewards={"loco": small_env_cfg().rewards["loco"], "manip": RewardGroupCfg(terms={})}))
    with pytest.raises(TermCfgError, match="observation group 'critic' has no terms"):
        build(small_env_cfg(observations={**small_env_cfg().observations, "critic": ObservationGroupCfg(terms={})}))
    with pytest.raises(TermCfgError, match="rewards: no reward groups"):
        build(small_env_cfg(rewards={}))


def test_bad_event_mode_lists_allowed_modes():
    cfg = small_env_cfg(events={"push": EventTermCfg(func=mdp.randomize_friction, mode="sometimes")})
    with pytest.raises(
        TermCfgError,
        match=r"event term 'push': unknown mode 'sometimes'; allowed: \['startup', "
        r"'reset', 'interval'\]",
    ):
        build(cfg)


def test_interval_range_must_fit_the_mode():
    params = {"group": "ground", "mu_range": (0.5, 1.0)}
    with pytest.raises(TermCfgError, match="mode 'interval' needs interval_range_s"):
        build(small_env_cfg(events={"e": EventTermCfg(func=mdp.randomize_friction, mode="interval", params=params)}))
    with pytest.raises(TermCfgError, match="interval_range_s is only used by mode 'interval'"):
        build(
            small_env_cfg(
                events={
                    "e": EventTermCfg(
                        func=mdp.randomize_friction, mode="reset", params=params, interval_range_s=(1.0, 2.0)
                    )
                }
            )
        )


def test_action_terms_are_checked():
    with pytest.raises(TermCfgError, match=r"action term 'legs'.*unknown joint names \['FL_knee'\]; allowed: "):
        build(small_env_cfg(actions={"legs": ActionTermCfg(joint_names=("FL_knee",))}))
    overlapping = {"legs": ActionTermCfg(joint_names=LEG_JOINTS), "more": ActionTermCfg(joint_names=LEG_JOINTS[:1])}
    with pytest.raises(TermCfgError, match="action term 'more': joint 'FL_hip_joint' is already driven by action term"):
        build(small_env_cfg(actions=overlapping))
    with pytest.raises(TermCfgError, match="action term 'arm': func must be a subclass of ActionTerm"):
        build(small_env_cfg(actions={"arm": ActionTermCfg(func=mdp.is_alive, joint_names=ARM_JOINTS)}))


def test_config_errors_come_before_the_simulation_is_built(monkeypatch):
    monkeypatch.setitem(sys.modules, "tac_loco.sim", None)  # importing the simulation would now fail
    with pytest.raises(TermCfgError, match="reward group 'loco' has no terms"):
        ManagerBasedRlEnv(small_env_cfg(rewards={"loco": RewardGroupCfg(terms={})}))


def test_failing_term_is_named_at_run_time():
    def explodes(env):
        if env.common_step_counter == 2:
            raise ZeroDivisionError("bad divisor")
        return constant(env)

    env = build(with_reward(RewardTermCfg(func=explodes, weight=1.0)))
    env.step(torch.zeros(2, env.num_actions))
    with pytest.raises(TermError, match=r"reward term 'loco/probe' raised ZeroDivisionError: bad divisor") as error:
        env.step(torch.zeros(2, env.num_actions))
    assert isinstance(error.value.__cause__, ZeroDivisionError)


def test_wrong_output_shape_is_named():
    env = build(with_reward(RewardTermCfg(func=lambda env: torch.ones(env.num_envs, 1), weight=1.0)))
    with pytest.raises(TermError, match=r"reward term 'loco/probe' must return shape \(2,\), got \(2, 1\)"):
        env.step(torch.zeros(2, env.num_actions))


def test_fake_env_builds_with_every_default():
    env = make_fake_env(2)
    assert env.num_actions == len(LEG_JOINTS) + len(ARM_JOINTS) + 1
