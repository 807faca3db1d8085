"""Training curve of a run: its task's measure of progress and the mean episode reward against the learning
iteration, as a PNG. The measure is the success rate (with the held-to-the-end rate where logged) for the grasp
tasks, with their mean grasp force in a panel of its own, and the per-episode velocity tracking errors for a velocity
task (``TacLoco-Go2-Flat-v0``), which logs no success.

    python -m tac_loco.viz.training_curve logs/tac_loco/<run> --out docs/training_curve.png
    python -m tac_loco.viz.training_curve runs/*/short_s0 --out docs/images/training_curves_short_s0.png
    python -m tac_loco.viz.training_curve runs/*/short_s0 --terminations --out docs/images/terminations.png

With several run directories (the variants of one schedule) it draws them on shared panels instead, one line per
run labelled ``<task>/<run>``: success, held to the end, mean grasp force and mean reward against the iteration,
so the variants' learning compares at a glance (a run that never logged a scalar leaves no line in that panel).
Each run's resumed segments are marked in its colour: a call resumed with fresh envs (``train.fresh_envs``) logs, in
its first iterations, only the episodes that ended early, so its curve dips there.

``--scaling`` draws, for one run or several (one GPU against several, issue 16), the success rate against the env
steps and against the training time instead: both summed over the iterations from rsl_rl's ``Perf/total_fps`` (all
ranks' steps over the iteration's collection and learning time) and ``Perf/collection_time`` /
``Perf/learning_time``, so they count training, not start-up or evaluation.

``--terminations`` draws, for one run or several, how the episodes that ended in each iteration ended instead: the
share ended by losing the object, by a fall, and by running to the trajectory's end (``Episode_Termination/<term>``,
the termination manager's share of the envs reset in a step, averaged over the iteration): the paper's figure of
the share of environments terminated over the policy updates, with and without the slip and retention terms.

Reads every tensorboard event file of the run directory, so a run resumed over several calls (one event file per
call) gives one curve; where two files log the same iteration the later file wins. Resumed segments are marked.
A segment that logged no episode yet (rsl_rl writes the episode scalars only once an episode has finished, so a
short or freshly resumed call may have none) adds nothing to that scalar; a scalar no file has is drawn as an empty
panel that says so, rather than failing.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any, NamedTuple

import matplotlib

matplotlib.use("Agg")  # headless: the figure is only written to a file
import matplotlib.pyplot as plt
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

from tac_loco.utils.atomic import atomic_path

SUCCESS_TAG = "Metrics/object_lost/success"
HELD_TAG = "Metrics/object_lost/held"
"""Held to the trajectory's end wherever the EE ended: what ``SUCCESS_TAG`` meant in runs before 2026-12-21."""
FORCE_TAG = "Metrics/object_lost/mean_grasp_force"
"""Per-episode mean of the two pads' contact-force magnitudes (N): the force moderation the reward asks for."""
REWARD_TAG = "Train/mean_reward"
PERF_TAGS = ("Perf/total_fps", "Perf/collection_time", "Perf/learning_time")
"""rsl_rl's per-iteration throughput (env steps of all ranks per second) and the iteration's two parts (s)."""
TRACKING_PREFIX = "Metrics/base_velocity/error_"
"""The velocity commands' per-episode mean |error| of each component (m/s for linear, rad/s for angular)."""


def _creation_time(event_file: Path) -> int:
    """The Unix time tensorboard writes into the file's name (``events.out.tfevents.<time>.<host>...``), which
    survives copying, unlike the file's mtime."""
    return int(event_file.name.split(".")[3])


def read_scalars(
    run_dir: Path, tags: tuple[str, ...], prefixes: tuple[str, ...] = ()
) -> tuple[dict[str, dict[int, float]], list[int]]:
    """Per tag, iteration -> value over all event files of ``run_dir`` (oldest file first), and the first
    logged iteration of every file after the first (where a resumed call began). Every logged tag that starts
    with one of ``prefixes`` is read too, under its own name, when some file has it."""
    files = sorted(run_dir.glob("events.out.tfevents.*"), key=_creation_time)
    if not files:
        raise FileNotFoundError(f"no tensorboard event files (events.out.tfevents.*) in {run_dir}")
    series: dict[str, dict[int, float]] = {tag: {} for tag in tags}
    segment_starts = []
    for index, file in enumerate(files):
        events = EventAccumulator(str(file), size_guidance={"scalars": 0})
        events.Reload()
        available = set(events.Tags()["scalars"])
        for tag in sorted(available):
            if prefixes and tag.startswith(prefixes):
                series.setdefault(tag, {})
        first_steps = []
        for tag in series:
            if tag not in available:
                continue
            scalars = events.Scalars(tag)
            series[tag].update({event.step: event.value for event in scalars})
            first_steps += [scalars[0].step] if scalars else []
        if index > 0 and first_steps:
            segment_starts.append(min(first_steps))
    return series, segment_starts


