"""A tiny rsl_rl VecEnv with the TAC-LOCO observation groups and two reward groups, for the tac_loco.rl tests.

Each env holds two constants (a, b), shown in the first two privileged dims; every step pays r_loco = a and
r_manip = b whatever the action, episodes time out after ``episode_length`` steps and redraw (a, b). With time-out
bootstrapping the true values are V_loco = a / (1 - gamma) and V_manip = b / (1 - gamma).
"""

from __future__ import annotations

import torch
from rsl_rl.env import VecEnv
from tensordict import TensorDict

PROPRIO_DIM = 63
POLICY_DIM = 68
TACTILE_DIM = 768
PRIVILEGED_DIM = 116


class FakeTwoGroupEnv(VecEnv):
    def __init__(
        self,
        num_envs: int = 8,
        num_actions: int = 19,
        history_length: int = 3,
        tactile: bool = True,
        episode_length: int = 10,
        seed: int = 0,
    ) -> None:
        self.num_envs = num_envs
        self.num_actions = num_actions
        self.history_length = history_length
        self.tactile = tactile
        self.max_episode_length = episode_length
        self.episode_length_buf = torch.zeros(num_envs, dtype=torch.long)
        self.device = "cpu"
        self.cfg = {}
        self.generator = torch.Generator().manual_seed(seed)
        self.coef = self._draw_coef(num_envs)
        self.obs = self._observations()

    def _draw_coef(self, n: int) -> torch.Tensor:
        return torch.rand(n, 2, generator=self.generator) * 2.0 - 1.0

    def _observations(self) -> TensorDict:
        n, g = self.num_envs, self.generator
        privileged = torch.randn(n, PRIVILEGED_DIM, generator=g)
        privileged[:, :2] = self.coef
        groups = {
            "policy": torch.randn(n, POLICY_DIM, generator=g),
            "history": torch.randn(n, PROPRIO_DIM * self.history_length, generator=g),
            "privileged": privileged,
        }
        if self.tactile:
            groups["tactile"] = torch.rand(n, TACTILE_DIM, generator=g)
        return TensorDict(groups, batch_size=[n])

    def get_observations(self) -> TensorDict:
        return self.obs

    def step(self, actions: torch.Tensor) -> tuple[TensorDict, torch.Tensor, torch.Tensor, dict]:
        assert actions.shape == (self.num_envs, self.num_actions)
        reward_groups = self.coef.clone()
        self.episode_length_buf += 1
        time_outs = self.episode_length_buf >= self.max_episode_length
        done_ids = time_outs.nonzero(as_tuple=True)[0]
        self.coef[done_ids] = self._draw_coef(len(done_ids))
        self.episode_length_buf[done_ids] = 0
        self.obs = self._observations()
        extras = {"time_outs": time_outs, "reward_groups": reward_groups, "log": {}}
        return self.obs, reward_groups.sum(dim=-1), time_outs.clone(), extras


def test_fake_env_follows_the_vec_env_contract() -> None:
    env = FakeTwoGroupEnv(num_envs=4, tactile=False, episode_length=2)
    assert set(env.get_observations().keys()) == {"policy", "history", "privileged"}
    for _ in range(2):
        obs, rewards, dones, extras = env.step(torch.zeros(4, 19))
    assert rewards.shape == (4,) and extras["reward_groups"].shape == (4, 2)
    assert torch.allclose(rewards, extras["reward_groups"].sum(dim=-1))
    assert dones.all() and extras["time_outs"].all()
    assert torch.equal(obs["privileged"][:, :2], env.coef)
