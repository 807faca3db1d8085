"""The env on the fake sim: step order, rsl_rl VecEnv and gymnasium compliance, a PPO iteration, seeding."""

from __future__ import annotations

import math

import gymnasium
import pytest
import torch
from fakes import FakeSimulation, constant, make_fake_env, small_env_cfg, stop_env_at, zero_actions
from rsl_rl.env import VecEnv
from rsl_rl.runners import OnPolicyRunner
from tensordict import TensorDict

from tac_loco.envs import ManagerBasedRlEnv, make_env, mdp, register_task
from tac_loco.managers import (
    ActionTermCfg,
    CommandTerm,
    CommandTermCfg,
    CurriculumTermCfg,
    EventTermCfg,
    JointPositionAction,
    ObservationGroupCfg,
    ObservationTermCfg,
    RewardGroupCfg,
    RewardTermCfg,
    TerminationTermCfg,
    UniformNoiseCfg,
)
from tac_loco.robots.go2_wx250s import ACTUATED_JOINTS

TRACE: list[str] = []
STEP_WITH_RESET = ["actions", "sim.step", "terminations", "rewards", "curriculum", "event.reset", "sim.reset"]
STEP_WITH_RESET += ["command.resample", "command.update", "event.interval", "observations"]
MASKED_STEP = STEP_WITH_RESET
"""Without host checks every step runs the reset and one masked command resample (the step's reset envs and the
timers that ran out, in one draw), whether or not an env is done: the same work each step."""


class TracedSim(FakeSimulation):
    def step(self):
        TRACE.append("sim.step")
        super().step()

    def reset_masked(self, env_mask, **state):
        TRACE.append("sim.reset")
        super().reset_masked(env_mask, **state)


class TracedAction(JointPositionAction):
    def apply(self, actions):
        TRACE.append("actions")
        super().apply(actions)


class TracedCommand(CommandTerm):
    def __init__(self, cfg, env):
        super().__init__(cfg, env)
        self.command = torch.zeros(env.num_envs, 1)

    def resample(self, env_mask):
        TRACE.append("command.resample")

    def update(self):
        TRACE.append("command.update")


def traced(tag, result):
    def term(env, *env_ids):
        TRACE.append(tag)
        return result(env)

    return term


def traced_cfg():
    return small_env_cfg(
        episode_length_s=10.0,
        actions={"all": ActionTermCfg(func=TracedAction, joint_names=ACTUATED_JOINTS)},
        observations={
            "policy": ObservationGroupCfg(
                terms={"o": ObservationTermCfg(func=traced("observations", lambda env: torch.zeros(env.num_envs, 1)))}
            )
        },
        rewards={"loco": RewardGroupCfg(terms={"r": RewardTermCfg(func=traced("rewards", constant), weight=1.0)})},
        terminations={"t": TerminationTermCfg(func=traced("terminations", lambda env: stop_env_at(env, 0, 1)))},
        commands={"c": CommandTermCfg(func=TracedCommand, resampling_time_range=(100.0, 100.0))},
        events={
            "reset": EventTermCfg(func=traced("event.reset", lambda env: None), mode="reset"),
            "interval": EventTermCfg(
                func=traced("event.interval", lambda env: None), mode="interval", interval_range_s=(0.02, 0.02)
            ),
        },
        curriculum={"cur": CurriculumTermCfg(func=traced("curriculum", lambda env: None))},
    )


def test_step_order():
    env = ManagerBasedRlEnv(traced_cfg(), sim=TracedSim(2))
    TRACE.clear()
    env.step(zero_actions(env))
    assert TRACE == STEP_WITH_RESET
    TRACE.clear()
    env.step(zero_actions(env))
    assert TRACE == [
        "actions",
        "sim.step",
        "terminations",
        "rewards",
        "command.update",
        "event.interval",
        "observations",
    ]


def test_step_order_without_host_checks_resets_on_every_step():
    """The CUDA path: no host check skips the reset or the timers' resampling, which run for all-False masks too
    (changing nothing)."""
    env = ManagerBasedRlEnv(traced_cfg(), sim=TracedSim(2))
    env.host_checks = False
    for _ in range(2):
        TRACE.clear()
        env.step(zero_actions(env))
        assert TRACE == MASKED_STEP
    assert env.episode_length_buf.tolist() == [1, 2]


def test_vec_env_interface():
    env = make_fake_env(3)
    assert isinstance(env, VecEnv) and isinstance(env, gymnasium.Env)
    assert (env.num_envs, env.num_actions, env.max_episode_length, env.device) == (3, 19, 5, "cpu")
    assert env.episode_length_buf.shape == (3,) and env.cfg is not None
    obs = env.get_observations()
    assert isinstance(obs, TensorDict) and list(obs.keys()) == ["policy"] and obs.batch_size == torch.Size([3])
    obs, reward, dones, extras = env.step(torch.randn(3, 19))
    assert isinstance(obs, TensorDict) and obs is env.get_observations()
    assert reward.shape == (3,) and reward.dtype == torch.float32
    assert dones.shape == (3,) and dones.dtype == torch.bool
    assert extras["time_outs"].shape == (3,) and isinstance(extras["log"], dict)
    assert extras["reward_groups"].shape == (3, 2)


