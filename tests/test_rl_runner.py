"""OnPolicyRunner end to end on the fake env: training, logging, and checkpoints that keep the beta clock."""

from __future__ import annotations

import pytest
import torch
from rsl_rl.runners import OnPolicyRunner
from tensorboard.backend.event_processing.event_accumulator import EventAccumulator
from test_rl_fake_env import FakeTwoGroupEnv
from test_rl_ppo import small_cfg

from tac_loco.envs import snapshot
from tac_loco.rl import TwoStreamPPO, tac_loco_train_cfg
from tac_loco.rl.checkpoint import load_checkpoint
from tac_loco.rl.runner import TacLocoRunner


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
    # rsl_rl's logger writes the learning rate beside the update's losses: once an iteration, not once more from them
    assert [e.step for e in events.Scalars("Loss/learning_rate")] == [0, 1]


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


class NanTactileEnv(FakeTwoGroupEnv):
    """Its tactile maps turn NaN in one env at the third step."""

    def step(self, actions: torch.Tensor):
        obs, rewards, dones, extras = super().step(actions)
        if int(self.episode_length_buf[0]) == 3:
            obs["tactile"][1, 5] = float("nan")
        return obs, rewards, dones, extras


def test_nan_in_a_rollout_is_reported_with_the_group_name() -> None:
    runner = TacLocoRunner(NanTactileEnv(num_envs=4), small_cfg(num_steps_per_env=6), None, "cpu", run_config={})
    with pytest.raises(ValueError, match="observation group 'tactile' returned by the environment contains NaN"):
        runner.learn(1)
    assert runner.alg.num_updates == 0  # found before the update


def test_sync_free_runner_logs_rsl_rls_keys(tmp_path, monkeypatch) -> None:
    monkeypatch.setattr(snapshot, "capture", lambda env: {"rng": torch.get_rng_state()})  # the fake env has no sim
    cfg = small_cfg(num_steps_per_env=12, adaptation_interval=0)
    runner = TacLocoRunner(FakeTwoGroupEnv(num_envs=4), cfg, str(tmp_path), "cpu", run_config={})
    runner.learn(2)
    events = EventAccumulator(str(tmp_path))
    events.Reload()
    tags = set(events.Tags()["scalars"])
    assert {"Train/mean_reward", "Train/mean_episode_length", "Train/step_reward_loco", "Loss/kl"} <= tags
    lengths = [event.value for event in events.Scalars("Train/mean_episode_length")]
    assert lengths == [10.0, 10.0]  # the fake env's episodes all time out after 10 steps


def test_a_save_that_fails_mid_write_keeps_the_previous_checkpoint(tmp_path, monkeypatch) -> None:
    monkeypatch.setattr(snapshot, "capture", lambda env: {"rng": torch.get_rng_state()})
    runner = TacLocoRunner(FakeTwoGroupEnv(num_envs=4), small_cfg(), None, "cpu", run_config={"task": {"id": "x"}})
    path = tmp_path / "model_0.pt"
    runner.save(str(path))
    saved_iteration = torch.load(path, weights_only=False)["iter"]
    real_save = torch.save

    def half_then_fail(obj, file, *args, **kwargs) -> None:
        real_save(obj, file, *args, **kwargs)
        file.seek(file.tell() // 2)
        file.truncate()
        raise OSError("disk full")

    monkeypatch.setattr(torch, "save", half_then_fail)
    runner.current_learning_iteration = 7
    with pytest.raises(OSError, match="disk full"):
        runner.save(str(path))
    monkeypatch.setattr(torch, "save", real_save)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["model_0.pt"]  # no temporary file left behind
    reloaded = TacLocoRunner(FakeTwoGroupEnv(num_envs=4), small_cfg(), None, "cpu", run_config={})
    reloaded.load(str(path))
    assert reloaded.current_learning_iteration == saved_iteration == 0


@pytest.mark.parametrize("kind", ["random bytes", "text", "torchscript", "foreign pickle"])
def test_loading_a_file_that_is_no_checkpoint_names_the_key_and_path(tmp_path, kind: str) -> None:
    path = tmp_path / "model_3.pt"
    if kind == "random bytes":
        path.write_bytes(bytes(range(256)) * 16)
    elif kind == "text":
        path.write_text("iteration: 3\n")
    elif kind == "torchscript":
        torch.jit.script(torch.nn.Linear(2, 2)).save(str(path))
    else:
        torch.save({"actor_state_dict": {}, "iter": 0, "infos": {"callback": print}}, path)
    with pytest.raises(ValueError, match=rf"^train\.resume='{path}' is (not a|an exported TorchScript)") as error:
        load_checkpoint(path, "train.resume")
    if kind == "foreign pickle":
        assert "GLOBAL print was not an allowed global" in str(error.value)  # the type it refused
