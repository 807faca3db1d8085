"""Where the time of one control step goes: the top GPU kernels and their share, one JSON line on stdout.

    python benchmarks/physics_profile.py --num-envs 4096 --device cuda:0 --steps 20
    python benchmarks/physics_profile.py --env --num-envs 4096 --device cuda:0 --steps 20 [--cuda-graph]
        [--compile-managers | --env-physics | --graph-managers]
    python benchmarks/physics_profile.py --rollout --num-envs 4096 --device cuda:0 --steps 5
    python benchmarks/physics_profile.py --conditional-probe 10 --device cuda:0 --steps 20

The tactile task's scene (Go2 + WidowX 250s + object, 100 Hz taxel update) is built, its control step captured as
one CUDA graph and replayed ``--steps`` times under PyTorch's profiler (CUPTI sees the kernels inside the graph);
kernels are grouped by name (Warp's module hash suffix dropped). When the profiler records no kernels (a CUPTI
without graph tracing), the step is run eagerly once under Warp's activity timer instead (``source`` says which).

``--env`` profiles the whole env step of ``--task`` instead (managers and physics), eagerly or, with
``--cuda-graph``, replayed as one captured graph (``tac_loco.utils.cuda_graph``). ``kernel_ms_per_step`` against
``step_ms`` tells whether the GPU is busy all step (the managers' cost is their kernels' run time) or waits for the
host (their launches); ``warp_kernel_ms_per_step`` and ``torch_kernel_ms_per_step`` split the kernel time into the
simulation's Warp kernels (named with Warp's module hash) and the managers' and policy-side torch kernels.
``--compile-managers`` profiles the env step with ``env.compile_managers`` (TorchInductor's kernels for the
termination, reward and observation managers; compiled in the warm-up steps), to tell where their time goes.
``--graph-managers`` profiles the env step with ``env.graph_managers``: the physics as the simulation's own Warp
graph, then the managers replayed as one CUDA graph (captured in the warm-up steps).

``--env --env-physics`` profiles the physics step alone (``sim.step()``, the Warp graph) of the env's simulation
after 20 env steps: the same kernels as the physics alone, in the contacts of a standing robot holding its object
rather than a fresh scene's, the physics that ``benchmarks/env.py``'s ``physics_env_steps_per_s`` times.

``--rollout`` profiles what training collects: the runner's captured rollout of ``--task`` (``train.cuda_graph``:
each env step with the actor's and critics' forward passes and the rollout storage), replayed ``--steps`` times;
every per-step figure is per env step (a replay holds ``env_steps_per_replay`` of them), so its
``torch_kernel_ms_per_step`` against ``--env --cuda-graph``'s tells what the policy side adds to the env step.

Every profile also says how long the GPU sat idle within the profiled steps (``idle_ms_per_step`` beside
``busy_ms_per_step``), which activities it waited for (``idle_before``), and how many copies and memsets the steps
hold: kernel time alone does not tell why a replayed step takes longer than its kernels. The idle time is also split
by what the GPU waited to run: ``idle_before_warp_ms_per_step`` ahead of Warp kernels (the physics and the tactile
model), ``idle_before_other_ms_per_step`` ahead of the rest (the managers' and the policy's torch kernels, copies,
memsets); on an eager env step the second holds the GPU's waits for the host's launches of the managers' ops.
``--trace PATH`` writes the profiled steps as a Chrome trace too, for a look at the timeline.

``--conditional-probe N`` profiles no simulation but a graph that runs one tiny kernel N times in a
``wp.capture_while`` loop, the conditional node MuJoCo Warp runs its solver iterations in, and reports how many of
those launches the profiler recorded (``loop_body_launches_per_step``) against how many ran, by the body's own
counter (``loop_body_runs_per_step``, which should equal ``loop_iterations``): whether the kernels inside such a
node appear in these profiles once per iteration, or fewer times, the rest showing only as idle time.
"""

from __future__ import annotations

import argparse
import collections
import json
import re
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import torch
import warp as wp

from tac_loco.inspect import stdout_to_stderr

WARP_HASH = re.compile(r"_[0-9a-f]{7,}$")
WARP_KERNEL = re.compile(r"_[0-9a-f]{7,}_cuda_kernel_(forward|backward)")
"""How CUDA names a Warp kernel (``<name>_<module hash>_cuda_kernel_forward``); every other kernel is torch's."""


def _kernel_name(name: str) -> str:
    return WARP_HASH.sub("", WARP_KERNEL.sub("", name.split("(")[0]))


@wp.kernel
def _loop_start(remaining: wp.array[wp.int32], iterations: int):
    remaining[0] = iterations


