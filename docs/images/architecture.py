"""Draws docs/images/architecture.png (one ManagerBasedRlEnv.step, the data it moves and the scene it is built from):
python THIS_FILE."""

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
        (
            "terms (e.g. legs | arm | gripper): clip, x scale, + default\n"
            "pose, clamp to limits -> write sim.data.joint_target"
        ),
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
        "mask on the device: curriculum -> 'reset' events ->\none sim.reset_masked (sensors too) -> episode logs",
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
arrow(X + 0.5, 9.6, X + 0.5, ys[0] + H, "policy action (N, num_actions)")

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
box(GX + 0.35, GY + 1.0, 1.75, 0.95, "callbacks", "Warp kernels, e.g.\nthe object's pull", "#fffaf0", "#a86a00", fs=9)
box(GX + 2.3, GY + 1.0, 1.75, 0.95, "SolverMuJoCo", "PD on targets,\ncontacts, step", "#fffaf0", "#a86a00", fs=9)
box(GX + 4.25, GY + 1.0, 1.8, 0.95, "sensors due", "update() every k\nsubsteps, by name", "#fffaf0", "#a86a00", fs=9)
arrow(GX + 2.1, GY + 1.47, GX + 2.3, GY + 1.47, color="#a86a00")
arrow(GX + 4.05, GY + 1.47, GX + 4.25, GY + 1.47, color="#a86a00")
ax.text(
    GX + 0.25,
    GY + 0.6,
    "e.g. tactile arrays every 2 substeps (100 Hz), contact forces after\nthe last one; Warp launches only",
    fontsize=8.3,
    va="top",
)
arrow(X + W, ys[1] + H / 2, GX, ys[1] + H / 2 + 0.1, color="#a86a00")

# sim.data
box(
    7.0,
    3.55,
    6.3,
    1.95,
    "sim.data  (zero-copy torch views of Warp arrays, (N, ...))",
    "joint_pos / joint_vel / joint_torque   (N, J)\njoint_target (written by actions)        (N, J)\n"
    "root_pose (N, 7)  root_vel (N, 6)  body_pose (N, B, 7)\nobject_pose / object_vel (None without object)\n"
    "sim.sensor(name).data, e.g. (N, slots, 3), (N, 2, 12, 32)\n"
    "setters: set_friction, set_body_mass_offset, set_pd_gain_scale",
    "#f1e6f7",
    "#6a3d8a",
)
arrow(10.1, GY, 10.1, 5.5, "state", color="#6a3d8a")
ax.text(
    7.1,
    3.4,
    "terms read these views: func(env, **params);\nevents take the reset mask: func(env, env_mask, **params)",
    fontsize=8.3,
    color="#6a3d8a",
    va="top",
)

# the scene the simulation is built from
box(
    7.0,
    1.95,
    6.3,
    1.0,
    "built once: Simulation(SceneCfg)  (names -> indices)",
    "robot: ArticulationCfg (MJCF, actuator groups, default pose)\n"
    "object: ObjectCfg | None   sensors: {name: SensorCfg}",
    "#eef6ee",
    "#3c7a2e",
)

# outputs
box(
    7.0,
    0.1,
    6.3,
    1.7,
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
