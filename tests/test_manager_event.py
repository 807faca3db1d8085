"""Event modes: startup once for all envs, reset for the reset envs after the sim reset, interval on timers."""

from __future__ import annotations

import pytest
import torch
from fakes import FakeSimulation, small_env_cfg, stop_env_at, zero_actions

from tac_loco.envs import ManagerBasedRlEnv, mdp
from tac_loco.managers import EventTermCfg, TermError, TerminationTermCfg


def record(env, env_mask, calls: list, tag: str) -> None:
    if env_mask.any():  # the masked path also calls with all-False masks, which must do nothing
        calls.append((tag, env.common_step_counter, env_mask.nonzero().flatten().tolist()))


def build(events: dict[str, EventTermCfg], num_envs: int = 3, **overrides) -> ManagerBasedRlEnv:
    return ManagerBasedRlEnv(small_env_cfg(events=events, **overrides), sim=FakeSimulation(num_envs))


@pytest.mark.parametrize("host_checks", [True, False], ids=["host_checked", "masked"])
def test_startup_once_reset_for_reset_envs_only(host_checks):
    calls: list = []
    events = {
        "boot": EventTermCfg(func=record, mode="startup", params={"calls": calls, "tag": "startup"}),
        "again": EventTermCfg(func=record, mode="reset", params={"calls": calls, "tag": "reset"}),
    }
    stop = {"stop": TerminationTermCfg(func=stop_env_at, params={"env_id": 2, "step": 2})}
    env = build(events, terminations=stop, episode_length_s=10.0)
    env.host_checks = host_checks
    assert calls == [("startup", 0, [0, 1, 2]), ("reset", 0, [0, 1, 2])]
    for _ in range(3):
        env.step(zero_actions(env))
    assert calls[2:] == [("reset", 2, [2])]


def test_reset_event_state_goes_into_one_simulation_reset():
    events = {
        "joints": EventTermCfg(
            func=mdp.reset_joints_around_default,
            mode="reset",
            params={"position_range": (0.3, 0.3), "velocity_range": (0.0, 0.0), "joint_names": ("FL_hip_joint",)},
        )
    }
    env = build(events)
    offsets = env.sim.data.joint_pos - env.sim.default_joint_pos
    assert torch.allclose(offsets[:, 0], torch.full((3,), 0.3))
    assert torch.allclose(offsets[:, 1:], torch.zeros(3, 18))
    assert len(env.sim.reset_calls) == 1


def test_reset_event_state_is_checked():
    def bad_key(env, env_mask):
        return {"joint_angle": torch.zeros(env.num_envs, 19)}

    def joints(env, env_mask):
        return {"joint_pos": env.sim.default_joint_pos.expand(env.num_envs, -1)}

    def one_row(env, env_mask):
        return {"joint_pos": env.sim.default_joint_pos.expand(1, -1)}

    with pytest.raises(TermError, match=r"event term 'bad' must return None or a dict with keys from \['joint_pos'"):
        build({"bad": EventTermCfg(func=bad_key, mode="reset")})
    with pytest.raises(TermError, match=r"event term 'second' sets \['joint_pos'\] that an earlier reset event"):
        build({"first": EventTermCfg(func=joints, mode="reset"), "second": EventTermCfg(func=joints, mode="reset")})
    with pytest.raises(TermError, match=r"event term 'short' must return one row per env \(3\) for \['joint_pos'\]"):
        build({"short": EventTermCfg(func=one_row, mode="reset")})


@pytest.mark.parametrize("host_checks", [True, False], ids=["host_checked", "masked"])
def test_interval_fires_on_each_envs_timer_and_restarts_at_reset(host_checks):
    calls: list = []
    events = {
        "tick": EventTermCfg(
            func=record, mode="interval", interval_range_s=(0.06, 0.06), params={"calls": calls, "tag": "interval"}
        )
    }
    stop = {"stop": TerminationTermCfg(func=stop_env_at, params={"env_id": 0, "step": 4})}
    env = build(events, terminations=stop, episode_length_s=10.0)
    env.host_checks = host_checks
    for _ in range(7):
        env.step(zero_actions(env))
    # every 3 steps (0.06 s at dt 0.02), except env 0 whose timer restarted at its reset in step 4
    assert calls == [("interval", 3, [0, 1, 2]), ("interval", 6, [1, 2]), ("interval", 7, [0])]


def test_randomisation_events_call_the_simulation_setters():
    events = {
        "friction": EventTermCfg(
            func=mdp.randomize_friction, mode="startup", params={"group": "gripper", "mu_range": (0.4, 1.2)}
        ),
        "mass": EventTermCfg(
            func=mdp.randomize_body_mass, mode="reset", params={"body": "fingers_link", "delta_range": (0.0, 0.5)}
        ),
        "gains": EventTermCfg(
            func=mdp.randomize_pd_gains, mode="startup", params={"joint_group": "arm", "scale_range": (0.8, 1.2)}
        ),
    }
    env = build(events, num_envs=64)
    by_kind = {kind: (ids, target, values) for kind, ids, target, values in env.sim.setter_calls}
    assert set(by_kind) == {"friction", "mass", "gains"}
    mask, group, mu = by_kind["friction"]
    assert group == "gripper" and mask.all() and mu.shape == (64,)
    assert mu.min() >= 0.4 and mu.max() <= 1.2 and mu.std() > 0.0
    assert by_kind["mass"][1] == "fingers_link" and by_kind["mass"][2].min() >= 0.0
    assert by_kind["gains"][2].max() <= 1.2 + 1e-6


@pytest.mark.parametrize("mode", ["startup", "reset"])
def test_event_failure_is_named(mode):
    def broken(env, env_mask):
        raise KeyError("no such body")

    with pytest.raises(Exception, match="event term 'broken' raised KeyError"):
        build({"broken": EventTermCfg(func=broken, mode=mode)})