@wp.kernel
def _loop_body(remaining: wp.array[wp.int32], launches: wp.array[wp.int32]):
    remaining[0] = remaining[0] - 1
    launches[0] = launches[0] + 1


@dataclass(frozen=True)
class ConditionalLoop:
    """A captured graph that sets a counter to the loop's length and runs ``_loop_body`` until it reaches 0 inside
    ``wp.capture_while``; calling it replays the graph. It holds the two buffers the graph's nodes use, since a Warp
    graph keeps its modules alive but not its arrays: freed, their memory goes back to the pool, which may unmap it."""

    graph: wp.Graph
    remaining: wp.array
    launches: wp.array
    """(1,) count of body runs, accumulated over the replays."""

    def __call__(self) -> None:
        wp.capture_launch(self.graph)


def conditional_loop_graph(device: str, iterations: int) -> ConditionalLoop:
    """The probe's loop of ``iterations`` body kernels a replay, captured on ``device``."""
    remaining = wp.zeros(1, dtype=wp.int32, device=device)
    launches = wp.zeros(1, dtype=wp.int32, device=device)

    def body() -> None:
        wp.launch(_loop_body, dim=1, inputs=[remaining, launches], device=device)

    with wp.ScopedCapture(device=device) as capture:
        wp.launch(_loop_start, dim=1, inputs=[remaining, iterations], device=device)
        wp.capture_while(remaining, while_body=body)
    return ConditionalLoop(capture.graph, remaining, launches)


def loop_body_runs(step: object) -> int:
    """How many times the probe's loop body has run so far, read from its counter (0 for any other step): set
    beside the profiler's count of ``_loop_body`` launches, it tells whether the profiler sees every iteration."""
    if not isinstance(step, ConditionalLoop):
        return 0
    wp.synchronize_device(step.launches.device)
    return int(step.launches.numpy()[0])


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


def timeline(activities: list[tuple[str, float, float]], steps: int, top: int, warp_names: frozenset[str]) -> dict:
    """What the GPU did and did not do over ``steps`` env steps, from its activities ``(name, start_us, end_us)``
    (kernels, copies, memsets; any order, any stream); ``warp_names`` are the activities that are Warp kernels.

    ``busy_ms_per_step`` is the union of the activities' spans, ``idle_ms_per_step`` the time between the first
    start and the last end that no activity covers: on a replayed graph, the GPU waiting between dependent nodes.
    Each idle stretch is charged to the activity that starts after it (what the GPU waited to run), grouped by name
    in ``idle_before``, largest first, and summed ahead of Warp kernels and ahead of the rest
    (``idle_before_warp_ms_per_step``, ``idle_before_other_ms_per_step``); ``copies_per_step`` and
    ``memsets_per_step`` count the non-kernel nodes."""
    spans = sorted((start, end, name) for name, start, end in activities)
    idle_before: dict[str, float] = collections.defaultdict(float)
    idle_count: dict[str, int] = collections.Counter()
    busy = idle = 0.0
    covered_to = spans[0][0] if spans else 0.0
    for start, end, name in spans:
        if start > covered_to:
            idle += start - covered_to
            idle_before[name] += start - covered_to
            idle_count[name] += 1
        busy += max(0.0, end - max(start, covered_to))
        covered_to = max(covered_to, end)
    warp_idle = sum(us for name, us in idle_before.items() if name in warp_names)
    kinds = collections.Counter(
        "copy" if "memcpy" in name.lower() else "memset" if "memset" in name.lower() else "kernel"
        for name, _, _ in activities
    )
    return {
        "busy_ms_per_step": round(busy / steps / 1e3, 3),
        "idle_ms_per_step": round(idle / steps / 1e3, 3),
        "idle_before_warp_ms_per_step": round(warp_idle / steps / 1e3, 3),
        "idle_before_other_ms_per_step": round((idle - warp_idle) / steps / 1e3, 3),
        "copies_per_step": round(kinds["copy"] / steps, 1),
        "memsets_per_step": round(kinds["memset"] / steps, 1),
        "idle_before": [
            {
                "activity": name,
                "idle_us_per_step": round(us / steps, 2),
                "waits_per_step": round(idle_count[name] / steps, 2),
            }
            for name, us in sorted(idle_before.items(), key=lambda item: -item[1])[:top]
        ],
    }


