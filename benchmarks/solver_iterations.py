"""How many constraint-solver iterations the worlds of a task's env take while a policy drives it: one JSON line.

    python benchmarks/solver_iterations.py --num-envs 4096 --device cuda:0 --steps 200
    python benchmarks/solver_iterations.py --num-envs 4096 --device cuda:0 --physics iterations=5

Why: on CUDA, MuJoCo Warp runs the solver's iterations inside one ``wp.capture_while`` graph node that loops until
the last world has converged or the cap (``PhysicsCfg.iterations``) is reached, so every world pays for the slowest
one. A resting scene (``benchmarks/physics.py``) converges in a few iterations; a held object, pulled and pushed,
under a walking robot need not. The kernel profile of the env's physics step (``physics_profile.py --env
--env-physics``) has no kernel of the solver's line search among its 15 largest and charges 4.7 of its 12.0 ms to
GPU time with no kernel, ahead of MuJoCo Warp's ``mul_m`` (H200, 4096 envs, docs/benchmarks.md): our reading is
that this is the loop, whose kernels the profile does not record (``physics_profile.py --conditional-probe`` tests
it). This benchmark counts the loop from MuJoCo Warp's own per-world
``solver_niter``, read after each control step (the last of its ``decimation`` physics substeps).

``niter_quantiles`` are over all (step, world) samples, ``niter_histogram[k]`` the share of them that took k
iterations and ``at_cap_fraction`` the share that hit the cap. ``loop_iterations_mean`` is the mean over steps of
the largest count of any world (the trip count of the GPU loop at this env count), ``loop_at_cap_fraction`` the
share of steps where that was the cap. ``env_steps_per_s`` times the same eager ``env.step`` loop (the physics
replayed as its CUDA graph on a GPU), ``held_fraction`` is the share of envs that have not lost their object in
their running episode and ``mean_grasp_force_n`` the mean over envs of that episode's mean pad force (N): with
``--physics`` these tell whether a lower cap buys speed without losing the grasp.
"""

from __future__ import annotations

import argparse
import json
import time

import torch
import warp as wp

import tac_loco.tasks  # noqa: F401  (registers the task ids)
from tac_loco.inspect import device_name, stdout_to_stderr
from tac_loco.launch import make_task_env, physics_transform
from tac_loco.policies import make_policy
from tac_loco.tasks import TASK_IDS

QUANTILES = (0.5, 0.9, 0.99)


def main(argv: list[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--task", default=TASK_IDS["tactile"])
    parser.add_argument("--num-envs", type=int, default=4)
    parser.add_argument("--steps", type=int, default=100, help="control steps counted, after --warmup")
    parser.add_argument("--warmup", type=int, default=20, help="control steps before counting (the grasp settles)")
    parser.add_argument("--device", default="cuda:0" if torch.cuda.is_available() else "cpu")
    parser.add_argument("--policy", default="policies/tac_loco/policy.pt", help="zero, random or a policy file")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--physics", action="append", default=[], metavar="FIELD=VALUE", help="PhysicsCfg field")
    args = parser.parse_args(argv)
    if args.steps < 1 or args.warmup < 0:
        parser.error(f"--steps must be >= 1 and --warmup >= 0 (got {args.steps}, {args.warmup})")

    try:
        set_physics, physics_fields = physics_transform(args.physics)
    except ValueError as error:
        parser.error(str(error))

    wp.config.log_level = wp.LOG_WARNING
    with stdout_to_stderr():
        env = make_task_env(args.task, args.num_envs, args.device, seed=args.seed, cfg_transform=set_physics)
    policy = make_policy("--policy", args.policy, env)
    data, physics = env.sim.solver.mjw_data, env.cfg.scene.physics
    monitor = env.termination_manager.get_term("object_lost")  # the GraspMonitor: loss latch and grasp force

    niters = []
    with torch.inference_mode():
        obs = env.get_observations()
        for _ in range(args.warmup):
            obs, _, _, _ = env.step(policy(obs))
        wp.synchronize_device(args.device)
        start = time.perf_counter()
        for _ in range(args.steps):
            obs, _, _, _ = env.step(policy(obs))
            niters.append(wp.to_torch(data.solver_niter).clone())
        wp.synchronize_device(args.device)
        elapsed = time.perf_counter() - start
    counts = torch.stack(niters).float()  # (steps, num_envs)
    grasp = monitor.episode_metrics()
    loop = counts.amax(dim=1)
    result = {
        "benchmark": "solver_iterations",
        "task": args.task,
        "device": args.device,
        "device_name": device_name(args.device),
        "num_envs": args.num_envs,
        "steps": args.steps,
        "policy": args.policy,
        "physics": physics_fields,
        "iterations_cap": physics.iterations,
        "ls_iterations_cap": physics.ls_iterations,
        "niter_mean": round(counts.mean().item(), 3),
        "niter_quantiles": {f"p{round(q * 100)}": torch.quantile(counts, q).item() for q in QUANTILES},
        "niter_max": counts.max().item(),
        "niter_histogram": (torch.bincount(counts.flatten().long(), minlength=physics.iterations + 1).float()
                            / counts.numel()).round(decimals=4).tolist(),
        "at_cap_fraction": round((counts >= physics.iterations).float().mean().item(), 4),
        "loop_iterations_mean": round(loop.mean().item(), 3),
        "loop_at_cap_fraction": round((loop >= physics.iterations).float().mean().item(), 4),
        "env_steps_per_s": round(args.num_envs * args.steps / elapsed, 1),
        "held_fraction": round((~monitor.lost).float().mean().item(), 4),
        "mean_grasp_force_n": round(grasp["mean_grasp_force"].mean().item(), 3),
    }
    print(json.dumps(result), flush=True)
    return result


if __name__ == "__main__":
    main()
