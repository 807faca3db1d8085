"""The demo task on the real Newton simulation: 2 envs on CPU, random actions, resets, inspect's JSON."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import pytest
import torch

import tac_loco

pytestmark = pytest.mark.skipif(
    not (Path(tac_loco.__file__).parent / "sim" / "__init__.py").exists(),
    reason="tac_loco.sim (the Newton simulation) does not exist yet",
)


@pytest.fixture(scope="module")
def env():
    from tac_loco.envs import ManagerBasedRlEnv
    from tac_loco.tasks.stand import stand_env_cfg

    cfg = stand_env_cfg()
    cfg.episode_length_s = 1.0  # 50 steps: time-outs are certain within the 100 steps below
    cfg.scene = dataclasses.replace(cfg.scene, num_envs=2, device="cpu")
    return ManagerBasedRlEnv(cfg)


def test_random_actions_give_finite_observations_and_resets(env):
    torch.manual_seed(0)
    resets = 0
    for _ in range(100):
        obs, reward, dones, extras = env.step(torch.randn(2, env.num_actions))
        for group, space in env.observation_space.items():
            assert obs[group].shape == space.shape
            assert torch.isfinite(obs[group]).all(), group
        assert torch.isfinite(reward).all()
        assert extras["reward_groups"].shape == (2, 2)
        resets += int(dones.sum())
    assert resets >= 4
    assert env.episode_length_buf.max() < env.max_episode_length


def test_exploded_env_is_reset_and_reported(env):
    env.sim.data.joint_vel[1] = 1e6  # past physics.max_joint_speed: the sim reports it as exploded
    obs, reward, dones, extras = env.step(torch.zeros(2, env.num_actions))
    assert dones[1] and env.termination_manager.term_dones[:, -2].tolist() == [False, True]  # the nonfinite column
    assert extras["log"]["Episode_Termination/nonfinite"].item() > 0.0
    assert torch.isfinite(reward).all() and all(torch.isfinite(value).all() for value in obs.values())
    assert not env.sim.nonfinite_envs().any()


def test_inspect_prints_one_json_object(capfd):
    from tac_loco.inspect import main

    main(["TacLoco-Go2-WX250s-Stand-v0", "--num-envs", "2", "--device", "cpu", "--json"])
    out = capfd.readouterr().out
    assert out.count("\n") == 1
    description = json.loads(out)
    assert description["num_actions"] == 19
    assert {name: entry["dim"] for name, entry in description["actions"].items()} == {
        "legs": 12,
        "arm": 6,
        "gripper": 1,
    }
    assert list(description["rewards"]) == ["loco", "manip"]
    assert description["observations"]["policy"]["dim"] == [65]
    assert description["terminations"]["time_out"] == {"time_out": True}
    assert description["step"]["obs_finite"]