def _profile_graph(
    step: Callable[[], object], steps: int, trace: str | None = None
) -> tuple[dict[str, float], dict[str, int], float, list[tuple[str, float, float]], frozenset[str]]:
    """Kernel time (us) and launches by kernel name over ``steps`` calls of ``step``, the Warp kernels' time,
    every GPU activity as ``(name, start_us, end_us)`` and the names of the Warp kernels among them (for
    ``timeline``); ``trace`` also writes a Chrome trace."""
    from torch.profiler import ProfilerActivity, profile

    durations: dict[str, float] = collections.defaultdict(float)
    counts: dict[str, int] = collections.Counter()
    warp_us = 0.0
    activities: list[tuple[str, float, float]] = []
    warp_names: set[str] = set()
    with profile(activities=[ProfilerActivity.CUDA]) as profiler:
        for _ in range(steps):
            step()
        torch.cuda.synchronize()
    if trace:
        profiler.export_chrome_trace(trace)
    for event in profiler.events():
        if event.device_type != torch.autograd.DeviceType.CUDA or not event.name:
            continue
        name = _kernel_name(event.name)
        activities.append((name, event.time_range.start, event.time_range.end))
        if "memcpy" not in event.name.lower():
            durations[name] += event.device_time
            counts[name] += 1
            if WARP_KERNEL.search(event.name) or WARP_HASH.search(event.name.split("(")[0]):
                warp_us += event.device_time
                warp_names.add(name)
    return durations, counts, warp_us, activities, frozenset(warp_names)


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
    parser.add_argument("--env", action="store_true", help="profile the env step of --task, not the physics alone")
    parser.add_argument("--task", default="TacLoco-Go2-WX250s-Tactile-v0")
    parser.add_argument("--cuda-graph", action="store_true", help="with --env: replay the env step as one graph")
    parser.add_argument("--rollout", action="store_true", help="profile the training rollout of --task (captured)")
    parser.add_argument(
        "--compile-managers", action="store_true", help="with --env: the env step with env.compile_managers"
    )
    parser.add_argument(
        "--env-physics",
        action="store_true",
        help="with --env: the physics step alone of the env's simulation after warm-up env steps (its contacts)",
    )
    parser.add_argument(
        "--graph-managers",
        action="store_true",
        help="with --env: the env step with env.graph_managers (the managers replayed as one CUDA graph)",
    )
    parser.add_argument("--trace", help="also write the profiled steps as a Chrome trace (JSON) to this path")
    parser.add_argument("--conditional-probe", type=int, default=0, metavar="N",
                        help="profile a capture_while loop of N tiny kernels instead of a simulation")
    args = parser.parse_args(argv)
    if not args.device.startswith("cuda"):
        raise SystemExit("--device must be a CUDA device: the profile reads GPU kernel times")
    if args.conditional_probe and (args.conditional_probe < 1 or args.env or args.rollout):
        parser.error("--conditional-probe N profiles a loop of N >= 1 kernels alone: pass it without --env and "
                     "--rollout")
    if args.cuda_graph and not args.env:
        parser.error("--cuda-graph profiles the env step: pass --env too (the physics alone is always a graph)")
    if args.rollout and (args.env or args.cuda_graph):
        parser.error("--rollout profiles the captured training rollout: pass it without --env and --cuda-graph")
    if args.compile_managers and not args.env:
        parser.error("--compile-managers profiles the env step: pass --env too")
    if args.env_physics and (not args.env or args.cuda_graph or args.compile_managers):
        parser.error("--env-physics profiles the env's physics step: pass --env, without --cuda-graph and "
                     "--compile-managers")
    if args.graph_managers and (not args.env or args.cuda_graph or args.env_physics):
        parser.error("--graph-managers profiles the env step with its managers' graph: pass --env, without "
                     "--cuda-graph and --env-physics")

    with stdout_to_stderr():
        wp.config.log_level = wp.LOG_WARNING
        builder = (_probe_step if args.conditional_probe else _rollout_step if args.rollout
                   else _env_step if args.env else _physics_step)
        sim, step, name, env_steps_per_call = builder(args)
        for _ in range(10):
            step()
        torch.cuda.synchronize()
        start = time.perf_counter()
        for _ in range(args.steps):
            step()
        torch.cuda.synchronize()
        step_ms = (time.perf_counter() - start) / (args.steps * env_steps_per_call) * 1e3
        body_runs_before = loop_body_runs(step)
        durations, counts, warp_us, activities, warp_names = _profile_graph(step, args.steps, args.trace)
        body_runs_profiled = loop_body_runs(step) - body_runs_before
        source, steps = f"torch.profiler over {name}", args.steps * env_steps_per_call
        if not durations and not (args.env or args.rollout or args.conditional_probe):
            durations, counts = _profile_eager(sim)
            source, steps, warp_us = "warp activity timer over one eager step", 1, sum(durations.values())
    kernel_ms = sum(durations.values()) / steps / 1e3
    result = {
        "benchmark": "conditional_probe" if args.conditional_probe else "rollout_profile" if args.rollout
        else "env_physics_profile" if args.env_physics else "env_profile" if args.env else "physics_profile",
        "device_name": torch.cuda.get_device_name(args.device),
        "num_envs": args.num_envs,
        "task": args.task if args.env or args.rollout else None,
        "cuda_graph": args.cuda_graph or args.rollout,
        "compile_managers": args.compile_managers,
        "graph_managers": args.graph_managers,
        "env_steps_per_replay": env_steps_per_call,
        "source": source,
        "step_ms": round(step_ms, 3),
        "kernel_ms_per_step": round(kernel_ms, 3),
        "warp_kernel_ms_per_step": round(warp_us / steps / 1e3, 3),
        "torch_kernel_ms_per_step": round(kernel_ms - warp_us / steps / 1e3, 3),
        "kernels_per_step": round(sum(counts.values()) / steps, 1),
        "top": _table(durations, counts, steps, args.top),
        **timeline(activities, steps, args.top, warp_names),
    }
    if args.conditional_probe:
        result["loop_iterations"] = args.conditional_probe
        result["loop_body_launches_per_step"] = round(counts.get("_loop_body", 0) / steps, 2)
        result["loop_body_runs_per_step"] = round(body_runs_profiled / steps, 2)
    print(json.dumps(result), flush=True)
    print(f"physics profile: {kernel_ms:.2f} ms of kernels per step", file=sys.stderr)
    return result


