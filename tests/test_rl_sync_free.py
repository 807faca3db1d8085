"""On a GPU: a rollout step of the runner (policy, NaN flags, PPO storage, the device logger) and a PPO mini-batch
step never wait for the device (``torch.cuda.set_sync_debug_mode("error")`` turns any wait into an error)."""

from __future__ import annotations

import contextlib

import pytest
import torch
from tensordict import TensorDict
from test_rl_fake_env import POLICY_DIM, PRIVILEGED_DIM, PROPRIO_DIM, TACTILE_DIM
from test_rl_ppo import small_cfg

from tac_loco.rl.runner import TacLocoRunner, _nan_flags

pytestmark = pytest.mark.skipif(not torch.cuda.is_available(), reason="needs CUDA")
DEVICE = "cuda:0"


class DeviceEnv:
    """FakeTwoGroupEnv's contract on the GPU without host syncs: random observations, constant group rewards per
    episode, time-outs after ``episode_length`` steps, the sync-free env's ``log`` / ``log_counts`` extras."""

    def __init__(self, num_envs: int = 64, episode_length: int = 5) -> None:
        self.num_envs, self.num_actions, self.max_episode_length = num_envs, 19, episode_length
        self.device, self.cfg = DEVICE, {}
        self.episode_length_buf = torch.zeros(num_envs, dtype=torch.long, device=DEVICE)
        self.coef = torch.rand(num_envs, 2, device=DEVICE) * 2.0 - 1.0
        self.obs = self._observations()

    def _observations(self) -> TensorDict:
        n = self.num_envs
        groups = {
            "policy": torch.randn(n, POLICY_DIM, device=DEVICE),
            "history": torch.randn(n, PROPRIO_DIM * 3, device=DEVICE),
            "privileged": torch.randn(n, PRIVILEGED_DIM, device=DEVICE),
            "tactile": torch.rand(n, TACTILE_DIM, device=DEVICE),
        }
        return TensorDict(groups, batch_size=[n], device=DEVICE)

    def get_observations(self) -> TensorDict:
        return self.obs

    def step(self, actions: torch.Tensor) -> tuple[TensorDict, torch.Tensor, torch.Tensor, dict]:
        reward_groups = self.coef.clone()
        self.episode_length_buf += 1
        time_outs = self.episode_length_buf >= self.max_episode_length
        self.coef = torch.where(time_outs[:, None], torch.rand_like(self.coef) * 2.0 - 1.0, self.coef)
        self.episode_length_buf.masked_fill_(time_outs, 0)
        self.obs = self._observations()
        resets = time_outs.sum()
        mean_reward = (reward_groups[:, 0] * time_outs).sum() / resets.clamp(min=1)
        extras = {
            "time_outs": time_outs,
            "reward_groups": reward_groups,
            "log": {"Episode_Reward/loco": mean_reward, "Sim/step": torch.ones((), device=DEVICE)},
            "log_counts": {"Episode_Reward/loco": resets},
        }
        return self.obs, reward_groups.sum(dim=-1), time_outs.clone(), extras


@contextlib.contextmanager
def no_host_sync():
    torch.cuda.synchronize()
    torch.cuda.set_sync_debug_mode("error")
    try:
        yield
    finally:
        torch.cuda.set_sync_debug_mode("default")


def test_rollout_and_mini_batch_steps_never_wait_for_the_gpu(tmp_path) -> None:
    env = DeviceEnv()
    cfg = small_cfg(num_steps_per_env=8, adaptation_interval=0)
    runner = TacLocoRunner(env, cfg, str(tmp_path), DEVICE, run_config={})
    runner.logger.init_logging_writer()  # the logger only books steps when it writes
    alg, obs = runner.alg, env.get_observations()

    def rollout_step(obs: TensorDict, nan_found: torch.Tensor | None) -> tuple[TensorDict, torch.Tensor]:
        obs, rewards, dones, extras = env.step(alg.act(obs))
        found = _nan_flags(obs, rewards, dones)
        alg.process_env_step(obs, rewards, dones, extras)
        runner.logger.process_env_step(rewards, dones, extras, None)
        return obs, found if nan_found is None else nan_found | found

    with torch.inference_mode():
        obs, nan_found = rollout_step(obs, None)  # first step: the logger builds its index tensors
        with no_host_sync():
            for _ in range(cfg["num_steps_per_env"] - 1):
                obs, nan_found = rollout_step(obs, nan_found)
        assert not nan_found.any()
        alg.compute_returns(obs)
    batch = next(alg.storage.mini_batch_generator(alg.num_mini_batches, 1))
    alg._raw_actor.use_privileged_latent = True
    with no_host_sync():
        losses = alg._ppo_step(batch)  # the update's mini-batch step: losses, backward, clipping, Adam, the lr rule
    assert torch.isfinite(losses).all() and 1e-5 <= alg.learning_rate <= 1e-2
    runner.logger.stop_logging_writer()
