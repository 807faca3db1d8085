"""Draws docs/images/architecture.png (one ManagerBasedRlEnv.step and the data it moves): python THIS_FILE."""

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
from matplotlib.patches import FancyArrowPatch, FancyBboxPatch

fig, ax = plt.subplots(figsize=(13.5, 10.2), dpi=110)
ax.set_xlim(0, 13.5)
ax.set_ylim(0, 10.2)
ax.axis("off")


def box(x, y, w, h, title, body="", color="#dbe9f6", edge="#2b5d8a", fs=10):
    ax.add_patch(FancyBboxPatch((x, y), w, h, boxstyle="round,pad=0.02,rounding_size=0.12", fc=color, ec=edge, lw=1.4))
    ax.text(x + 0.15, y + h - 0.13, title, ha="left", va="top", fontsize=fs, weight="bold")
    if body:
        ax.text(x + 0.15, y + h - 0.45, body, ha="left", va="top", fontsize=8.3, family="monospace", linespacing=1.25)


def arrow(x0, y0, x1, y1, text="", color="#333333", style="-|>", rad=0.0, fs=8):
    ax.add_patch(
        FancyArrowPatch(
            (x0, y0),
            (x1, y1),
            arrowstyle=style,
            mutation_scale=13,
            color=color,
            lw=1.3,
            connectionstyle=f"arc3,rad={rad}",
        )
    )
    if text:
        ax.text((x0 + x1) / 2 + 0.08, (y0 + y1) / 2, text, fontsize=fs, color=color, va="center")


ax.text(
    0.2,
    10.05,
    "ManagerBasedRlEnv.step(action)  -  one control step (step_dt = decimation x physics_dt = 4 x 5 ms)",
    fontsize=12,
    weight="bold",
    va="top",
)

X, W, H = 0.3, 6.1, 0.95
steps = [
    (
        "1  ActionManager.process",
        "legs 12 | arm 6 | gripper 1: clip, x scale, + default pose,\nclamp to limits -> write sim.data.joint_target",
    ),
    ("2  Simulation.step()", "one replay of the captured Warp graph (right)"),
    (
        "3  TerminationManager.compute",
        "failure terms | time-out terms | sim.nonfinite_envs()\n-> terminated, time_outs (failure wins), dones",
    ),
    (
        "4  RewardManager.compute",
        "per group (loco, manip): sum weight * term * step_dt\nnon-finite envs -> 0; episodic sums per term",
    ),
    (
        "5  reset of done envs",
        "curriculum -> 'reset' events (state overrides) ->\none sim.reset_envs -> episode logs, buffers cleared",
    ),
    ("6  CommandManager.compute", "resample envs whose due step came; update()"),
    ("7  EventManager.apply_interval", "'interval' events on per-env timers"),
    (
        "8  ObservationManager.compute",
        "per group: term -> noise (if corruption) -> clip\n-> scale -> history; concatenate or dict",
    ),
]
ys = []
for i, (title, body) in enumerate(steps):
    y = 9.3 - (i + 1) * 1.13
    ys.append(y)
    color = "#fde9c8" if i == 1 else ("#e4f2df" if i == 4 else "#dbe9f6")
    edge = "#a86a00" if i == 1 else ("#3c7a2e" if i == 4 else "#2b5d8a")
    box(X, y, W, H, title, body, color, edge)
    if i:
        arrow(X + 0.5, ys[i - 1], X + 0.5, y + H)
arrow(X + 0.5, 9.6, X + 0.5, ys[0] + H, "policy action (N, 19)")

