"""The action-bound loss (ours, off by default): zero inside the clip, a pull back from past it, the env's clips."""

from __future__ import annotations

import math
from types import SimpleNamespace

import pytest
import torch
from test_rl_fake_env import FakeTwoGroupEnv
from test_rl_ppo import small_cfg

from tac_loco.launch import make_task_env
from tac_loco.rl.ppo import action_bound_loss
from tac_loco.rl.runner import TacLocoRunner


def test_the_bound_loss_is_zero_inside_and_squared_past_the_bounds():
    low, high = torch.tensor([-1.0, -math.inf]), torch.tensor([1.0, math.inf])
    inside = torch.tensor([[0.5, -50.0], [-1.0, 50.0]])
    assert action_bound_loss(inside, low, high).item() == 0.0
    past = torch.tensor([[3.0, 0.0], [-2.0, 0.0]], requires_grad=True)
    loss = action_bound_loss(past, low, high)
    assert loss.item() == pytest.approx((2.0**2 + 1.0**2) / 2)  # the mean over the batch of the summed squares
    loss.backward()
    assert past.grad[0, 0] > 0 and past.grad[1, 0] < 0  # descent moves both means back toward the bound
    assert past.grad[:, 1].abs().sum() == 0.0


def test_the_tactile_task_clips_only_the_gripper():
    env = make_task_env("TacLoco-Go2-WX250s-Tactile-v0", 1, "cpu", seed=0)
    low, high = env.action_manager.clip_bounds()
    gripper = env.action_manager.term_slices["gripper"]
    assert low[gripper].tolist() == [-1.0] and high[gripper].tolist() == [1.0]
    others = torch.ones(env.num_actions, dtype=torch.bool)
    others[gripper] = False
    assert torch.isinf(low[others]).all() and torch.isinf(high[others]).all()


class BoundedFakeEnv(FakeTwoGroupEnv):
    """The fake env with an action manager whose clips are tight, so the fresh actor's means lie past them."""

    def __init__(self, **kwargs) -> None:
        super().__init__(**kwargs)
        bounds = (torch.full((self.num_actions,), -1e-3), torch.full((self.num_actions,), 1e-3))
        self.action_manager = SimpleNamespace(clip_bounds=lambda: bounds)


def _bound_after_updates(coef: float) -> tuple[float, float]:
    """The bound loss of the actor's means on fixed observations before and after 2 iterations with ``coef``."""
    torch.manual_seed(0)
    cfg = small_cfg(num_steps_per_env=8, adaptation_interval=0)
    cfg["algorithm"]["action_bound_coef"] = coef
    env = BoundedFakeEnv(num_envs=16)
    runner = TacLocoRunner(env, cfg, log_dir=None, device="cpu", run_config={})
    low, high = env.action_manager.clip_bounds()
    obs = env.get_observations()

    def bound() -> float:
        with torch.no_grad():
            runner.alg.actor(obs, stochastic_output=True)
            return action_bound_loss(runner.alg.actor.output_mean, low, high).item()

    before = bound()
    runner.learn(2)
    return before, bound()


def test_a_positive_coefficient_pulls_the_means_back_inside():
    before, without = _bound_after_updates(0.0)
    before_bounded, with_bound = _bound_after_updates(100.0)
    assert before == before_bounded > 0.0
    assert with_bound < 0.5 * before and with_bound < without


@pytest.mark.parametrize(("coef", "message"), [(-0.1, "action_bound_coef must be >= 0"),
                                               (0.5, "needs an env with an action_manager")])
def test_a_bad_coefficient_or_an_env_without_clips_is_refused(coef: float, message: str):
    cfg = small_cfg(num_steps_per_env=4)
    cfg["algorithm"]["action_bound_coef"] = coef
    with pytest.raises(ValueError, match=message):
        TacLocoRunner(FakeTwoGroupEnv(num_envs=4), cfg, log_dir=None, device="cpu", run_config={})
