"""Tactile sensor update time: one JSON line on stdout.

    python benchmarks/tactile.py --num-envs 4096 --device cuda:0 --shape cylinder --iters 200

Each env holds an upright object (30 mm across) between two facing pads pressed 1 mm in, with small per-env pose
jitter and randomised stiffness and offset, so most taxel threads do the full contact computation. ``update_ms`` is
the mean time of one ``TactileSensor.update`` (a replayed CUDA graph on cuda) after warm-up; ``normalized_ms`` that
of ``normalized()``.
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np
import torch
import trimesh
import warp as wp

RADIUS, HALF_HEIGHT, DEPTH = 0.015, 0.03, 1.0e-3
SIN45 = float(np.sin(np.pi / 4))


def main(argv: list[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--num-envs", type=int, default=1024)
    parser.add_argument("--device", default="cuda:0" if torch.cuda.is_available() else "cpu")
    parser.add_argument("--shape", default="cylinder", choices=["cylinder", "sphere", "box", "mesh"])
    parser.add_argument("--iters", type=int, default=100, help="timed updates")
    args = parser.parse_args(argv)

    wp.config.log_level = wp.LOG_WARNING  # keep stdout to the one JSON line
    wp.init()
    from tac_loco.tactile import SHAPES, TactileSensor, TactileSensorCfg

    n, device = args.num_envs, torch.device(args.device)
    gen = torch.Generator().manual_seed(0)
    # Pads face each other across the object: left at +y (its z axis along -y), right at -y; x along the fingers.
    gap = RADIUS - DEPTH
    pads = torch.tensor([[0, gap, 0, SIN45, 0, 0, SIN45], [0, -gap, 0, -SIN45, 0, 0, SIN45]]).repeat(n, 1, 1)
    obj = torch.tensor([0, 0, 0, 0, 0, 0, 1.0]).repeat(n, 1)
    obj[:, :3] += 2e-4 * torch.randn(n, 3, generator=gen)
    params = {"cylinder": [RADIUS, HALF_HEIGHT, 0, 0], "sphere": [RADIUS, 0, 0, 0],
              "box": [0.02, RADIUS, 0.02, 0], "mesh": [1, 1, 1, 0]}[args.shape]
    mesh = None
    if args.shape == "mesh":
        m = trimesh.creation.cylinder(radius=RADIUS, height=2 * HALF_HEIGHT, sections=128)
        mesh = wp.Mesh(
            points=wp.array(m.vertices.astype(np.float32), dtype=wp.vec3, device=args.device),
            indices=wp.array(m.faces.astype(np.int32).reshape(-1), dtype=wp.int32, device=args.device),
        )
    inputs = {
        "sensor_poses": pads.to(device),
        "sensor_vels": (0.01 * torch.randn(n, 2, 6, generator=gen)).to(device),
        "object_pose": obj.to(device),
        "object_vel": (0.01 * torch.randn(n, 6, generator=gen)).to(device),
        "shape_ids": torch.full((n,), SHAPES[args.shape], dtype=torch.int32, device=device),
        "shape_params": torch.tensor(params, dtype=torch.float32).repeat(n, 1).to(device),
        "mesh_ids": torch.zeros(n, dtype=torch.int32, device=device),
    }
    sensor = TactileSensor(TactileSensorCfg(), n, device, meshes=[mesh] if mesh else [])
    sensor.randomize(generator=torch.Generator(device).manual_seed(0))
    sensor.update(**inputs)  # compiles the kernel
    wp.synchronize_device(args.device)

    graph = device.type == "cuda"
    if graph:
        with wp.ScopedCapture(device=args.device) as capture:
            sensor.update(**inputs)

    def step() -> None:
        if graph:
            wp.capture_launch(capture.graph)
        else:
            sensor.update(**inputs)

    def mean_ms(fn, iters: int) -> float:
        for _ in range(min(10, iters)):
            fn()
        wp.synchronize_device(args.device)
        start = time.perf_counter()
        for _ in range(iters):
            fn()
        wp.synchronize_device(args.device)
        return 1e3 * (time.perf_counter() - start) / iters

    update_ms = mean_ms(step, args.iters)
    normalized_ms = mean_ms(sensor.normalized, args.iters)
    result = {
        "benchmark": "tactile",
        "device": args.device,
        "device_name": torch.cuda.get_device_name(device) if graph else "cpu",
        "num_envs": n,
        "shape": args.shape,
        "iters": args.iters,
        "graph": graph,
        "update_ms": round(update_ms, 4),
        "normalized_ms": round(normalized_ms, 4),
        "taxels_per_s": round(n * 768 / (update_ms * 1e-3), 1),
        "contact_fraction": round(float((sensor.forces > 0).float().mean()), 4),
    }
    print(json.dumps(result), flush=True)
    return result


if __name__ == "__main__":
    main()
