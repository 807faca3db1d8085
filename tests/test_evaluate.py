"""evaluate.py: episodes are counted once per env, the retention curve is monotone and consistent with success."""

import json
from pathlib import Path

import pytest
import torch
from hydra import compose, initialize_config_dir

import evaluate

ROOT = Path(__file__).resolve().parents[1]


def test_retention_curve_counts_losses_by_progress():
    curve = evaluate.retention_curve(torch.tensor([0.25, 0.5, 1.0, 1.0]), torch.tensor([0.0, 0.0, 1.0, 1.0]))
    progress, holding = curve["progress"], curve["fraction_holding"]
    assert len(progress) == evaluate.PROGRESS_BINS + 1 and progress[5] == pytest.approx(0.25)
    assert holding[0] == 1.0 and holding[5] == pytest.approx(1.0)  # lost at 0.25: still counted at 0.25
    assert holding[6] == pytest.approx(0.75) and holding[-1] == pytest.approx(0.5)


def test_zero_policy_evaluation_writes_a_summary(tmp_path):
    with initialize_config_dir(config_dir=str(ROOT / "tasks"), version_base=None):
        cfg = compose(config_name="config", overrides=[
            "task=tac_loco", "sim.device=cpu", "env.num_envs=2", "eval.episodes=2", "eval.policy=zero",
            f"eval.out={tmp_path / 'summary.json'}", f"eval.plot={tmp_path / 'retention.png'}",
        ])  # fmt: skip
    summary = evaluate.evaluate(cfg)
    assert summary["episodes"] == 2 and 0.0 <= summary["success_rate"] <= 1.0
    holding = summary["retention"]["fraction_holding"]
    assert all(b <= a for a, b in zip(holding, holding[1:])) and holding[-1] == pytest.approx(summary["success_rate"])
    assert json.loads((tmp_path / "summary.json").read_text())["episodes"] == 2
    assert (tmp_path / "retention.png").stat().st_size > 1000
