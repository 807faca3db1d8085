"""Observation groups: shapes, noise only under corruption, clip/scale order, history buffers and partial resets."""

from __future__ import annotations

import pytest
import torch
from fakes import FakeSimulation, episode_step, small_env_cfg, stop_env_at, zero_actions
from tensordict import TensorDict

from tac_loco.envs import ManagerBasedRlEnv, mdp
from tac_loco.managers import (
    GaussianNoiseCfg,
    ObservationGroupCfg,
    ObservationTermCfg,
    TermError,
    TerminationTermCfg,
    UniformNoiseCfg,
)


def build(observations: dict[str, ObservationGroupCfg], num_envs: int = 3, **overrides) -> ManagerBasedRlEnv:
    return ManagerBasedRlEnv(small_env_cfg(observations=observations, **overrides), sim=FakeSimulation(num_envs))


def test_concatenated_and_dict_groups_have_declared_shapes():
    terms = {
        "gravity": ObservationTermCfg(func=mdp.projected_gravity),
        "joint_pos": ObservationTermCfg(func=mdp.joint_pos_rel),
        "feet": ObservationTermCfg(func=mdp.foot_contact),
    }
    env = build(
        {"policy": ObservationGroupCfg(terms=terms), "parts": ObservationGroupCfg(terms=terms, concatenate=False)}
    )
    obs = env.get_observations()
    assert isinstance(obs, TensorDict)
    assert obs["policy"].shape == (3, 3 + 19 + 4)
    assert isinstance(obs["parts"], TensorDict)
    assert {k: tuple(v.shape) for k, v in obs["parts"].items()} == {
        "gravity": (3, 3),
        "joint_pos": (3, 19),
        "feet": (3, 4),
    }
    assert env.observation_manager.group_dims == {
        "policy": (26,),
        "parts": {"gravity": (3,), "joint_pos": (19,), "feet": (4,)},
    }
    assert env.observation_space["policy"].shape == (3, 26)
    assert env.observation_space["parts"]["feet"].shape == (3, 4)
    assert torch.allclose(obs["policy"][:, :3], torch.tensor([0.0, 0.0, -1.0]).expand(3, 3))


def test_noise_only_when_group_enables_corruption():
    term = ObservationTermCfg(func=mdp.projected_gravity, noise=UniformNoiseCfg(low=0.5, high=0.5))
    env = build(
        {
            "policy": ObservationGroupCfg(terms={"g": term}, enable_corruption=True),
            "critic": ObservationGroupCfg(terms={"g": term}),
        }
    )
    obs = env.get_observations()
    assert torch.allclose(obs["policy"] - obs["critic"], torch.full((3, 3), 0.5))


def test_gaussian_noise_has_its_std():
    term = ObservationTermCfg(func=mdp.projected_gravity, noise=GaussianNoiseCfg(std=0.1))
    env = build({"policy": ObservationGroupCfg(terms={"g": term}, enable_corruption=True)}, num_envs=2000)
    noise = env.get_observations()["policy"] - torch.tensor([0.0, 0.0, -1.0])
    assert noise.std().item() == pytest.approx(0.1, rel=0.05)


def test_clip_then_scale():
    term = ObservationTermCfg(func=mdp.projected_gravity, clip=(-0.5, 0.5), scale=4.0)
    env = build({"policy": ObservationGroupCfg(terms={"g": term})})
    assert torch.allclose(env.get_observations()["policy"][:, 2], torch.full((3,), -2.0))


def test_history_is_oldest_first_and_partial_reset_refills():
    terms = {
        "step": ObservationTermCfg(func=episode_step, history_length=3),
        "now": ObservationTermCfg(func=episode_step),
    }
    stop = {"stop": TerminationTermCfg(func=stop_env_at, params={"env_id": 1, "step": 3})}
    env = build({"policy": ObservationGroupCfg(terms=terms)}, terminations=stop, episode_length_s=10.0)
    assert env.observation_manager.term_shapes["policy"] == {"step": (3, 1), "now": (1,)}
    assert torch.equal(env.get_observations()["policy"][0], torch.tensor([0.0, 0.0, 0.0, 0.0]))
    actions = zero_actions(env)
    env.step(actions)
    env.step(actions)
    assert torch.equal(env.get_observations()["policy"][0], torch.tensor([0.0, 1.0, 2.0, 2.0]))
    obs, _, dones, _ = env.step(actions)
    assert dones.tolist() == [False, True, False]
    assert torch.equal(obs["policy"][0], torch.tensor([1.0, 2.0, 3.0, 3.0]))
    assert torch.equal(obs["policy"][1], torch.tensor([0.0, 0.0, 0.0, 0.0]))
    obs, _, _, _ = env.step(actions)
    assert torch.equal(obs["policy"][1], torch.tensor([0.0, 0.0, 1.0, 1.0]))


def test_group_history_overrides_terms_and_dict_groups_keep_the_axis():
    terms = {
        "step": ObservationTermCfg(func=episode_step, history_length=5),
        "gravity": ObservationTermCfg(func=mdp.projected_gravity),
    }
    env = build(
        {
            "policy": ObservationGroupCfg(terms=terms, history_length=2),
            "history": ObservationGroupCfg(terms=terms, concatenate=False),
        }
    )
    assert env.observation_manager.group_dims["policy"] == (2 * 1 + 2 * 3,)
    obs = env.get_observations()
    assert obs["history"]["step"].shape == (3, 5, 1)
    assert obs["history"]["gravity"].shape == (3, 3)


def test_history_with_noise_stores_noisy_frames():
    term = ObservationTermCfg(func=mdp.projected_gravity, noise=UniformNoiseCfg(low=-0.1, high=0.1), history_length=4)
    env = build({"policy": ObservationGroupCfg(terms={"g": term}, enable_corruption=True)})
    for _ in range(4):
        env.step(zero_actions(env))
    frames = env.get_observations()["policy"].view(3, 4, 3)
    assert not torch.equal(frames[:, 0], frames[:, 1])
    assert (frames - torch.tensor([0.0, 0.0, -1.0])).abs().max() <= 0.1 + 1e-6


def test_bad_term_output_fails_at_construction():
    term = ObservationTermCfg(func=lambda env: torch.ones(env.num_envs))
    with pytest.raises(TermError, match=r"observation term 'policy/flat' must return a \(num_envs=3, \.\.\.\) tensor"):
        build({"policy": ObservationGroupCfg(terms={"flat": term})})


def test_observations_do_not_alias_live_state():
    terms = {
        "joint_vel": ObservationTermCfg(func=mdp.joint_vel),
        "last_action": ObservationTermCfg(func=mdp.last_action),
    }
    env = build(
        {"policy": ObservationGroupCfg(terms=terms), "parts": ObservationGroupCfg(terms=terms, concatenate=False)}
    )
    obs, _, _, _ = env.step(torch.ones(3, 19))
    kept = obs.clone()
    env.step(torch.full((3, 19), -1.0))
    assert torch.equal(obs["policy"], kept["policy"])
    assert torch.equal(obs["parts"]["joint_vel"], kept["parts"]["joint_vel"])
    assert torch.equal(obs["parts"]["last_action"], kept["parts"]["last_action"])
