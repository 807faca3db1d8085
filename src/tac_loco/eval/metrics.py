"""The evaluation's numbers from per-episode values: success, the retention curve, the distributions of the
tracking errors, the final EE error, the peak pull, grasp force and width, and the JSON summary that holds them (keys
documented in docs/results.md).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import torch

from tac_loco.eval.rollout import SLIP_KEY, TRACKING_KEYS

RETENTION_BINS = 100
"""The retention curve is sampled at progress 0, 0.01, ..., 1."""
HISTOGRAM_BINS = 30
QUANTILES = (0.05, 0.25, 0.5, 0.75, 0.95)
DISTRIBUTION_KEYS = (
    *TRACKING_KEYS, "final_ee_error_m", "peak_pull_force_n", "grasp_force_n", "gripper_width_mm", SLIP_KEY
)
"""Per-episode quantities summarised as distributions (the paper's tracking-error figure, the ablation table, the
two that tell whether the policy did the task's motion and met its force, and how often the object slid)."""


def retention_curve(
    progress_at_failure: torch.Tensor, held: torch.Tensor, bins: int = RETENTION_BINS
) -> dict[str, list[float]]:
    """Fraction of episodes still holding the object at each trajectory progress level (the paper's retention
    figure). An episode that was not held to the end holds up to and including its progress at failure (the
    object's loss, or the end of an episode that ended otherwise); a held one holds throughout, so the curve ends at
    the held rate (the success rate where every held episode also reached its EE target)."""
    levels = torch.linspace(0.0, 1.0, bins + 1, dtype=torch.float64)
    held_to_end = held.bool().unsqueeze(0)
    holds_before_end = (progress_at_failure.double().unsqueeze(0) >= levels.unsqueeze(1)) & (levels < 1.0).unsqueeze(1)
    holding = (held_to_end | holds_before_end).double().mean(dim=1)
    return {"progress": levels.tolist(), "fraction_holding": holding.tolist()}


def distribution(values: torch.Tensor, bins: int = HISTOGRAM_BINS) -> dict[str, Any]:
    """Mean, spread, quantiles and a histogram of the finite values; ``nonfinite`` counts the others."""
    array = values.double().numpy()
    finite = array[np.isfinite(array)]
    summary: dict[str, Any] = {"count": int(finite.size), "nonfinite": int(array.size - finite.size)}
    if finite.size == 0:
        return summary
    counts, edges = np.histogram(finite, bins=bins)
    summary.update(
        mean=float(finite.mean()),
        std=float(finite.std()),
        min=float(finite.min()),
        max=float(finite.max()),
        quantiles={f"p{round(100 * q):02d}": float(np.quantile(finite, q)) for q in QUANTILES},
        histogram={"edges": edges.tolist(), "counts": counts.tolist()},
    )
    return summary


def json_values(values: torch.Tensor) -> list[float | None]:
    """A per-episode tensor as JSON numbers, non-finite entries as null (JSON has no NaN)."""
    return [value if math.isfinite(value) else None for value in values.double().tolist()]


def summarize(
    header: dict[str, Any],
    per_episode: dict[str, torch.Tensor],
    ended_by: torch.Tensor,
    termination_names: list[str],
    traces: list[dict[str, Any]],
) -> dict[str, Any]:
    """The JSON summary: ``header`` (task, policy, scenario, ...) then the headline numbers and the figures' data.

    ``per_episode`` maps ``success``, ``held``, ``pull_released``, ``progress_at_failure`` and ``DISTRIBUTION_KEYS``
    to (episodes,) tensors;
    ``ended_by`` (episodes, terms) flags the terminations that fired on each episode's last step (their shares,
    and per term the indices of its episodes into ``per_episode``: which episodes a rare ending, a non-finite state
    say, hit); ``traces`` holds ``TraceProbe.traces`` (tensors become JSON lists).
    """
    success = per_episode["success"]
    distributions = {key: distribution(per_episode[key]) for key in DISTRIBUTION_KEYS}
    return {
        **header,
        "episodes": int(success.numel()),
        "success_rate": float(success.double().mean()),
        "held_rate": float(per_episode["held"].double().mean()),
        "pull_released_rate": float(per_episode["pull_released"].double().mean()),
        "mean_grasp_force_n": distributions["grasp_force_n"].get("mean"),
        "mean_gripper_width_mm": distributions["gripper_width_mm"].get("mean"),
        "mean_slip_fraction": distributions[SLIP_KEY].get("mean"),
        "terminations": {
            name: float(ended_by[:, column].double().mean()) for column, name in enumerate(termination_names)
        },
        "episodes_ended_by": {
            name: ended_by[:, column].nonzero().flatten().tolist() for column, name in enumerate(termination_names)
        },
        "retention": retention_curve(per_episode["progress_at_failure"], per_episode["held"]),
        "distributions": distributions,
        "traces": [
            {key: json_values(value) if isinstance(value, torch.Tensor) else value for key, value in trace.items()}
            for trace in traces
        ],
        "per_episode": {key: json_values(value) for key, value in per_episode.items()},
    }


def headline(summary: dict[str, Any]) -> dict[str, Any]:
    """The summary without its long lists (per-episode values, traces, curves), for the console."""
    long_lists = ("retention", "traces", "per_episode", "episodes_ended_by")
    short = {key: value for key, value in summary.items() if key not in long_lists}
    short["distributions"] = {
        key: {name: value[name] for name in ("mean", "quantiles") if name in value}
        for key, value in summary["distributions"].items()
    }
    return short
