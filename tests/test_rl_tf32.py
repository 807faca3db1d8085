"""On a GPU: ``train.tf32`` changes the PPO update's numbers only within TF32's tolerance. Two runners from one seed
collect the same rollout in full precision; one updates with TF32 matmuls, the other without, and their losses and
updated weights agree to about 1e-2 (TF32 keeps 10 mantissa bits: ~1e-3 relative error per matmul)."""

from __future__ import annotations

import pytest
import torch
from test_rl_ppo import small_cfg
from test_rl_sync_free import DeviceEnv

from tac_loco.rl.runner import TacLocoRunner

pytestmark = pytest.mark.skipif(not torch.cuda.is_available(), reason="needs CUDA")
DEVICE = "cuda:0"


@pytest.fixture
def restore_tf32():
    saved = torch.backends.cuda.matmul.allow_tf32, torch.backends.cudnn.allow_tf32
    yield
    torch.backends.cuda.matmul.allow_tf32, torch.backends.cudnn.allow_tf32 = saved


def _set_tf32(enabled: bool) -> None:
    torch.backends.cuda.matmul.allow_tf32 = enabled
    torch.backends.cudnn.allow_tf32 = enabled


def _one_update(tf32_update: bool) -> tuple[dict[str, float], torch.Tensor]:
    """The losses of one iteration whose rollout ran in full precision and whose update ran with ``tf32_update``,
    and the actor's weights after it, flattened."""
    _set_tf32(False)
    torch.manual_seed(0)
    env = DeviceEnv(num_envs=256)
    cfg = small_cfg(num_steps_per_env=8, adaptation_interval=0)
    cfg["actor"].update(backbone_dims=[512, 256], head_dims=[[128], [128]])  # the paper's widths, where TF32 acts
    runner = TacLocoRunner(env, cfg, None, DEVICE, run_config={})  # no log dir: no checkpoint of the fake env
    recorded: dict[str, float] = {}
    full_precision_update = runner.alg.update

    def update() -> dict[str, float]:
        _set_tf32(tf32_update)
        recorded.update(full_precision_update())
        _set_tf32(False)
        return recorded

    runner.alg.update = update
    runner.learn(1)
    weights = torch.cat([p.detach().flatten() for p in runner.alg.actor.parameters()])
    return recorded, weights


def test_the_runner_turns_tf32_on_only_when_asked(tmp_path, restore_tf32) -> None:
    _set_tf32(False)
    TacLocoRunner(DeviceEnv(), small_cfg(num_steps_per_env=8), str(tmp_path / "plain"), DEVICE, run_config={})
    assert not torch.backends.cuda.matmul.allow_tf32
    TacLocoRunner(DeviceEnv(), small_cfg(num_steps_per_env=8, tf32=True), str(tmp_path / "tf32"), DEVICE, run_config={})
    assert torch.backends.cuda.matmul.allow_tf32 and torch.backends.cudnn.allow_tf32


def test_a_tf32_update_stays_within_tolerance_of_the_full_precision_one(restore_tf32) -> None:
    plain_losses, plain_weights = _one_update(tf32_update=False)
    tf32_losses, tf32_weights = _one_update(tf32_update=True)
    assert plain_losses.keys() == tf32_losses.keys()
    for key, plain in plain_losses.items():
        assert tf32_losses[key] == pytest.approx(plain, rel=2e-2, abs=1e-4), key
    step = (plain_weights - tf32_weights).norm() / plain_weights.norm()
    assert 0.0 < step < 1e-3  # TF32 did act, and only at the level of its rounding
