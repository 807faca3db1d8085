"""Training curve of a run: success rate (and, where logged, the held-to-the-end rate) and mean episode reward
against the learning iteration, as a PNG.

    python -m tac_loco.viz.training_curve logs/tac_loco/<run> --out docs/training_curve.png

Reads every tensorboard event file of the run directory, so a run resumed over several calls (one event file per
call) gives one curve; where two files log the same iteration the later file wins. Resumed segments are marked.
A segment that logged no episode yet (rsl_rl writes the episode scalars only once an episode has finished, so a
short or freshly resumed call may have none) adds nothing to that scalar; a scalar no file has is drawn as an empty
panel that says so, rather than failing.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # headless: the figure is only written to a file
import matplotlib.pyplot as plt
from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

from tac_loco.utils.atomic import atomic_path

SUCCESS_TAG = "Metrics/object_lost/success"
HELD_TAG = "Metrics/object_lost/held"
"""Held to the trajectory's end wherever the EE ended: what ``SUCCESS_TAG`` meant in runs before 2026-12-21."""
REWARD_TAG = "Train/mean_reward"


def _creation_time(event_file: Path) -> int:
    """The Unix time tensorboard writes into the file's name (``events.out.tfevents.<time>.<host>...``), which
    survives copying, unlike the file's mtime."""
    return int(event_file.name.split(".")[3])


def read_scalars(run_dir: Path, tags: tuple[str, ...]) -> tuple[dict[str, dict[int, float]], list[int]]:
    """Per tag, iteration -> value over all event files of ``run_dir`` (oldest file first), and the first
    logged iteration of every file after the first (where a resumed call began)."""
    files = sorted(run_dir.glob("events.out.tfevents.*"), key=_creation_time)
    if not files:
        raise FileNotFoundError(f"no tensorboard event files (events.out.tfevents.*) in {run_dir}")
    series: dict[str, dict[int, float]] = {tag: {} for tag in tags}
    segment_starts = []
    for index, file in enumerate(files):
        events = EventAccumulator(str(file), size_guidance={"scalars": 0})
        events.Reload()
        available = set(events.Tags()["scalars"])
        first_steps = []
        for tag in tags:
            if tag not in available:
                continue
            scalars = events.Scalars(tag)
            series[tag].update({event.step: event.value for event in scalars})
            first_steps += [scalars[0].step] if scalars else []
        if index > 0 and first_steps:
            segment_starts.append(min(first_steps))
    return series, segment_starts


def plot_training_curve(run_dir: Path, out: Path, title: str | None = None) -> Path:
    """Draw the run's success rate (with the held rate where the run logs it) and mean reward; returns ``out``."""
    series, segment_starts = read_scalars(run_dir, (SUCCESS_TAG, HELD_TAG, REWARD_TAG))
    figure, (success_axis, reward_axis) = plt.subplots(2, 1, figsize=(7.0, 5.5), sharex=True)
    if series[HELD_TAG]:
        steps = sorted(series[HELD_TAG])
        success_axis.plot(steps, [series[HELD_TAG][step] for step in steps], linewidth=1.0, color="0.55",
                          label="held to the end")
    panels = ((success_axis, SUCCESS_TAG, "success rate"), (reward_axis, REWARD_TAG, "mean episode reward"))
    for axis, tag, label in panels:
        steps = sorted(series[tag])
        axis.plot(steps, [series[tag][step] for step in steps], linewidth=1.2, label=label)
        if not steps:
            axis.text(0.5, 0.5, f"{tag} not logged yet (no episode has finished)", ha="center", va="center",
                      transform=axis.transAxes, color="0.4")
        for start in segment_starts:
            axis.axvline(start, color="0.6", linestyle=":", linewidth=1.0)
        axis.set_ylabel(label)
        axis.grid(alpha=0.3)
    success_axis.set_ylim(0.0, 1.0)
    if series[HELD_TAG]:
        success_axis.legend(fontsize="small", loc="lower right")
    reward_axis.set_xlabel("learning iteration")
    figure.suptitle(title or run_dir.name)
    figure.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    with atomic_path(out) as temporary:
        figure.savefig(temporary, dpi=120, format="png")
    plt.close(figure)
    return out


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run_dir", type=Path, help="a run directory holding tensorboard event files")
    parser.add_argument("--out", type=Path, required=True, help="the PNG to write")
    parser.add_argument("--title", default=None)
    args = parser.parse_args(argv)
    print(plot_training_curve(args.run_dir, args.out, args.title))


if __name__ == "__main__":
    main()
