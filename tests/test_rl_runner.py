"""OnPolicyRunner end to end on the fake env: training, logging, and checkpoints that keep the beta clock."""

from __future__ import annotations

import torch
from rsl_rl.runners import OnPolicyRunner
from tensorboard.backend.event_processing.event_accumulator import EventAccumulator
from test_rl_fake_env import FakeTwoGroupEnv
from test_rl_ppo import small_cfg

from tac_loco.rl import TwoStreamPPO, tac_loco_train_cfg


def test_paper_config_trains_two_iterations_and_logs(tmp_path) -> None:
    cfg = tac_loco_train_cfg(save_interval=1)
    assert cfg["algorithm"]["class_name"] == "tac_loco.rl.ppo:TwoStreamPPO"
    runner = OnPolicyRunner(FakeTwoGroupEnv(num_envs=4), cfg, str(tmp_path), "cpu")
    assert isinstance(runner.alg, TwoStreamPPO)
    runner.learn(2)  # iteration 0 adapts the history encoder, iteration 1 is a PPO update
    assert runner.alg.num_updates == 2
    assert (tmp_path / "model_0.pt").exists() and (tmp_path / "model_1.pt").exists()
    events = EventAccumulator(str(tmp_path))
    events.Reload()
    tags = set(events.Tags()["scalars"])
    expected = {
        "Loss/adaptation",
        "Loss/beta",
        "Loss/kl",
        "Loss/learning_rate",
        "Loss/surrogate",
        "Loss/roa",
        "Loss/value_loco",
        "Loss/value_manip",
        "Train/step_reward_loco",
        "Train/step_reward_manip",
    }
    assert expected <= tags, expected - tags
    assert [e.step for e in events.Scalars("Loss/kl")] == [1]


def test_checkpoint_restores_the_update_counter(tmp_path) -> None:
    cfg = small_cfg(beta_steps=10, adaptation_interval=2, num_steps_per_env=4)
    trained = OnPolicyRunner(FakeTwoGroupEnv(num_envs=4), cfg, None, "cpu")
    trained.learn(3)
    path = tmp_path / "model.pt"
    trained.save(str(path))

    resumed = OnPolicyRunner(FakeTwoGroupEnv(num_envs=4), small_cfg(beta_steps=10, adaptation_interval=2), None, "cpu")
    resumed.load(str(path))
    assert resumed.alg.num_updates == 3 and resumed.alg.beta == trained.alg.beta == 0.3
    assert not resumed.alg.is_adaptation_iteration
    for a, b in zip(trained.alg.actor.state_dict().values(), resumed.alg.actor.state_dict().values(), strict=True):
        assert torch.equal(a, b)
    step = resumed.alg.history_optimizer.state_dict()["state"][0]["step"]
    assert step == trained.alg.history_optimizer.state_dict()["state"][0]["step"] > 0

    weights_only = OnPolicyRunner(FakeTwoGroupEnv(num_envs=4), small_cfg(), None, "cpu")
    weights_only.load(str(path), load_cfg={"actor": True, "critic": True})
    assert weights_only.alg.num_updates == 0
