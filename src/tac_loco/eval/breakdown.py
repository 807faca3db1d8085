"""Where a policy's failures lie: success and held rates of an evaluation's episodes, grouped by one per-episode
quantity (quantile bins, or the two values of a yes/no one), optionally within the groups of a yes/no quantity.

    python -m tac_loco.eval.breakdown SUMMARY [SUMMARY ...] --by peak_pull_force_n [--within pull_released] \\
        [--bins 4] [--markdown breakdown.md]

It reads the ``per_episode`` lists that ``evaluate.py`` writes into its summary (``eval.out=...``), so it runs on the
CPU in a second on an 8000-rollout summary, e.g. to ask whether the unsuccessful episodes are those whose pull never
snapped (docs/results.md, "Where the full method's unsuccessful episodes lie").
"""

from __future__ import annotations

import argparse
import math
import sys
from dataclasses import dataclass
from typing import Any

import torch

from tac_loco.eval.compare import load_summary
from tac_loco.eval.plots import distinct_labels
from tac_loco.utils.atomic import atomic_write_text, check_writable_output

RATES = ("success", "held")
"""The per-episode yes/no outcomes a breakdown reports as rates."""
MEDIAN_KEY = "final_ee_error_m"
"""The per-episode quantity whose median each group reports beside its rates (m)."""


@dataclass(frozen=True)
class GroupRow:
    """One group of episodes: where it lies (``within`` value, ``by`` range) and how its episodes went."""

    within: str
    by_range: str
    episodes: int
    success_rate: float
    held_rate: float
    median_final_ee_error_m: float


def per_episode_tensors(summary: dict[str, Any], keys: list[str]) -> dict[str, torch.Tensor]:
    """The summary's (E,) per-episode lists for ``keys``, NaN where the summary holds null (a non-finite value);
    ``ValueError`` naming a missing key and the allowed ones."""
    per_episode = summary.get("per_episode") or {}
    for key in keys:
        if key not in per_episode:
            raise ValueError(f"per-episode key {key!r} is not in this summary; allowed: {sorted(per_episode)}")
    return {
        key: torch.tensor([math.nan if value is None else value for value in per_episode[key]], dtype=torch.float64)
        for key in keys
    }


def is_yes_no(values: torch.Tensor) -> bool:
    """Whether every value is 0 or 1 (an outcome such as ``pull_released``), not a measured quantity."""
    return bool(((values == 0) | (values == 1)).all())


def group_masks(values: torch.Tensor, bins: int) -> list[tuple[str, torch.Tensor]]:
    """(label, (E,) mask) per group: ``no`` / ``yes`` for a yes/no quantity, else ``bins`` quantile bins (each
    holding about E / bins episodes; ties at an edge go to the lower bin), labelled by their value range. A NaN
    value is in no group."""
    finite = values[~values.isnan()]
    if is_yes_no(finite):
        return [("no", values == 0), ("yes", values == 1)]
    edges = torch.quantile(finite, torch.linspace(0.0, 1.0, bins + 1, dtype=values.dtype))
    masks = []
    for index in range(bins):
        low, high = edges[index], edges[index + 1]
        above = values >= low if index == 0 else values > low
        masks.append((f"{low.item():.3g} to {high.item():.3g}", above & (values <= high)))
    return masks


def breakdown(summary: dict[str, Any], by: str, within: str | None = None, bins: int = 4) -> list[GroupRow]:
    """Rows of ``summary``'s episodes grouped by ``by`` (quantile bins or yes/no) inside each value of the yes/no
    ``within`` quantity (one group of all episodes when it is None); empty groups, and episodes whose ``by`` or
    ``within`` value is null, are left out."""
    if bins < 1:
        raise ValueError(f"--bins must be at least 1, got {bins}")
    keys = [*RATES, MEDIAN_KEY, by] + ([within] if within else [])
    columns = per_episode_tensors(summary, list(dict.fromkeys(keys)))
    outer: list[tuple[str, torch.Tensor]] = [("all", torch.ones_like(columns[by], dtype=torch.bool))]
    if within:
        if not is_yes_no(columns[within][~columns[within].isnan()]):
            raise ValueError(f"--within {within!r} must be a yes/no (0 or 1) per-episode quantity, e.g. pull_released")
        outer = [(f"{within}: {label}", mask) for label, mask in group_masks(columns[within], bins)]
    rows = []
    for outer_label, outer_mask in outer:
        if not outer_mask.any():
            continue
        inside = {key: values[outer_mask] for key, values in columns.items()}
        for label, mask in group_masks(inside[by], bins):
            episodes = int(mask.sum())
            if episodes == 0:
                continue
            picked = {key: values[mask] for key, values in inside.items()}
            rows.append(GroupRow(outer_label, f"{by}: {label}", episodes, picked["success"].mean().item(),
                                 picked["held"].mean().item(), picked[MEDIAN_KEY].nanmedian().item()))
    return rows


def markdown_rows(name: str, rows: list[GroupRow]) -> list[str]:
    """The table lines of one summary's rows, its name in the first column."""
    return [f"| {name} | {row.within} | {row.by_range} | {row.episodes} | {100 * row.success_rate:.1f} % | "
            f"{100 * row.held_rate:.2f} % | {1000 * row.median_final_ee_error_m:.1f} |" for row in rows]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m tac_loco.eval.breakdown", description=__doc__.split("\n")[0])
    parser.add_argument("summaries", nargs="+", help="evaluate.py summaries (eval.out=...), .json.gz too")
    parser.add_argument("--by", required=True, help="the per-episode quantity to group by, e.g. peak_pull_force_n")
    parser.add_argument("--within", help="a yes/no per-episode quantity to split by first, e.g. pull_released")
    parser.add_argument("--bins", type=int, default=4, help="quantile bins of a measured --by quantity (default 4)")
    parser.add_argument("--markdown", help="write the table to this markdown file (it is always printed)")
    args = parser.parse_args(argv)
    check_writable_output("--markdown", args.markdown)
    summaries = [load_summary(path) for path in args.summaries]
    lines = ["| policy | within | group | episodes | success | held to the end | median final EE error (mm) |",
             "|" + " --- |" * 7]
    for summary, name in zip(summaries, distinct_labels(summaries, args.summaries), strict=True):
        lines += markdown_rows(name, breakdown(summary, args.by, args.within, args.bins))
    table = "\n".join(lines) + "\n"
    if args.markdown:
        atomic_write_text(args.markdown, table)
    sys.stdout.write(table)
    return 0


if __name__ == "__main__":
    sys.exit(main())
