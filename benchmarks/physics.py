"""Physics throughput of the robot-holding-object scene: one JSON line on stdout.

    python benchmarks/physics.py --num-envs 4096 --steps 500 --device cuda:0

``env_steps_per_s`` counts control steps (``decimation`` physics substeps each) times envs; ``physics_steps_per_s``
counts substeps times envs. The timed loop replays the captured graph with zero targets changes, as in training.

Option sweeps: ``--physics FIELD=VALUE`` sets a ``PhysicsCfg`` field, ``--solver-option KEY=VALUE`` passes a further
``SolverMuJoCo`` keyword, ``--mjw-option KEY=VALUE`` sets a MuJoCo Warp ``opt`` field after the solver is built
(values are parsed as JSON, else kept as strings). ``grasp_drift_mm`` (the largest change of the object-to-EE
distance over the timed steps) and ``held_fraction`` (envs whose object stays within 5 cm of the EE) tell whether
an option still holds the grasp; ``gpu_memory_gb`` is the peak of torch's and Warp's allocations.
"""

from __future__ import annotations

import argparse
import json
import sys
import time

import torch
import warp as wp


def main(argv: list[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--num-envs", type=int, default=4)
    parser.add_argument("--steps", type=int, default=100, help="timed control steps")
    parser.add_argument("--device", default="cuda:0" if torch.cuda.is_available() else "cpu")
    parser.add_argument("--object", default="cylinder", help="object shape")
    parser.add_argument("--no-graph", action="store_true", help="launch kernels one by one instead of a graph")
    parser.add_argument("--tactile", action="store_true", help="include the 100 Hz taxel update in the step")
    parser.add_argument("--physics", action="append", default=[], metavar="FIELD=VALUE", help="PhysicsCfg field")
    parser.add_argument("--solver-option", action="append", default=[], metavar="KEY=VALUE", help="SolverMuJoCo kwarg")
    parser.add_argument("--mjw-option", action="append", default=[], metavar="KEY=VALUE", help="mjw_model.opt field")
    args = parser.parse_args(argv)

    from tac_loco.inspect import device_name
    from tac_loco.robots.entities import go2_wx250s_scene_cfg
    from tac_loco.sim import ObjectCfg, PhysicsCfg, Simulation
    from tac_loco.utils.assignments import assign_fields, parse_assignment

    wp.config.log_level = wp.LOG_WARNING
    physics = PhysicsCfg(use_graph=not args.no_graph)
    try:
        physics_fields = assign_fields(physics, args.physics, "--physics")
        physics.solver_options = dict(map(parse_assignment, args.solver_option))
        mjw_options = dict(map(parse_assignment, args.mjw_option))
    except ValueError as error:
        raise SystemExit(str(error)) from error
    cfg = go2_wx250s_scene_cfg(
        tactile=args.tactile,
        num_envs=args.num_envs,
        device=args.device,
        physics=physics,
        object=ObjectCfg(shape=args.object, size=_default_size(args.object)),
    )
    start = time.perf_counter()
    sim = Simulation(cfg)
    for key, value in mjw_options.items():
        if not hasattr(sim.solver.mjw_model.opt, key):
            raise SystemExit(f"--mjw-option {key!r} is not a field of mujoco_warp's Option")
        setattr(sim.solver.mjw_model.opt, key, value)
    wp.synchronize_device(args.device)
    build_s = time.perf_counter() - start

    start = time.perf_counter()
    sim.step()
    wp.synchronize_device(args.device)
    first_step_s = time.perf_counter() - start

    for _ in range(5):
        sim.step()
    wp.synchronize_device(args.device)
    grasp_distance = _grasp_distance(sim)
    start = time.perf_counter()
    for step in range(args.steps):
        sim.step()
        if step % max(args.steps // 10, 1) == 0:
            print(f"step {step}/{args.steps}", file=sys.stderr, flush=True)
    wp.synchronize_device(args.device)
    elapsed = time.perf_counter() - start
    final_distance = _grasp_distance(sim)

    result = {
        "benchmark": "physics",
        "device": args.device,
        "device_name": device_name(args.device),
        "num_envs": args.num_envs,
        "steps": args.steps,
        "decimation": sim.decimation,
        "graph": not args.no_graph,
        "object": args.object,
        "tactile": args.tactile,
        "build_s": round(build_s, 3),
        "first_step_s": round(first_step_s, 3),
        "env_steps_per_s": round(args.num_envs * args.steps / elapsed, 1),
        "physics_steps_per_s": round(args.num_envs * args.steps * sim.decimation / elapsed, 1),
        "nonfinite_envs": int(sim.nonfinite_envs().sum()),
        "grasp_drift_mm": round(1000.0 * float((final_distance - grasp_distance).abs().max()), 3),
        "held_fraction": round(float((final_distance < 0.05).float().mean()), 4),
        "gpu_memory_gb": _gpu_memory_gb(args.device),
        "physics": physics_fields,
        "solver_options": physics.solver_options,
        "mjw_options": mjw_options,
    }
    print(json.dumps(result), flush=True)
    return result


def _grasp_distance(sim) -> torch.Tensor:
    """(N,) distance between the object and the end-effector body (m)."""
    return (sim.data.object_pose[:, :3] - sim.data.body_pose[:, sim.ee_body, :3]).norm(dim=1)


def _gpu_memory_gb(device: str) -> float | None:
    if not device.startswith("cuda"):
        return None
    free, total = torch.cuda.mem_get_info(device)
    return round((total - free) / 2**30, 3)


def _default_size(shape: str) -> tuple[float, ...]:
    from tac_loco.sim.object_cfg import DEFAULT_SIZES

    if shape not in DEFAULT_SIZES:
        raise SystemExit(f"--object {shape!r} is not a known shape; allowed: {sorted(DEFAULT_SIZES)}")
    return DEFAULT_SIZES[shape]


if __name__ == "__main__":
    main()
