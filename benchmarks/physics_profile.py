"""Where the time of one captured control step goes: the top GPU kernels and their share, one JSON line on stdout.

    python benchmarks/physics_profile.py --num-envs 4096 --device cuda:0 --steps 20

The tactile task's scene (Go2 + WidowX 250s + object, 100 Hz taxel update) is built, its control step captured as
one CUDA graph and replayed ``--steps`` times under PyTorch's profiler (CUPTI sees the kernels inside the graph);
kernels are grouped by name (Warp's module hash suffix dropped). When the profiler records no kernels (a CUPTI
without graph tracing), the step is run eagerly once under Warp's activity timer instead (``source`` says which).
"""

from __future__ import annotations

import argparse
import collections
import json
import re
import sys
import time

import torch
import warp as wp

from tac_loco.inspect import stdout_to_stderr

WARP_HASH = re.compile(r"_[0-9a-f]{7,}$")


def _kernel_name(name: str) -> str:
    return WARP_HASH.sub("", name.split("(")[0])


def _table(durations_us: dict[str, float], counts: dict[str, int], steps: int, top: int) -> list[dict]:
    total = sum(durations_us.values())
    rows = sorted(durations_us.items(), key=lambda item: -item[1])[:top]
    return [
        {
            "kernel": name,
            "share": round(us / total, 4),
            "us_per_step": round(us / steps, 2),
            "launches_per_step": round(counts[name] / steps, 2),
        }
        for name, us in rows
    ]


def _profile_graph(sim, steps: int) -> tuple[dict[str, float], dict[str, int]]:
    from torch.profiler import ProfilerActivity, profile

    durations: dict[str, float] = collections.defaultdict(float)
    counts: dict[str, int] = collections.Counter()
    with profile(activities=[ProfilerActivity.CUDA]) as profiler:
        for _ in range(steps):
            sim.step()
        torch.cuda.synchronize()
    for event in profiler.events():
        if event.device_type == torch.autograd.DeviceType.CUDA and event.name and "memcpy" not in event.name.lower():
            name = _kernel_name(event.name)
            durations[name] += event.device_time
            counts[name] += 1
    return durations, counts


def _profile_eager(sim) -> tuple[dict[str, float], dict[str, int]]:
    durations: dict[str, float] = collections.defaultdict(float)
    counts: dict[str, int] = collections.Counter()
    wp.timing_begin(cuda_filter=wp.TIMING_KERNEL)
    sim._simulate()
    for result in wp.timing_end():
        name = _kernel_name(result.name)
        durations[name] += 1000.0 * result.elapsed
        counts[name] += 1
    return durations, counts


def main(argv: list[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--num-envs", type=int, default=4096)
    parser.add_argument("--device", default="cuda:0")
    parser.add_argument("--steps", type=int, default=20, help="profiled graph replays")
    parser.add_argument("--top", type=int, default=15)
    args = parser.parse_args(argv)
    if not args.device.startswith("cuda"):
        raise SystemExit("--device must be a CUDA device: the profile reads GPU kernel times")

    from tac_loco.robots.entities import go2_wx250s_scene_cfg
    from tac_loco.sim import Simulation

    with stdout_to_stderr():
        wp.config.log_level = wp.LOG_WARNING
        sim = Simulation(go2_wx250s_scene_cfg(num_envs=args.num_envs, device=args.device))
        for _ in range(10):
            sim.step()
        torch.cuda.synchronize()
        start = time.perf_counter()
        for _ in range(args.steps):
            sim.step()
        torch.cuda.synchronize()
        step_ms = (time.perf_counter() - start) / args.steps * 1e3
        durations, counts = _profile_graph(sim, args.steps)
        source, steps = "torch.profiler over graph replays", args.steps
        if not durations:
            durations, counts = _profile_eager(sim)
            source, steps = "warp activity timer over one eager step", 1
    kernel_ms = sum(durations.values()) / steps / 1e3
    result = {
        "benchmark": "physics_profile",
        "device_name": torch.cuda.get_device_name(args.device),
        "num_envs": args.num_envs,
        "source": source,
        "step_ms": round(step_ms, 3),
        "kernel_ms_per_step": round(kernel_ms, 3),
        "kernels_per_step": round(sum(counts.values()) / steps, 1),
        "top": _table(durations, counts, steps, args.top),
    }
    print(json.dumps(result), flush=True)
    print(f"physics profile: {kernel_ms:.2f} ms of kernels per step", file=sys.stderr)
    return result


if __name__ == "__main__":
    main()
