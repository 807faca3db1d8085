"""Curriculum terms run on the envs about to reset, before their simulation state is reset."""

from __future__ import annotations

import torch
from fakes import FakeSimulation, small_env_cfg, stop_env_at, zero_actions

from tac_loco.envs import ManagerBasedRlEnv
from tac_loco.managers import CurriculumTermCfg, TerminationTermCfg


def harder_each_reset(env, env_mask, seen: list):
    seen.append((env_mask.nonzero().flatten().tolist(), len(env.sim.reset_calls)))
    return torch.tensor(float(len(seen)))


def test_curriculum_sees_reset_envs_before_the_sim_reset_and_is_logged():
    seen: list = []
    curriculum = {"level": CurriculumTermCfg(func=harder_each_reset, params={"seen": seen})}
    stop = {"stop": TerminationTermCfg(func=stop_env_at, params={"env_id": 1, "step": 2})}
    env = ManagerBasedRlEnv(
        small_env_cfg(curriculum=curriculum, terminations=stop, episode_length_s=10.0), sim=FakeSimulation(3)
    )
    env.step(zero_actions(env))
    _, _, _, extras = env.step(zero_actions(env))
    assert seen == [([0, 1, 2], 0), ([1], 1)]
    assert extras["log"]["Curriculum/level"].item() == 2.0


def test_no_state_no_log():
    curriculum = {"quiet": CurriculumTermCfg(func=lambda env, env_mask: None)}
    env = ManagerBasedRlEnv(small_env_cfg(curriculum=curriculum), sim=FakeSimulation(2))
    for _ in range(env.max_episode_length):
        _, _, dones, extras = env.step(zero_actions(env))
    assert dones.all() and not any(key.startswith("Curriculum/") for key in extras["log"])
