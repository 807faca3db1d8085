"""Evaluate a policy the way the paper does: many randomised episodes, then success rate, the retention curve
against trajectory progress, the tracking-error distributions, mean grasp force and width, and grasp-adaptation
traces (the logic lives in ``tac_loco.eval``; docs/results.md says which key feeds which figure).

    python evaluate.py task=tac_loco eval.policy=logs/tac_loco/<run>/model_9999.pt eval.episodes=8000 \\
        eval.out=results/tac_loco.json eval.plots_dir=results/tac_loco
    python evaluate.py task=tac_loco eval.policy=... eval.object=strawberry eval.disturbance_n=5.6

Prints progress on stderr and the headline numbers as one JSON object on stdout.
"""

from __future__ import annotations

from pathlib import Path

import hydra
from omegaconf import DictConfig

from tac_loco.env_tree import register_env_group
from tac_loco.eval.evaluation import evaluate
from tac_loco.run_checks import input_errors_exit

register_env_group(Path(__file__).resolve().parent / "tasks" / "task")


@hydra.main(config_path="tasks", config_name="config", version_base=None)
def main(cfg: DictConfig) -> None:
    with input_errors_exit():
        evaluate(cfg)


if __name__ == "__main__":
    main()