def _probe_step(args: argparse.Namespace) -> tuple[Any, Callable[[], object], str, int]:
    loop = conditional_loop_graph(args.device, args.conditional_probe)
    return None, loop, f"graph replays of a capture_while loop of {args.conditional_probe} kernels", 1


def _physics_step(args: argparse.Namespace) -> tuple[Any, Callable[[], object], str, int]:
    """(simulation, its step, what the profile runs, env steps per call) of the tactile task's scene."""
    from tac_loco.robots.entities import go2_wx250s_scene_cfg
    from tac_loco.sim import Simulation

    sim = Simulation(go2_wx250s_scene_cfg(num_envs=args.num_envs, device=args.device))
    return sim, sim.step, "graph replays of the physics step", 1


def _env_step(args: argparse.Namespace) -> tuple[Any, Callable[[], object], str, int]:
    """(simulation, the env step of ``args.task`` with fixed random actions, eager, with the managers' graph or
    replayed after 3 eager warm-up steps, its managers compiled or not, what the profile runs, env steps per
    call)."""
    from tac_loco.envs.compiled_managers import compile_managers
    from tac_loco.launch import make_task_env
    from tac_loco.utils.cuda_graph import CapturedGraph

    env = make_task_env(args.task, args.num_envs, args.device, seed=0)
    if args.compile_managers:
        compile_managers(env)
    actions = 0.3 * torch.randn(args.num_envs, env.num_actions, device=args.device)
    if args.env_physics:
        for _ in range(20):
            env.step(actions)
        return env.sim, env.sim.step, "graph replays of the env's physics step (after 20 env steps)", 1
    if args.graph_managers:
        env.graph_managers = True  # captured within main's warm-up steps
        return env.sim, lambda: env.step(actions), "env steps with the managers' graph", 1
    if not args.cuda_graph:
        return env.sim, lambda: env.step(actions), "eager env steps", 1
    for _ in range(3):
        env.step(actions)
    graph = CapturedGraph(lambda: env.step(actions), args.device, env.graph_state_roots)
    return env.sim, graph, "graph replays of the env step", 1


def _rollout_step(args: argparse.Namespace) -> tuple[Any, Callable[[], object], str, int]:
    """(simulation, the runner's captured rollout of ``args.task`` after two training iterations (an eager rollout,
    then the capture), what the profile runs, env steps per replay). Replays only collect: the storage is
    overwritten in place, and no update runs between them."""
    from tac_loco.envs import rl_cfg
    from tac_loco.launch import make_task_env
    from tac_loco.rl.runner import TacLocoRunner

    env = make_task_env(args.task, args.num_envs, args.device, seed=0)
    train_cfg = rl_cfg(args.task)(env.cfg, logger="tensorboard", cuda_graph=True)
    runner = TacLocoRunner(env, train_cfg, log_dir=None, device=args.device, run_config={})
    runner.learn(2)
    graph = list(runner.rollout_graphs.values())[-1]
    steps = train_cfg["num_steps_per_env"]
    return env.sim, graph, f"graph replays of the training rollout ({steps} env steps each)", steps


if __name__ == "__main__":
    main()
