"""The sync-free PPO update (device-side loss sums, tensor learning rate, fused Adam, the privileged latent computed
once) against the plain update it replaced: per-mini-batch host reads, a float learning rate, a for-loop Adam."""

from __future__ import annotations

import copy
from itertools import chain

import pytest
import torch
from test_rl_fake_env import FakeTwoGroupEnv
from test_rl_ppo import small_cfg
from torch import nn

from tac_loco.rl.ppo import PPO_LOSS_KEYS, TwoStreamPPO, mixed_surrogate
from tac_loco.rl.runner import TacLocoRunner


def plain_update(alg: TwoStreamPPO) -> tuple[dict[str, float], float]:
    """One PPO update as written before the sync-free rewrite: its mean losses and the learning rate it ends at."""
    parameters = chain(alg.actor.parameters(), alg.critic.parameters())
    optimizer = torch.optim.Adam(parameters, lr=alg.learning_rate, foreach=False)
    optimizer.load_state_dict(alg.optimizer.state_dict())  # the moments of the updates so far
    for group in optimizer.param_groups:
        group.update(lr=alg.learning_rate, fused=None, foreach=False)
    learning_rate, actor = alg.learning_rate, alg.actor
    actor.use_privileged_latent = True
    sums = dict.fromkeys(PPO_LOSS_KEYS, 0.0)
    for batch in alg.storage.mini_batch_generator(alg.num_mini_batches, alg.num_learning_epochs):
        actor(batch.observations, stochastic_output=True)
        log_prob = actor.head_log_prob(batch.actions)
        values = alg.critic(batch.observations)
        entropy = actor.output_entropy.mean()
        with torch.inference_mode():
            kl = actor.get_kl_divergence(batch.old_distribution_params, actor.output_distribution_params).mean()
        if kl > alg.desired_kl * 2.0:
            learning_rate = max(1e-5, learning_rate / 1.5)
        elif 0.0 < kl < alg.desired_kl / 2.0:
            learning_rate = min(1e-2, learning_rate * 1.5)
        for group in optimizer.param_groups:
            group["lr"] = learning_rate
        surrogate = mixed_surrogate(log_prob, batch.old_actions_log_prob, batch.advantages, alg.beta, alg.clip_param)
        value_losses = alg._value_losses(values, batch)
        with torch.no_grad():
            history_latent = actor.history_latent(batch.observations)
        roa = (actor.privileged_latent(batch.observations) - history_latent).norm(dim=-1).mean()
        loss = surrogate + value_losses.sum() - alg.entropy_coef * entropy + alg.roa_coef * roa
        optimizer.zero_grad()
        loss.backward()
        nn.utils.clip_grad_norm_(alg.actor.parameters(), alg.max_grad_norm)
        nn.utils.clip_grad_norm_(alg.critic.parameters(), alg.max_grad_norm)
        optimizer.step()
        values = (surrogate.item(), *value_losses.tolist(), entropy.item(), roa.item(), kl.item(), 0.0)  # no bound
        for key, value in zip(sums, values, strict=True):
            sums[key] += value
    num = alg.num_learning_epochs * alg.num_mini_batches
    return {key: value / num for key, value in sums.items()}, learning_rate


def _collected_rollout() -> TwoStreamPPO:
    """An algorithm past 3 updates (roa_coef and beta non-zero) holding a fresh rollout."""
    torch.manual_seed(4)
    cfg = small_cfg(num_steps_per_env=8, adaptation_interval=0, beta_steps=4, roa_coef_schedule=(0.0, 0.1, 0, 4))
    runner = TacLocoRunner(FakeTwoGroupEnv(num_envs=16), cfg, log_dir=None, device="cpu", run_config={})
    runner.learn(3)
    alg, obs = runner.alg, runner.env.get_observations()
    with torch.inference_mode():
        for _ in range(cfg["num_steps_per_env"]):
            obs, rewards, dones, extras = runner.env.step(alg.act(obs))
            alg.process_env_step(obs, rewards, dones, extras)
        alg.compute_returns(obs)
    return alg


def test_sync_free_update_matches_the_plain_update() -> None:
    fast = _collected_rollout()
    plain = copy.deepcopy(fast)
    initial = copy.deepcopy({**fast.actor.state_dict(), **fast.critic.state_dict()})
    assert fast.roa_coef > 0.0 and fast.beta > 0.0
    torch.manual_seed(5)  # the same mini-batch permutation for both
    fast_losses = fast._update_ppo()
    torch.manual_seed(5)
    plain_losses, plain_learning_rate = plain_update(plain)
    for key, value in plain_losses.items():
        assert fast_losses[key] == pytest.approx(value, rel=1e-4, abs=1e-6), key
    assert fast_losses.keys() == {*PPO_LOSS_KEYS, "beta", "roa_coef"}
    assert fast.learning_rate == pytest.approx(plain_learning_rate, rel=1e-12)
    updated = {**fast.actor.state_dict(), **fast.critic.state_dict()}
    reference = {**plain.actor.state_dict(), **plain.critic.state_dict()}
    for name, value in updated.items():
        torch.testing.assert_close(value, reference[name], rtol=1e-4, atol=1e-5, msg=name)
    assert any(not torch.equal(updated[name], initial[name]) for name in initial)  # the update moved them
