"""Several evaluation summaries side by side: the paper's ablation table (markdown) and their retention curves.

    python -m tac_loco.eval.compare full.json proprio.json no_force.json no_slip.json \\
        --markdown ablation.md --plot retention.png

The paper's figures stand beside ours for the variants it reports, and only for the training scenario (its own
object, no extra pushes): success for the full method and the proprioceptive baseline (retention figure), grasp
force and width for the full method and the two reward ablations (ablation table).
"""

from __future__ import annotations

import argparse
import gzip
import json
import sys
from pathlib import Path
from typing import Any

from tac_loco.eval.plots import distinct_labels, percent, plot_retention
from tac_loco.utils.atomic import atomic_write_text, check_writable_output

PAPER = {
    "tac_loco": {"held_rate": 0.999, "mean_grasp_force_n": 13.11, "mean_gripper_width_mm": 24.65},
    "tac_loco_proprio": {"held_rate": 0.464},
    "tac_loco_no_force_reward": {"mean_grasp_force_n": 24.76, "mean_gripper_width_mm": 22.20},
    "tac_loco_no_slip_retention": {"mean_grasp_force_n": 25.74, "mean_gripper_width_mm": 21.62},
}
"""The paper's numbers by task name (``tasks/task/<name>.yaml``). Its 99.9 % and 46.4 % come with its retention
figure, the rollouts that keep the object over the whole trajectory: our ``held_rate``. Our ``success_rate`` also asks
the EE to end within a tolerance of our choosing, which the paper states no number for."""
REQUIRED_KEYS = ("task", "episodes", "success_rate", "mean_grasp_force_n", "mean_gripper_width_mm", "retention")


COLUMNS = (
    ("success_rate", "success", percent),
    ("held_rate", "held to the end", percent),
    ("mean_grasp_force_n", "grasp force (N)", lambda value: f"{value:.2f}"),
    ("mean_gripper_width_mm", "width (mm)", lambda value: f"{value:.2f}"),
)
MISSING = "-"


def load_summary(path: str | Path) -> dict[str, Any]:
    """An ``evaluate.py`` JSON summary, or one gzipped (``.json.gz``: the 8000-rollout summaries kept in git, 1.6 MB
    of per-episode lists each); errors name the file and what is wrong with it."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"{str(path)!r} is not an evaluation summary file (write one with eval.out=...)")
    try:
        raw = gzip.decompress(path.read_bytes()) if path.suffix == ".gz" else path.read_bytes()
        summary = json.loads(raw)
    except (gzip.BadGzipFile, EOFError) as error:
        raise ValueError(f"{str(path)!r} ends in .gz but is not a complete gzip file: {error}") from error
    except json.JSONDecodeError as error:
        raise ValueError(f"{str(path)!r} is not valid JSON: {error}") from error
    missing = [key for key in REQUIRED_KEYS if not isinstance(summary, dict) or key not in summary]
    if missing:
        raise ValueError(f"{str(path)!r} lacks the evaluation keys {missing}; was it written by evaluate.py?")
    return summary


def paper_numbers(summary: dict[str, Any]) -> dict[str, float]:
    """The paper's numbers for this summary's variant, none for another object, extra pushes or a gripper offset."""
    scenario = summary.get("scenario") or {}
    if scenario.get("object") or scenario.get("disturbance_n") or scenario.get("gripper_offset") is not None:
        return {}
    return PAPER.get(summary["task"], {})


def markdown_table(summaries: list[dict[str, Any]]) -> str:
    """One row per summary: variant, episodes, then each of success, held, force, width as ours | paper (a summary
    from before a column existed shows it as missing)."""
    header = ["variant", "episodes"]
    for _, title, _ in COLUMNS:
        header += [f"{title}, ours", f"{title}, paper"]
    lines = ["| " + " | ".join(header) + " |", "|" + " --- |" * len(header)]
    for summary, name in zip(summaries, distinct_labels(summaries), strict=True):
        paper = paper_numbers(summary)
        cells = [name, str(summary["episodes"])]
        for key, _, fmt in COLUMNS:
            ours = summary.get(key)
            cells += [fmt(ours) if ours is not None else MISSING, fmt(paper[key]) if key in paper else MISSING]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m tac_loco.eval.compare", description=__doc__.split("\n")[0])
    parser.add_argument("summaries", nargs="+", help="JSON summaries written by evaluate.py eval.out=...")
    parser.add_argument("--markdown", help="write the table to this markdown file (it is always printed)")
    parser.add_argument("--plot", help="draw every retention curve on one figure, to this PNG")
    args = parser.parse_args(argv)
    check_writable_output("--markdown", args.markdown)
    check_writable_output("--plot", args.plot)
    summaries = [load_summary(path) for path in args.summaries]
    table = markdown_table(summaries)
    if args.markdown:
        atomic_write_text(args.markdown, table)
    if args.plot:
        plot_retention(summaries, args.plot)
    sys.stdout.write(table)
    return 0


if __name__ == "__main__":
    sys.exit(main())
