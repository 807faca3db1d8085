"""Which check ends the episode of an object that a strong spring yanks out of the grip: a NaN/inf joint state (a
diverged solve) or the joint-speed bound (``PhysicsCfg.max_joint_speed``), which ``Simulation.nonfinite_envs``
reports alike as ``nonfinite``. Prints one JSON line.

    python benchmarks/flung_object.py --num-envs 32 --device cpu [--physics iterations=10]

The scene is that of ``test_zero_actions_hold_the_object_until_the_pull_beats_friction``
(``tests/test_tac_loco_task.py``): zero actions, 25 steps to settle, then every env's anchor 2 m out of the
gripper's opening on an 18 N/m spring (36 N, beyond the grasp's friction) with a threshold of 100 N, so the pull
never snaps. For each env that trips the check it records, at the step it trips, whether any joint position or
velocity is non-finite, the fastest finite joint speed and that joint's dof index; for the others, the fastest
joint speed seen.
"""

from __future__ import annotations

import argparse
import json

import torch

from tac_loco.envs import ManagerBasedRlEnv
from tac_loco.launch import physics_transform
from tac_loco.tasks.tac_loco import TacLocoTaskCfg, tac_loco_env_cfg
from tac_loco.utils.math import quat_apply

SETTLE_STEPS = 25
ANCHOR_OFFSET_M = 2.0
SPRING_STIFFNESS = 18.0


def main(argv: list[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--num-envs", type=int, default=32)
    parser.add_argument("--device", default="cpu")
    parser.add_argument("--steps", type=int, default=130, help="control steps after the pull starts")
    parser.add_argument("--physics", action="append", default=[], metavar="FIELD=VALUE",
                        help="a PhysicsCfg field (repeatable), e.g. iterations=10")
    args = parser.parse_args(argv)
    set_physics, physics_fields = physics_transform(args.physics)
    torch.manual_seed(0)
    task = TacLocoTaskCfg(num_envs=args.num_envs, trajectory_duration=(3.0, 3.0), pull_threshold=(100.0, 100.0),
                          gripper_static_friction=(0.8, 0.8), gripper_dynamic_friction=(0.8, 0.8))
    cfg = tac_loco_env_cfg(task)
    cfg.scene.device = args.device
    set_physics(cfg)
    env = ManagerBasedRlEnv(cfg)
    n, sim = env.num_envs, env.sim
    zeros = torch.zeros(n, env.num_actions, device=env.device)
    env.get_observations()
    pull = env.event_manager.get_term("object_pull")
    pull.stiffness[:] = 0.0
    for _ in range(SETTLE_STEPS):
        env.step(zeros)
    pull.stiffness[:] = SPRING_STIFFNESS
    ee_quat = sim.data.body_pose[:, sim.ee_body, 3:7]
    out_of_gripper = quat_apply(ee_quat, torch.tensor([1.0, 0.0, 0.0], device=env.device).expand(n, 3))
    pull.anchor[:] = sim.data.object_pose[:, :3] + out_of_gripper * ANCHOR_OFFSET_M

    tripped = torch.zeros(n, dtype=torch.bool, device=env.device)
    nonfinite_state = torch.zeros(n, dtype=torch.bool, device=env.device)
    fastest = torch.zeros(n, device=env.device)
    fastest_dof = torch.zeros(n, dtype=torch.long, device=env.device)
    check = sim.nonfinite_envs

    def recorded_check() -> torch.Tensor:
        """The check itself, recording each env's state at its first trip (before the reset) and the others' peak."""
        flags = check()
        q, qd = sim.generalized_state
        finite_qd = torch.isfinite(qd)
        finite_speed = torch.where(finite_qd, qd.abs(), 0.0)
        first = flags & ~tripped
        state_bad = ~(torch.isfinite(q).all(dim=1) & finite_qd.all(dim=1))
        speed, dof = finite_speed.max(dim=1)
        nonfinite_state.copy_(torch.where(first, state_bad, nonfinite_state))
        calm_so_far = ~(tripped | flags)
        fastest.copy_(torch.where(first, speed, torch.where(calm_so_far, torch.maximum(fastest, speed), fastest)))
        fastest_dof.copy_(torch.where(first, dof, fastest_dof))
        tripped.logical_or_(flags)
        return flags

    sim.nonfinite_envs = recorded_check
    for _ in range(args.steps):
        env.step(zeros)
    calm = ~tripped
    result = {
        "benchmark": "flung_object",
        "num_envs": n,
        "device": args.device,
        "physics": physics_fields,
        "iterations_cap": cfg.scene.physics.iterations,
        "max_joint_speed": cfg.scene.physics.max_joint_speed,
        "tripped": int(tripped.sum()),
        "tripped_with_nonfinite_state": int((tripped & nonfinite_state).sum()),
        "tripped_envs": {
            str(env_id): {
                "nonfinite_state": bool(nonfinite_state[env_id]),
                "fastest_finite_speed": round(float(fastest[env_id]), 1),
                "fastest_dof": int(fastest_dof[env_id]),
            }
            for env_id in tripped.nonzero().flatten().tolist()
        },
        "fastest_speed_of_the_others": round(float(fastest[calm].max()), 1) if bool(calm.any()) else None,
    }
    print(json.dumps(result), flush=True)
    return result


if __name__ == "__main__":
    main()