def test_gymnasium_spaces_and_reset():
    env = make_fake_env(3)
    obs, extras = env.reset()
    assert env.single_observation_space["policy"].shape == obs["policy"].shape[1:]
    assert env.observation_space["policy"].shape == obs["policy"].shape
    assert env.single_action_space.shape == (19,) and env.action_space.shape == (3, 19)
    assert isinstance(extras["log"], dict)
    assert env.observation_space["policy"].contains(obs["policy"].numpy())


def test_registered_task_builds_through_gymnasium_make():
    register_task("TacLoco-Test-Fake-v0", small_env_cfg)
    sim = FakeSimulation(5)
    env = gymnasium.make("TacLoco-Test-Fake-v0", sim=sim)
    assert isinstance(env, ManagerBasedRlEnv) and env.sim is sim and env.num_envs == 5
    assert env.spec.id == "TacLoco-Test-Fake-v0"
    with pytest.raises(ValueError, match="disagree with the given sim"):
        make_env(small_env_cfg, num_envs=7, sim=sim)


def test_rsl_rl_ppo_iteration_runs():
    observations = {
        "policy": ObservationGroupCfg(
            terms={
                "joint_pos": ObservationTermCfg(func=mdp.joint_pos_rel, noise=UniformNoiseCfg(low=-0.01, high=0.01))
            },
            enable_corruption=True,
        ),
        "critic": ObservationGroupCfg(
            terms={
                "joint_pos": ObservationTermCfg(func=mdp.joint_pos_rel),
                "height": ObservationTermCfg(func=mdp.base_height),
            }
        ),
    }
    env = ManagerBasedRlEnv(small_env_cfg(observations=observations), sim=FakeSimulation(8))
    train_cfg = {
        "num_steps_per_env": 6,
        "save_interval": 10,
        "obs_groups": {"actor": ["policy"], "critic": ["critic"]},
        "algorithm": {"class_name": "PPO", "num_learning_epochs": 1, "num_mini_batches": 2},
        "actor": {
            "class_name": "MLPModel",
            "hidden_dims": [16],
            "distribution_cfg": {"class_name": "GaussianDistribution"},
        },
        "critic": {"class_name": "MLPModel", "hidden_dims": [16]},
    }
    runner = OnPolicyRunner(env, train_cfg, log_dir=None, device="cpu")
    runner.learn(num_learning_iterations=2, init_at_random_ep_len=True)
    assert env.common_step_counter == 12


def test_same_seed_same_rollout():
    def rollout():
        cfg = small_env_cfg(
            seed=7,
            events={
                "joints": EventTermCfg(
                    func=mdp.reset_joints_around_default,
                    mode="reset",
                    params={"position_range": (-0.2, 0.2), "velocity_range": (-1.0, 1.0)},
                )
            },
        )
        env = ManagerBasedRlEnv(cfg, sim=FakeSimulation(4))
        for _ in range(7):
            obs, _, _, _ = env.step(torch.randn(4, 19))
        return obs["policy"]

    first, second = rollout(), rollout()
    assert torch.equal(first, second)


def test_state_cache_follows_resets_and_interval_events():
    def roll_env_1(env, env_ids):
        env.sim.data.root_pose[1, 3:7] = torch.tensor([1.0, 0.0, 0.0, 0.0])  # upside down

    cfg = small_env_cfg(
        episode_length_s=10.0,
        observations={"policy": ObservationGroupCfg(terms={"g": ObservationTermCfg(func=mdp.projected_gravity)})},
        rewards={"loco": RewardGroupCfg(terms={"tilt": RewardTermCfg(func=mdp.flat_orientation_l2, weight=1.0)})},
        terminations={"stop": TerminationTermCfg(func=stop_env_at, params={"env_id": 0, "step": 1})},
        events={"roll": EventTermCfg(func=roll_env_1, mode="interval", interval_range_s=(0.02, 0.02))},
    )
    env = ManagerBasedRlEnv(cfg, sim=FakeSimulation(2))
    env.sim.data.root_pose[0, 3:7] = torch.tensor([math.sin(math.pi / 4), 0.0, 0.0, math.cos(math.pi / 4)])
    obs, reward, dones, _ = env.step(zero_actions(env))
    assert dones.tolist() == [True, False]
    assert reward.tolist() == pytest.approx([env.step_dt, 0.0], abs=1e-6)  # env 0 was rolled 90 deg before its reset
    assert torch.allclose(obs["policy"], torch.tensor([[0.0, 0.0, -1.0], [0.0, 0.0, 1.0]]), atol=1e-6)