def _draw(axis: Axes, tag: str, values: dict[int, float], **style: Any) -> None:
    """One scalar against the iteration, or a note in the panel where no file logged it."""
    steps = sorted(values)
    axis.plot(steps, [values[step] for step in steps], **style)
    if not steps:
        axis.text(0.5, 0.5, f"{tag} not logged yet (no episode has finished)", ha="center", va="center",
                  transform=axis.transAxes, color="0.4")


def _save(figure: Figure, title: str, out: Path) -> Path:
    """Title, lay out and write ``figure`` as a PNG at ``out`` (atomically: a reader never sees half a file)."""
    figure.suptitle(title)
    figure.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    with atomic_path(out) as temporary:
        figure.savefig(temporary, dpi=120, format="png")
    plt.close(figure)
    return out


def plot_training_curve(run_dir: Path, out: Path, title: str | None = None) -> Path:
    """Draw the run's success rate (with the held rate where the run logs it), or its velocity tracking errors
    where it logs neither, over the mean grasp force (where logged) and the mean reward; returns ``out``."""
    series, segment_starts = read_scalars(
        run_dir, (SUCCESS_TAG, HELD_TAG, FORCE_TAG, REWARD_TAG), (TRACKING_PREFIX,)
    )
    tracking = {tag: values for tag, values in series.items() if tag.startswith(TRACKING_PREFIX) and values}
    with_force = bool(series[FORCE_TAG])
    figure, axes = plt.subplots(3 if with_force else 2, 1, figsize=(7.0, 7.5 if with_force else 5.5), sharex=True)
    top_axis, reward_axis = axes[0], axes[-1]
    if with_force:
        _draw(axes[1], FORCE_TAG, series[FORCE_TAG], linewidth=1.2, color="tab:red")
        axes[1].set_ylabel("mean grasp force per pad (N)")
        axes[1].set_ylim(bottom=0.0)
    if tracking and not series[SUCCESS_TAG] and not series[HELD_TAG]:  # a velocity task
        for tag, values in tracking.items():
            _draw(top_axis, tag, values, linewidth=1.2, label=tag.removeprefix(TRACKING_PREFIX))
        top_axis.set_ylabel("tracking error (m/s, rad/s)")
        top_axis.set_ylim(bottom=0.0)
        top_axis.legend(fontsize="small", loc="upper right")
    else:
        if series[HELD_TAG]:
            _draw(top_axis, HELD_TAG, series[HELD_TAG], linewidth=1.0, color="0.55", label="held to the end")
        _draw(top_axis, SUCCESS_TAG, series[SUCCESS_TAG], linewidth=1.2, label="success rate")
        top_axis.set_ylabel("success rate")
        top_axis.set_ylim(0.0, 1.0)
        if series[HELD_TAG]:
            top_axis.legend(fontsize="small", loc="lower right")
    _draw(reward_axis, REWARD_TAG, series[REWARD_TAG], linewidth=1.2)
    reward_axis.set_ylabel("mean episode reward")
    reward_axis.set_xlabel("learning iteration")
    for axis in axes:
        for start in segment_starts:
            axis.axvline(start, color="0.6", linestyle=":", linewidth=1.0)
        axis.grid(alpha=0.3)
    return _save(figure, title or f"{run_dir.parent.name}/{run_dir.name}", out)


class PanelFigure(NamedTuple):
    """A figure of runs on shared panels: per panel (tag, axis label, y limits; None: matplotlib's), the default
    title, where the legend goes and a label for all panels' y axes (None: none)."""

    panels: tuple[tuple[str, str, tuple[float | None, float | None]], ...]
    title: str
    legend_loc: str
    common_ylabel: str | None = None


COMPARED_PANELS = PanelFigure(
    panels=(
        (SUCCESS_TAG, "success rate", (0.0, 1.0)),
        (HELD_TAG, "held to the end", (0.0, 1.0)),
        (FORCE_TAG, "mean grasp force per pad (N)", (0.0, None)),
        (REWARD_TAG, "mean episode reward", (None, None)),
    ),
    title="training curves",
    legend_loc="lower right",
)
"""The several-run figure: success, held, grasp force and reward."""
TERMINATION_PANELS = PanelFigure(
    panels=(
        ("Episode_Termination/object_lost", "object lost", (0.0, 1.0)),
        ("Episode_Termination/robot_fallen", "robot fallen", (0.0, None)),
        ("Episode_Termination/trajectory_complete", "trajectory complete", (0.0, 1.0)),
    ),
    title="how episodes ended",
    legend_loc="best",
    common_ylabel="share of the episodes that ended",
)
"""``--terminations``: how the episodes that ended in an iteration ended (shares of them)."""


def _run_labels(run_dirs: list[Path]) -> list[str]:
    """Each run's legend label ``<task>/<run>``; runs that would share one are refused."""
    labels = [f"{run_dir.parent.name}/{run_dir.name}" for run_dir in run_dirs]
    if len(set(labels)) != len(labels):
        raise ValueError(f"run directories must differ in <task>/<run>, got {labels}")
    return labels


