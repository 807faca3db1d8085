"""Multi-process PPO on the CPU over gloo: the path ``torchrun`` takes on several GPUs, checked without one.

Each rank starts from different parameters and sees different envs; rsl_rl broadcasts rank 0's parameters, averages
gradients and KL, and all-reduces the observation normalisers, so after training every rank holds the same model,
and that model differs from what rank 0 alone would have learnt from its own envs.
"""

from __future__ import annotations

import pytest
import torch
from ranks import spawn_ranks
from test_rl_fake_env import FakeTwoGroupEnv
from test_rl_ppo import small_cfg

from tac_loco.rl.runner import TacLocoRunner

WORLD_SIZE = 2
ITERATIONS = 3  # iteration 0 adapts the history encoder; 1 and 2 are PPO updates with the adaptive learning rate


def _train(rank: int, algorithm: dict | None = None) -> dict[str, torch.Tensor]:
    """One rank's run: its own initial parameters (torch seed) and its own envs (env seed); ``algorithm`` overrides
    algorithm keys of the config."""
    torch.manual_seed(100 + rank)
    env = FakeTwoGroupEnv(num_envs=4, seed=rank)
    cfg = small_cfg(num_steps_per_env=4)
    cfg["algorithm"].update(algorithm or {})
    runner = TacLocoRunner(env, cfg, log_dir=None, device="cpu", run_config={})
    runner.learn(ITERATIONS)
    return {**runner.alg.actor.state_dict(), "learning_rate": torch.tensor(runner.alg.learning_rate)}


@pytest.fixture(scope="module")
def ranks(tmp_path_factory) -> list[dict[str, torch.Tensor]]:
    return spawn_ranks(_train, WORLD_SIZE, tmp_path_factory.mktemp("ranks"))


def test_every_rank_ends_with_the_same_model(ranks) -> None:
    first, second = ranks
    assert first.keys() == second.keys()
    for name in first:
        assert torch.equal(first[name], second[name]), name


def test_the_shared_model_learnt_from_every_ranks_envs(ranks, monkeypatch) -> None:
    for variable in ("WORLD_SIZE", "RANK", "LOCAL_RANK"):
        monkeypatch.delenv(variable, raising=False)
    alone = _train(0)
    differing = [name for name in alone if not torch.equal(alone[name], ranks[0][name])]
    assert any("normalizer" in name for name in differing), differing
    assert any(name.endswith("weight") for name in differing), differing


def test_resuming_on_several_ranks_needs_fresh_envs(tmp_path) -> None:
    runner = TacLocoRunner(FakeTwoGroupEnv(num_envs=4), small_cfg(), log_dir=None, device="cpu", run_config={})
    runner.is_distributed, runner.gpu_world_size = True, WORLD_SIZE  # as on a torchrun rank; no process group needed
    checkpoint = tmp_path / "model.pt"
    runner.save(str(checkpoint))
    assert "env_state" not in torch.load(checkpoint, weights_only=False)["infos"]
    with pytest.raises(ValueError, match="on 2 ranks.*train.fresh_envs=true"):
        runner.resume(str(checkpoint))


def test_encoder_only_iterations_with_the_action_term_keep_the_ranks_together(tmp_path, monkeypatch) -> None:
    """The student's continuation (every iteration an adaptation step, with the action-matching term) on two ranks:
    the history encoder's gradients are averaged across ranks, so both end with the same encoder, and the policy
    network every rank received from rank 0 stays as it was."""
    algorithm = {"adaptation_interval": 1, "adaptation_action_coef": 1.0}
    first, second = spawn_ranks(_train, WORLD_SIZE, tmp_path, algorithm)
    for name in first:
        assert torch.equal(first[name], second[name]), name
    for variable in ("WORLD_SIZE", "RANK", "LOCAL_RANK"):
        monkeypatch.delenv(variable, raising=False)
    torch.manual_seed(100)
    untrained = TacLocoRunner(
        FakeTwoGroupEnv(num_envs=4, seed=0), small_cfg(num_steps_per_env=4), log_dir=None, device="cpu", run_config={}
    ).alg.actor.state_dict()
    changed = {name for name in first if name in untrained and not torch.equal(first[name], untrained[name])}
    assert any(name.startswith("history_encoder.") for name in changed), sorted(changed)
    assert not {name for name in changed if name.startswith("mlp.")}, sorted(changed)
