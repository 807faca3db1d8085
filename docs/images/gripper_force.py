"""Draw docs/images/gripper_force.png and print the table of docs/physics.md ("Gripper"), measured on the CPU sim.

Run from the repository root: ``PYTHONPATH=src python docs/images/gripper_force.py``. Each gripper action is held
for 1 s from a fresh reset of the 30 mm cylinder grasp, without pull, at pad stiffness 5, 52.5 and 100.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # headless: the figure is only written to a file
import matplotlib.pyplot as plt
import torch
import warp as wp

from tac_loco.robots.entities import go2_wx250s_scene_cfg
from tac_loco.sim import Simulation
from tac_loco.tasks.tac_loco.gripper_curve import GripperCurve, measure_gripper_curve

STIFFNESS = (5.0, 52.5, 100.0)
ACTIONS = torch.linspace(-1.0, 1.0, 17)
OUTPUT = Path(__file__).with_suffix(".png")
HELD = 0.01
"""Object drift (m) beyond which a row reads "lost"."""


def markdown_table(curve: GripperCurve) -> str:
    """One row per action: per-pad force (N) and pad gap (mm) at each stiffness; '-' where the object was let go."""
    header = "| action | " + " | ".join(f"stiffness {s:g}: force / gap" for s in STIFFNESS) + " |"
    rows = [header, "|" + " --- |" * (1 + len(STIFFNESS))]
    for i, action in enumerate(curve.actions.tolist()):
        cells = [
            f"{curve.pad_force[i, e]:.1f} N / {1000 * curve.pad_gap[i, e]:.1f} mm" if curve.drift[i, e] < HELD else "-"
            for e in range(len(STIFFNESS))
        ]
        rows.append(f"| {action:+.3f} | " + " | ".join(cells) + " |")
    return "\n".join(rows)


def plot(curve: GripperCurve, path: Path) -> None:
    figure, (force_axis, gap_axis) = plt.subplots(1, 2, figsize=(10, 4), constrained_layout=True)
    for e, stiffness in enumerate(STIFFNESS):
        held = curve.drift[:, e] < HELD
        actions = curve.actions[held]
        force_axis.plot(actions, curve.pad_force[held, e], "o-", label=f"pad stiffness {stiffness:g}")
        gap_axis.plot(actions, 1000 * curve.pad_gap[held, e], "o-", label=f"pad stiffness {stiffness:g}")
    force_axis.axhline(35.0, color="grey", linestyle=":", label="35 N")
    gap_axis.axhspan(21.0, 25.0, color="grey", alpha=0.2, label="paper's widths 21-25 mm")
    force_axis.set(xlabel="gripper action", ylabel="force per pad (N)", title="Grip force (30 mm cylinder)")
    gap_axis.set(xlabel="gripper action", ylabel="pad gap (mm)", title="Pad gap (cylinder held)")
    for axis in (force_axis, gap_axis):
        axis.grid(alpha=0.3)
        axis.legend(fontsize=8)
    figure.savefig(path, dpi=100)


def main() -> None:
    wp.config.log_level = wp.LOG_WARNING
    sim = Simulation(go2_wx250s_scene_cfg(num_envs=len(STIFFNESS)))
    curve = measure_gripper_curve(sim, torch.tensor(STIFFNESS), ACTIONS, seconds=1.0)
    print(markdown_table(curve))
    plot(curve, OUTPUT)
    print(f"wrote {OUTPUT}")


if __name__ == "__main__":
    main()