def plot_training_curves(
    run_dirs: list[Path], out: Path, title: str | None = None, panels: PanelFigure = COMPARED_PANELS
) -> Path:
    """Runs on shared ``panels`` (``COMPARED_PANELS`` or ``TERMINATION_PANELS``), one line per run labelled
    ``<task>/<run>``; returns ``out``. Each run's resumed segments merge as in ``plot_training_curve``."""
    labels = _run_labels(run_dirs)
    runs = [read_scalars(run_dir, tuple(tag for tag, _, _ in panels.panels)) for run_dir in run_dirs]
    colours = [f"C{index}" for index in range(len(runs))]
    figure, axes = plt.subplots(len(panels.panels), 1, figsize=(7.5, 2.4 * len(panels.panels) - 0.1), sharex=True)
    for axis, (tag, ylabel, (bottom, top)) in zip(axes, panels.panels, strict=True):
        for label, colour, (series, segment_starts) in zip(labels, colours, runs, strict=True):
            steps = sorted(series[tag])
            if steps:
                axis.plot(steps, [series[tag][step] for step in steps], linewidth=1.2, color=colour, label=label)
            for start in segment_starts:
                axis.axvline(start, color=colour, linestyle=":", linewidth=0.8, alpha=0.6)
        if not any(series[tag] for series, _ in runs):
            axis.text(0.5, 0.5, f"{tag} logged by none of these runs", ha="center", va="center",
                      transform=axis.transAxes, color="0.4")
        axis.set_ylabel(ylabel)
        axis.set_ylim(bottom=bottom, top=top)
        axis.grid(alpha=0.3)
    if axes[0].get_legend_handles_labels()[0]:  # a legend only where some run drew a line
        axes[0].legend(fontsize="small", loc=panels.legend_loc)
    axes[-1].set_xlabel("learning iteration")
    if panels.common_ylabel:
        figure.supylabel(panels.common_ylabel)
    return _save(figure, title or panels.title, out)


def training_progress(series: dict[str, dict[int, float]]) -> dict[int, tuple[float, float]]:
    """Iteration -> (env steps, seconds of training) summed up to and including it, from ``PERF_TAGS``'s series:
    an iteration's steps are its throughput times its collection and learning time. Iterations some tag lacks
    are left out."""
    fps, collect, learn = (series[tag] for tag in PERF_TAGS)
    progress, steps, seconds = {}, 0.0, 0.0
    for iteration in sorted(set(fps) & set(collect) & set(learn)):
        duration = collect[iteration] + learn[iteration]
        steps, seconds = steps + fps[iteration] * duration, seconds + duration
        progress[iteration] = (steps, seconds)
    return progress


def plot_scaling_curves(run_dirs: list[Path], out: Path, title: str | None = None) -> Path:
    """The runs' success rates against env steps (millions) and training time (minutes), one line per run
    labelled ``<task>/<run>``; returns ``out``."""
    labels = _run_labels(run_dirs)
    figure, (steps_axis, time_axis) = plt.subplots(2, 1, figsize=(7.5, 6.0))
    for index, (label, run_dir) in enumerate(zip(labels, run_dirs, strict=True)):
        series, _ = read_scalars(run_dir, (SUCCESS_TAG, *PERF_TAGS))
        progress = training_progress(series)
        iterations = [it for it in sorted(series[SUCCESS_TAG]) if it in progress]
        success = [series[SUCCESS_TAG][it] for it in iterations]
        style = {"linewidth": 1.2, "color": f"C{index}", "label": label}
        steps_axis.plot([progress[it][0] / 1e6 for it in iterations], success, **style)
        time_axis.plot([progress[it][1] / 60.0 for it in iterations], success, **style)
    for axis, xlabel in ((steps_axis, "env steps of all ranks (millions)"), (time_axis, "training time (minutes)")):
        axis.set_xlabel(xlabel)
        axis.set_ylabel("success rate")
        axis.set_ylim(0.0, 1.0)
        axis.grid(alpha=0.3)
    if steps_axis.get_legend_handles_labels()[0]:
        steps_axis.legend(fontsize="small", loc="lower right")
    return _save(figure, title or "success against env steps and training time", out)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run_dirs", type=Path, nargs="+", metavar="run_dir",
                        help="a run directory holding tensorboard event files; several: one figure comparing them")
    parser.add_argument("--out", type=Path, required=True, help="the PNG to write")
    parser.add_argument("--title", default=None)
    figure_kind = parser.add_mutually_exclusive_group()
    figure_kind.add_argument("--terminations", action="store_true",
                             help="draw how the episodes ended (object lost, fallen, trajectory complete) instead")
    figure_kind.add_argument("--scaling", action="store_true",
                             help="draw success against env steps and training time instead (one GPU against several)")
    args = parser.parse_args(argv)
    if args.scaling:
        print(plot_scaling_curves(args.run_dirs, args.out, args.title))
    elif args.terminations:
        print(plot_training_curves(args.run_dirs, args.out, args.title, TERMINATION_PANELS))
    elif len(args.run_dirs) == 1:
        print(plot_training_curve(args.run_dirs[0], args.out, args.title))
    else:
        print(plot_training_curves(args.run_dirs, args.out, args.title))


if __name__ == "__main__":
    main()
