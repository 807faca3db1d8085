"""The paper's evaluation figures, drawn from JSON summaries and written atomically (a failed draw leaves the
previous PNG in place): retention against trajectory progress, the tracking-error distributions, and the
grasp-adaptation traces (pull, object-EE relative speed and gripper width against time).

Figures are built on ``matplotlib.figure.Figure`` (no pyplot state, no display needed).
"""

from __future__ import annotations

import itertools
from pathlib import Path
from typing import Any

from matplotlib.figure import Figure

from tac_loco.utils.atomic import atomic_path

PLOT_FILES = {"retention": "retention.png", "tracking_errors": "tracking_errors.png", "traces": "traces.png"}
"""The PNGs ``eval.plots_dir`` receives."""
TRACKING_PANELS = (
    ("lin_vel_error_mps", "body linear velocity error (m/s)"),
    ("yaw_rate_error_radps", "yaw rate error (rad/s)"),
    ("ee_position_error_m", "EE position error (m)"),
)
DPI = 120


def label(summary: dict[str, Any]) -> str:
    """A short name of an evaluation: its task, plus the scenario when it is not the training one and the latent
    when it is not the deployed (history) one."""
    scenario = summary.get("scenario") or {}
    extras = [f"object {scenario['object']}"] if scenario.get("object") else []
    extras += [f"pushes <= {scenario['disturbance_n']:g} N"] if scenario.get("disturbance_n") else []
    extras += [f"gripper offset {scenario['gripper_offset']:+g}"] if scenario.get("gripper_offset") is not None else []
    extras += [f"{summary['latent']} latent"] if summary.get("latent", "history") != "history" else []
    return summary["task"] + (f" ({', '.join(extras)})" if extras else "")


def percent(rate: float) -> str:
    """``rate`` (0-1) as a percentage with one decimal, or as many more (up to three) as it takes not to round a
    rate short of 1 up to "100.0 %" or one above 0 down to "0.0 %": 7999 of 8000 held reads 99.99 %, not 100 %."""
    for decimals in (1, 2, 3):
        text = f"{100 * rate:.{decimals}f}"
        if (float(text) < 100 or rate >= 1) and (float(text) > 0 or rate <= 0):
            break
    return f"{text} %"


def distinct_labels(summaries: list[dict[str, Any]], files: list[str] | None = None) -> list[str]:
    """``label`` of each summary, with the policy it evaluated added where two or more share one (e.g. two
    checkpoints of one task): the run folder of an export (``<run>/exported/policy.pt`` -> ``<run>``), else the
    policy file's folder, else its whole path; and, given the summaries' ``files``, the file where two still share
    one (the same policy evaluated under env settings that the label does not show)."""
    labels = [label(summary) for summary in summaries]
    extras = [[source(summary) for summary in summaries] for source in (_policy_run, _policy_folder, _policy_path)]
    if files is not None:
        extras.append(list(files))
    for extra in extras:
        repeated = {name for name in labels if labels.count(name) > 1}
        if not repeated:
            break
        labels = [
            f"{name}, {more}" if name in repeated and more else name
            for name, more in zip(labels, extra, strict=True)
        ]
    return labels


def _policy_path(summary: dict[str, Any]) -> str:
    return str(summary.get("policy") or "")


def _policy_folder(summary: dict[str, Any]) -> str:
    return Path(_policy_path(summary)).parent.name if _policy_path(summary) else ""


def _policy_run(summary: dict[str, Any]) -> str:
    folder = Path(_policy_path(summary)).parent
    return folder.parent.name if folder.name == "exported" else ""


def _save(figure: Figure, path: str | Path) -> Path:
    figure.tight_layout()
    with atomic_path(path) as temporary:
        figure.savefig(temporary, dpi=DPI)
    return Path(path)


def plot_retention(summaries: list[dict[str, Any]], path: str | Path) -> Path:
    """Fraction of rollouts grasping against trajectory progress, one step curve per summary."""
    figure = Figure(figsize=(5.5, 3.5))
    axis = figure.subplots()
    for summary, name in zip(summaries, distinct_labels(summaries), strict=True):
        retention = summary["retention"]
        axis.plot(
            retention["progress"],
            retention["fraction_holding"],
            drawstyle="steps-post",
            label=f"{name}: {_rates(summary)} of {summary['episodes']}",
        )
    axis.set(xlabel="trajectory progress", ylabel="fraction of rollouts grasping", xlim=(0, 1), ylim=(0, 1.02))
    axis.legend(fontsize="small", loc="lower left")
    return _save(figure, path)


def _rates(summary: dict[str, Any]) -> str:
    """Success, and held where the summary has it (the curve ends at the held rate)."""
    rates = f"success {percent(summary['success_rate'])}"
    return rates + (f", held {percent(summary['held_rate'])}" if "held_rate" in summary else "")


def plot_tracking_errors(summary: dict[str, Any], path: str | Path) -> Path:
    """Histograms of the per-episode mean tracking errors (the paper's tracking-error figure)."""
    figure = Figure(figsize=(11, 3.2))
    axes = figure.subplots(1, len(TRACKING_PANELS))
    for axis, (key, title) in zip(axes, TRACKING_PANELS, strict=True):
        stats = summary["distributions"][key]
        if "histogram" in stats:
            edges, counts = stats["histogram"]["edges"], stats["histogram"]["counts"]
            widths = [high - low for low, high in itertools.pairwise(edges)]
            axis.bar(edges[:-1], counts, width=widths, align="edge", color="tab:blue", alpha=0.8)
            axis.axvline(stats["mean"], color="black", linestyle="--", label=f"mean {stats['mean']:.3f}")
            axis.legend(fontsize="small")
        axis.set(xlabel=title, ylabel="episodes")
    figure.suptitle(f"{label(summary)}: {summary['episodes']} episodes")
    return _save(figure, path)


def plot_traces(summary: dict[str, Any], path: str | Path) -> Path:
    """Per traced rollout (a column): external force, object-EE relative speed and gripper width against time."""
    traces = summary["traces"]
    rows = [("pull_force_n", "disturbance_force_n"), ("relative_speed_mps",), ("gripper_width_mm",)]
    ylabels = ("force on object (N)", "object-EE speed (m/s)", "gripper width (mm)")
    figure = Figure(figsize=(4.5 * max(len(traces), 1), 6.5))
    axes = figure.subplots(len(rows), max(len(traces), 1), sharex="col", squeeze=False)
    for column, trace in enumerate(traces):
        for row, (keys, ylabel) in enumerate(zip(rows, ylabels, strict=True)):
            axis = axes[row][column]
            for key in keys:
                if key in trace:
                    axis.plot(trace["time_s"], trace[key], label=key.removesuffix("_n").replace("_", " "))
            if len(keys) > 1:
                axis.legend(fontsize="small")
            axis.set(ylabel=ylabel if column == 0 else None)
        axes[0][column].set_title(f"env {trace['env']}")
        axes[-1][column].set(xlabel="time (s)")
    figure.suptitle(label(summary))
    return _save(figure, path)


def write_plots(summary: dict[str, Any], folder: str | Path) -> dict[str, Path]:
    """Every figure of one evaluation into ``folder`` under the names of ``PLOT_FILES``."""
    folder = Path(folder)
    return {
        "retention": plot_retention([summary], folder / PLOT_FILES["retention"]),
        "tracking_errors": plot_tracking_errors(summary, folder / PLOT_FILES["tracking_errors"]),
        "traces": plot_traces(summary, folder / PLOT_FILES["traces"]),
    }