# The captured graph
GX, GY, GW, GH = 7.0, 6.0, 6.3, 3.4
ax.add_patch(
    FancyBboxPatch(
        (GX, GY), GW, GH, boxstyle="round,pad=0.02,rounding_size=0.15", fc="#fff6e6", ec="#a86a00", lw=1.6, ls="--"
    )
)
ax.text(
    GX + 0.15,
    GY + GH - 0.12,
    "CUDA graph (captured once, replayed each control step)",
    fontsize=10,
    weight="bold",
    va="top",
    color="#7a4d00",
)
ax.text(
    GX + 0.15,
    GY + GH - 0.45,
    "decimation happens inside the graph: the PD targets written in 1\nare tracked by the solver in every substep",
    fontsize=8.3,
    va="top",
)
ax.add_patch(
    FancyBboxPatch(
        (GX + 0.25, GY + 0.9),
        GW - 0.5,
        1.35,
        boxstyle="round,pad=0.02,rounding_size=0.1",
        fc="#ffffff",
        ec="#a86a00",
        lw=1.1,
        ls=":",
    )
)
ax.text(GX + 0.35, GY + 2.18, "repeat decimation (4) times", fontsize=8.5, style="italic", va="top", color="#7a4d00")
box(
    GX + 0.4,
    GY + 1.0,
    2.6,
    0.95,
    "substep callbacks",
    "Warp kernels, e.g. the\nobject's external force",
    "#fffaf0",
    "#a86a00",
    fs=9,
)
box(
    GX + 3.3,
    GY + 1.0,
    2.6,
    0.95,
    "SolverMuJoCo substep",
    "PD on joint_target,\ncontacts, integration",
    "#fffaf0",
    "#a86a00",
    fs=9,
)
arrow(GX + 3.0, GY + 1.47, GX + 3.3, GY + 1.47, color="#a86a00")
box(GX + 0.25, GY + 0.12, GW - 0.5, 0.55, "then: contact-force reduction", "", "#ffffff", "#a86a00", fs=9)
arrow(GX + GW / 2, GY + 0.9, GX + GW / 2, GY + 0.67, color="#a86a00")
arrow(X + W, ys[1] + H / 2, GX, ys[1] + H / 2 + 0.1, color="#a86a00")

# sim.data
box(
    7.0,
    3.55,
    6.3,
    1.95,
    "sim.data  (zero-copy torch views of Warp arrays, (N, ...))",
    "joint_pos / joint_vel / joint_torque   (N, 19)\njoint_target (written by actions)        (N, 19)\n"
    "root_pose (N, 7)  root_vel (N, 6)  body_pose (N, B, 7)\nobject_pose / object_vel\n"
    "pad_contact_force (N, 2, 3)  foot_contact_force (N, 4, 3)\n"
    "setters: set_friction, set_body_mass_offset, set_pd_gain_scale",
    "#f1e6f7",
    "#6a3d8a",
)
arrow(10.1, GY, 10.1, 5.5, "state", color="#6a3d8a")
ax.text(
    7.1,
    3.4,
    "terms read these views: func(env, **params);\nevents take env_ids too: func(env, env_ids, **params)",
    fontsize=8.3,
    color="#6a3d8a",
    va="top",
)

# outputs
box(
    7.0,
    0.25,
    6.3,
    1.75,
    "returned to rsl_rl (VecEnv)",
    "obs: TensorDict of groups (policy, critic, ...)    [8]\nreward (N,) = sum of groups   dones (N,) bool  [4, 3]\n"
    "extras: time_outs (N,), reward_groups (N, 2)     [3, 4]\n"
    "        log: Episode_Reward/<group>/<term>, ...  [5]",
    "#e9e9e9",
    "#444444",
)
arrow(X + W, ys[7] + H / 2, 7.0, 0.9)
ax.text(X + W + 0.1, ys[7] + 0.05, "obs, cached for\nget_observations()", fontsize=8, va="top")
arrow(X + W, ys[3] + 0.3, 7.0, 1.75, rad=-0.12, color="#555555")
arrow(X + W, ys[4] + 0.3, 7.0, 1.55, rad=-0.08, color="#3c7a2e")

fig.savefig(Path(__file__).with_suffix(".png"), bbox_inches="tight")
