"""DeviceLogger logs what rsl_rl's Logger logs, from device-side bookkeeping only."""

from __future__ import annotations

import pytest
import torch
from rsl_rl.utils.logger import Logger

from tac_loco.rl.logger import DeviceLogger

NUM_ENVS = 150  # more than the 100 finished episodes the buffers keep, so one step can overflow them
STEPS = 12
COUNTED = ("Episode_Reward/track", "Metrics/grasp")
"""Keys the env sends at every step with a count (the sync-free env's contract)."""


class RecordingWriter:
    """Just enough of a tensorboard writer: remembers every scalar."""

    def __init__(self) -> None:
        self.scalars: dict[tuple[str, int], float] = {}

    def add_scalar(self, tag: str, value, step: int) -> None:
        self.scalars[(tag, step)] = float(value)


def _logger(kind: type[Logger]) -> Logger:
    cfg = {"algorithm": {}, "num_steps_per_env": STEPS}
    logger = kind(None, cfg, {}, NUM_ENVS, is_distributed=False, gpu_world_size=1, gpu_global_rank=0, device="cpu")
    logger.writer = RecordingWriter()
    return logger


def _step(generator: torch.Generator, it: int, step: int) -> tuple[torch.Tensor, torch.Tensor, dict]:
    """Random rewards and dones (all envs at one step), counted entries, a per-step entry and an entry that only
    some steps carry (as the env before log counts sent its episode entries only on reset steps)."""
    rewards = torch.randn(NUM_ENVS, generator=generator)
    dones = torch.rand(NUM_ENVS, generator=generator) < 0.1
    if (it, step) == (1, 3):
        dones[:] = True
    counts = {key: torch.randint(0, 3, (), generator=generator) for key in COUNTED}
    log = {key: torch.randn((), generator=generator) * float(counts[key] > 0) for key in COUNTED}
    log["Train/step_reward_loco"] = rewards.mean()
    if step % 3 == 0:
        log["Episode_Termination/time_out"] = torch.rand((), generator=generator)
    return rewards, dones, {"log": log, "log_counts": counts}


def _log(logger: Logger, it: int) -> None:
    times = {"collect_time": 1.0, "learn_time": 0.5}
    logger.log(
        it=it,
        start_it=0,
        total_it=3,
        loss_dict={"kl": 0.01},
        learning_rate=1e-3,
        action_std=torch.ones(19),
        rnd_weight=None,
        **times,
    )


def test_device_logger_logs_what_rsl_rl_logs(capsys) -> None:
    generator = torch.Generator().manual_seed(0)
    ours, reference = _logger(DeviceLogger), _logger(Logger)
    for it in range(3):
        for step in range(STEPS):
            rewards, dones, extras = _step(generator, it, step)
            ours.process_env_step(rewards, dones, extras)
            counts = extras["log_counts"]
            present = {key: value for key, value in extras["log"].items() if key not in counts or counts[key] > 0}
            reference.process_env_step(rewards, dones, {"log": present})
        assert ours.finished_episodes() == (list(reference.rewbuffer), list(reference.lenbuffer))
        _log(ours, it)
        _log(reference, it)
    expected, logged = reference.writer.scalars, ours.writer.scalars
    assert logged.keys() == expected.keys()
    assert {"Episode_Reward/track", "Metrics/grasp", "Train/mean_reward", "Train/step_reward_loco"} <= {
        tag for tag, _ in logged
    }
    for key, value in expected.items():
        assert logged[key] == pytest.approx(value, rel=1e-5, abs=1e-6), key
    blocks = [sorted(block.splitlines()) for block in capsys.readouterr().out.split("#" * 80)[1:]]
    assert blocks[0::2] == blocks[1::2]  # ours, rsl_rl's, ours, ...: the same lines (extras in first-seen order)
    assert "Episode_Termination/time_out" in "".join(blocks[0])


def test_more_than_a_hundred_episodes_in_one_step_keep_the_last_hundred_in_env_order() -> None:
    logger = _logger(DeviceLogger)
    returns = torch.arange(NUM_ENVS, dtype=torch.float)
    logger.process_env_step(returns, torch.zeros(NUM_ENVS, dtype=torch.bool), {})
    logger.process_env_step(returns, torch.arange(NUM_ENVS) < 3, {})  # envs 0-2 finish after 2 steps
    logger.process_env_step(returns, torch.ones(NUM_ENVS, dtype=torch.bool), {})
    rewards, lengths = logger.finished_episodes()
    assert rewards == [3.0 * env for env in range(NUM_ENVS - 100, NUM_ENVS)]
    assert lengths == [3.0] * 100
