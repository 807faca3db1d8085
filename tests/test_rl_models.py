"""The actor and critic: the paper's layer sizes, optional tactile input, head sizes, latent paths."""

from __future__ import annotations

import torch
from test_rl_fake_env import FakeTwoGroupEnv
from torch import nn

from tac_loco.rl import TacLocoActor, TwoHeadCritic, tac_loco_train_cfg
from tac_loco.rl.models import BranchedMlp, SyncFreeGaussianDistribution


def _build(tactile: bool = True, gripper: bool = True) -> tuple[TacLocoActor, TwoHeadCritic, FakeTwoGroupEnv]:
    cfg = tac_loco_train_cfg(tactile=tactile, gripper=gripper)
    env = FakeTwoGroupEnv(num_envs=5, num_actions=19 if gripper else 18, tactile=tactile, history_length=4)
    obs = env.get_observations()
    actor_cfg = {k: v for k, v in cfg["actor"].items() if k != "class_name"}
    critic_cfg = {k: v for k, v in cfg["critic"].items() if k != "class_name"}
    actor = TacLocoActor(obs, cfg["obs_groups"], "actor", env.num_actions, **actor_cfg)
    critic = TwoHeadCritic(obs, cfg["obs_groups"], "critic", 2, **critic_cfg)
    return actor, critic, env


def _widths(module: nn.Module) -> list[tuple[int, int]]:
    return [(m.in_features, m.out_features) for m in module.modules() if isinstance(m, nn.Linear)]


def _heads(branched: BranchedMlp) -> list[list[tuple[int, int]]]:
    return [_widths(head) for head in branched.heads]


def test_layer_sizes_follow_the_paper_table() -> None:
    actor, critic, _ = _build()
    assert _widths(actor.tactile_encoder) == [(768, 128), (128, 32)]
    assert _widths(actor.privileged_encoder) == [(116, 256), (256, 128), (128, 96)]
    assert _widths(actor.history_encoder) == [(63 * 4, 512), (512, 256), (256, 128), (128, 96)]
    assert _widths(actor.mlp.backbone) == [(68 + 32 + 96, 256)]
    assert _heads(actor.mlp) == [[(256, 256), (256, 128), (128, 12)], [(256, 256), (256, 128), (128, 7)]]
    assert _widths(critic.mlp.backbone) == [(68 + 116 + 768, 256)]
    assert _heads(critic.mlp) == [[(256, 256), (256, 128), (128, 64), (64, 1)]] * 2
    assert all(isinstance(m, nn.ELU) for m in actor.mlp.backbone if not isinstance(m, nn.Linear))


def test_proprio_only_and_fixed_gripper_variants() -> None:
    actor, critic, env = _build(tactile=False, gripper=False)
    assert actor.tactile_encoder is None and "tactile" not in critic.obs_groups
    assert _widths(actor.mlp.backbone) == [(68 + 96, 256)]
    obs = env.get_observations()
    assert actor(obs).shape == (5, 18) and critic(obs).shape == (5, 2)


def test_latent_path_switch() -> None:
    actor, _, env = _build()
    obs = env.get_observations()
    changed = obs.clone()
    changed["privileged"] = changed["privileged"] + 1.0
    changed["history"] = changed["history"] + 1.0
    for use_privileged, moved_group in ((True, "privileged"), (False, "history")):
        actor.use_privileged_latent = use_privileged
        only_moved = obs.clone()
        only_moved[moved_group] = changed[moved_group]
        other = obs.clone()
        other_group = "history" if moved_group == "privileged" else "privileged"
        other[other_group] = changed[other_group]
        assert not torch.allclose(actor(only_moved), actor(obs))
        assert torch.equal(actor(other), actor(obs))


def test_head_log_probs_split_the_total() -> None:
    actor, _, env = _build()
    actions = actor(env.get_observations(), stochastic_output=True)
    per_head = actor.head_log_prob(actions)
    assert per_head.shape == (5, 2)
    torch.testing.assert_close(per_head.sum(dim=-1), actor.get_output_log_prob(actions))
    leg_only = torch.distributions.Normal(*actor.output_distribution_params).log_prob(actions)[:, :12].sum(-1)
    torch.testing.assert_close(per_head[:, 0], leg_only)


def test_sync_free_gaussian_draws_the_gaussian_without_torch_normal(monkeypatch):
    def no_normal(*args, **kwargs):
        raise AssertionError("torch.normal checks scale >= 0 on the host (a GPU sync per step)")

    distribution = SyncFreeGaussianDistribution(3, init_std=0.5)
    distribution.update(torch.tensor([[1.0, -2.0, 0.0]]).expand(200_000, 3))
    monkeypatch.setattr(torch, "normal", no_normal)
    draws = distribution.sample()
    assert torch.allclose(draws.mean(dim=0), torch.tensor([1.0, -2.0, 0.0]), atol=0.01)
    assert torch.allclose(draws.std(dim=0), torch.full((3,), 0.5), atol=0.01)
    assert not draws.requires_grad
