"""Physics throughput of the robot-holding-object scene: one JSON line on stdout.

    python benchmarks/physics.py --num-envs 4096 --steps 500 --device cuda:0

``env_steps_per_s`` counts control steps (``decimation`` physics substeps each) times envs; ``physics_steps_per_s``
counts substeps times envs. The timed loop replays the captured graph with zero targets changes, as in training.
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
    args = parser.parse_args(argv)

    from tac_loco.sim import ObjectCfg, PhysicsCfg, SceneCfg, Simulation
    from tac_loco.tactile import TactileSensorCfg

    wp.config.log_level = wp.LOG_WARNING
    cfg = SceneCfg(
        num_envs=args.num_envs,
        device=args.device,
        physics=PhysicsCfg(use_graph=not args.no_graph),
        object=ObjectCfg(shape=args.object, size=_default_size(args.object)),
        tactile=TactileSensorCfg() if args.tactile else None,
    )
    start = time.perf_counter()
    sim = Simulation(cfg)
    wp.synchronize_device(args.device)
    build_s = time.perf_counter() - start

    start = time.perf_counter()
    sim.step()
    wp.synchronize_device(args.device)
    first_step_s = time.perf_counter() - start

    for _ in range(5):
        sim.step()
    wp.synchronize_device(args.device)
    start = time.perf_counter()
    for step in range(args.steps):
        sim.step()
        if step % max(args.steps // 10, 1) == 0:
            print(f"step {step}/{args.steps}", file=sys.stderr, flush=True)
    wp.synchronize_device(args.device)
    elapsed = time.perf_counter() - start

    result = {
        "benchmark": "physics",
        "device": args.device,
        "device_name": torch.cuda.get_device_name(args.device) if args.device.startswith("cuda") else "cpu",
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
    }
    print(json.dumps(result), flush=True)
    return result


def _default_size(shape: str) -> tuple[float, ...]:
    from tac_loco.sim.objects import DEFAULT_SIZES

    if shape not in DEFAULT_SIZES:
        raise SystemExit(f"--object {shape!r} is not a known shape; allowed: {sorted(DEFAULT_SIZES)}")
    return DEFAULT_SIZES[shape]


if __name__ == "__main__":
    main()
