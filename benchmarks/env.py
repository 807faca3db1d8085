"""Throughput of the full env step against physics alone: one JSON line on stdout.

    python benchmarks/env.py --num-envs 4096 --device cuda:0 --steps 500

``env_steps_per_s`` times ``env.step`` (actions, ``sim.step()``, terminations, rewards, resets, commands, events,
observations); ``physics_env_steps_per_s`` times ``sim.step()`` alone on the same simulation. Both count control
steps times envs. ``manager_overhead`` is the extra time per step the managers add, as a fraction of physics.
On CUDA, ``host_syncs`` lists the source lines where one env step made the host wait for the GPU, with how often each
did: PyTorch's sync debug mode catches torch's reads, and Warp's (``wp.array.numpy``, ``wp.synchronize*``) are
counted at their caller. Each one stops the host from queueing work ahead of the GPU; the env step should have none.
``torch_ops_per_step`` counts the torch ops one env step dispatches that launch a kernel (views and bare allocations
left out), on the masked reset path that CUDA always takes: on the GPU the managers' time grows with this count
(4.3-4.7 us an op on an H100 at 4096 envs, docs/benchmarks.md), so it is measured on the CPU too.
``host_ms_per_step`` and ``synced_ms_per_step`` time single eager steps, each from a drained queue: until the call
returns (the host's launches) and until the GPU has run them (medians). Close together, the host's launches set the
step's pace and a graph of the launches should pay; far apart, the GPU's work does. With ``--graph-managers`` the
same pair is reported for that step (``managers_graph_host_ms_per_step``, ``managers_graph_synced_ms_per_step``).
``physics_in_env_ms_per_step`` times the physics inside another loop of eager env steps (CUDA events around each
``sim.step()``) and ``physics_in_env_share`` is its share of that loop's time: the physics the env step runs, on
the worlds its resets keep standing, where ``physics_env_steps_per_s`` times the simulation left to itself after
the env steps (its robots may lie fallen, in other contacts); ``--graph-managers`` adds the pair for that step.
``--op-census TOP`` adds ``torch_ops_by_function``: the TOP ``file:function`` of ``tac_loco`` that dispatch the most
of those ops (the innermost frame of each), the map of where fusing kernels would pay.
With ``--cuda-graph`` (CUDA only), ``graph_env_steps_per_s`` times the same env step captured once as a CUDA graph
(``tac_loco.utils.cuda_graph``: managers and physics in one graph) and replayed, after the eager loops, in the same
process; ``graph_physics_share`` is its time's share that physics alone takes.
With ``--graph-managers`` (CUDA only), ``managers_graph_env_steps_per_s`` times the env step with
``env.graph_managers``: the managers after the physics replayed as one CUDA graph, the physics as the simulation's own
Warp graph (its first step eager, its second the capture, both in the warm-up), after the eager loops and before the
whole-step replay; ``managers_graph_physics_share`` as above. Where the whole-step replay is slower than the eager step
(the tactile task on an H200: docs/benchmarks.md, "CUDA graphs"), this tells whether the managers' launches or the
physics inside the torch graph cost it. With ``--compile-managers`` too, that graph records the compiled managers
(``managers_graph_compiled`` true): their fewer, fused kernels without their launch costs, and the physics in its
own Warp graph, which no other line combines.
With ``--compile-managers``, ``compiled_env_steps_per_s`` times the env step again after ``torch.compile`` of the
termination, reward and observation managers (``tac_loco.envs.compiled_managers``), in the same process after the
eager loops (``compile_s``: the warm-up that compiles them; ``compiled_physics_share`` as above); a replayed graph,
timed last, then captures the compiled step.
Each timed part names itself on stderr when it starts, with the seconds since the start, so a run cut off by a
timeout shows how far it got; ``--watchdog-s N`` also prints every thread's Python traceback and exits if the run
takes longer than N seconds (``faulthandler``), which says where a hung step waits.
``--physics FIELD=VALUE`` (repeatable) sets a ``PhysicsCfg`` field of the task's scene before it is built, e.g.
``iterations=5`` for the solver's iteration cap (``benchmarks/solver_iterations.py`` says why that cap matters).
"""

from __future__ import annotations

import argparse
import collections
import faulthandler
import json
import statistics
import sys
import time
import traceback
import warnings
from collections.abc import Callable

import gymnasium
import torch
import warp as wp
from torch.utils._python_dispatch import TorchDispatchMode

import tac_loco.tasks  # noqa: F401  (registers the task ids)
from tac_loco.envs import ManagerBasedRlEnv
from tac_loco.envs.compiled_managers import compile_managers
from tac_loco.inspect import device_name, stdout_to_stderr
from tac_loco.launch import physics_transform
from tac_loco.tasks import STAND_TASK_ID
from tac_loco.utils.cuda_graph import CapturedGraph


def _timed(function: Callable[[], object], steps: int, device: str) -> float:
    """Seconds for ``steps`` calls, the device's queue drained before and after."""
    _synchronize(device)
    start = time.perf_counter()
    for _ in range(steps):
        function()
    _synchronize(device)
    return time.perf_counter() - start


def _paced_ms(function: Callable[[], object], steps: int, device: str) -> tuple[float, float]:
    """Median ms of ``steps`` single calls, each from a drained queue: until the call returns, and until the device
    has run what it queued. On the CPU the two agree; on a GPU their gap is the work still queued when it returned."""
    returned, finished = [], []
    for _ in range(steps):
        _synchronize(device)
        start = time.perf_counter()
        function()
        returned.append(time.perf_counter() - start)
        _synchronize(device)
        finished.append(time.perf_counter() - start)
    return 1e3 * statistics.median(returned), 1e3 * statistics.median(finished)


def _physics_inside(env: ManagerBasedRlEnv, step: Callable[[], object], steps: int, device: str) -> tuple[float, float]:
    """(ms a step of the physics inside ``steps`` calls of ``step``, ms a step of those calls).

    The physics is timed where the env step runs it, on the states its resets keep the worlds in (standing robots
    holding their objects), not on a simulation left to run on its own after the env steps, whose robots may have
    fallen: ``physics_env_steps_per_s`` times the latter. On CUDA two events around each ``sim.step()`` (no host
    wait inside the loop; Warp's blocking stream keeps order with torch's default one), on the CPU the clock."""
    original = env.sim.step
    cuda = device.startswith("cuda")
    events: list[tuple[torch.cuda.Event, torch.cuda.Event]] = []
    seconds: list[float] = []

    def timed_physics() -> None:
        if cuda:
            start, end = torch.cuda.Event(enable_timing=True), torch.cuda.Event(enable_timing=True)
            start.record()
            original()
            end.record()
            events.append((start, end))
        else:
            started = time.perf_counter()
            original()
            seconds.append(time.perf_counter() - started)

    env.sim.step = timed_physics
    try:
        loop_s = _timed(step, steps, device)
    finally:
        del env.sim.step  # the class's method again
    physics_ms = sum(start.elapsed_time(end) for start, end in events) if cuda else 1e3 * sum(seconds)
    return physics_ms / steps, 1e3 * loop_s / steps


def _pacing(env: ManagerBasedRlEnv, step: Callable[[], object], steps: int, device: str) -> dict[str, float]:
    """One env step's ``host_ms_per_step``, ``synced_ms_per_step`` (``_paced_ms``), ``physics_in_env_ms_per_step``
    and ``physics_in_env_share`` (``_physics_inside``), rounded as the JSON line reports them."""
    host_ms, synced_ms = _paced_ms(step, steps, device)
    inside_ms, loop_ms = _physics_inside(env, step, steps, device)
    return {
        "host_ms_per_step": round(host_ms, 3),
        "synced_ms_per_step": round(synced_ms, 3),
        "physics_in_env_ms_per_step": round(inside_ms, 3),
        "physics_in_env_share": round(inside_ms / loop_ms, 4),
    }


def _synchronize(device: str) -> None:
    if device.startswith("cuda"):
        torch.cuda.synchronize(device)


def _host_syncs(function: Callable[[], object], device: str) -> dict[str, int]:
    """``file:line`` -> count of the synchronising CUDA calls made by one call of ``function``."""
    if not device.startswith("cuda"):
        return {}
    lines: collections.Counter = collections.Counter()
    patched = [(wp.array, "numpy"), (wp, "synchronize"), (wp, "synchronize_device")]
    originals = [getattr(owner, name) for owner, name in patched]

    def counted(original: Callable) -> Callable:
        def call(*args, **kwargs):
            caller = traceback.extract_stack(limit=2)[0]
            lines[f"{caller.filename.split('/src/')[-1]}:{caller.lineno} (warp)"] += 1
            return original(*args, **kwargs)

        return call

    for (owner, name), original in zip(patched, originals, strict=True):
        setattr(owner, name, counted(original))
    torch.cuda.set_sync_debug_mode("warn")
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            function()
    finally:
        torch.cuda.set_sync_debug_mode("default")
        for (owner, name), original in zip(patched, originals, strict=True):
            setattr(owner, name, original)
    lines.update(f"{w.filename.split('/src/')[-1]}:{w.lineno}" for w in caught if "synchroniz" in str(w.message))
    return dict(lines.most_common())


NO_KERNEL_OPS = frozenset({"aten.empty.memory_format", "aten.empty_like.default", "aten.empty_strided.default"})
"""Ops that only allocate."""


class _KernelOpCounter(TorchDispatchMode):
    """Counts the dispatched torch ops that launch a kernel (not views, not bare allocations); with ``attribute``,
    also per ``file:function`` of the innermost ``tac_loco`` frame that dispatched each (what a fusion would merge)."""

    def __init__(self, attribute: bool = False) -> None:
        super().__init__()
        self.count = 0
        self.by_function: collections.Counter = collections.Counter()
        self._attribute = attribute

    def __torch_dispatch__(
        self, func: torch._ops.OpOverload, types: tuple, args: tuple = (), kwargs: dict | None = None
    ) -> object:
        if not func.is_view and str(func) not in NO_KERNEL_OPS:
            self.count += 1
            if self._attribute:
                frames = [frame for frame in traceback.extract_stack() if "/src/tac_loco/" in frame.filename]
                where = f"{frames[-1].filename.split('/src/')[-1]}:{frames[-1].name}" if frames else "outside tac_loco"
                self.by_function[where] += 1
        return func(*args, **(kwargs or {}))


def _torch_ops_per_step(env: ManagerBasedRlEnv, actions: torch.Tensor, attribute: bool = False) -> _KernelOpCounter:
    """Kernel-launching torch ops of one ``env.step`` on the masked reset path (``host_checks`` off, as on CUDA)."""
    host_checks, env.host_checks = env.host_checks, False
    try:
        with _KernelOpCounter(attribute) as counter:
            env.step(actions)
    finally:
        env.host_checks = host_checks
    return counter


def main(argv: list[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--num-envs", type=int, default=4)
    parser.add_argument("--device", default="cuda:0" if torch.cuda.is_available() else "cpu")
    parser.add_argument("--steps", type=int, default=200, help="timed control steps of each loop")
    parser.add_argument("--warmup", type=int, default=20, help="untimed steps first (graph capture, allocator)")
    parser.add_argument("--task", default=STAND_TASK_ID)
    parser.add_argument("--cuda-graph", action="store_true", help="also time the env step replayed as a CUDA graph")
    parser.add_argument("--compile-managers", action="store_true",
                        help="also time the env step with its pure-torch managers compiled (torch.compile)")
    parser.add_argument("--graph-managers", action="store_true",
                        help="also time the env step with the managers replayed as one CUDA graph (env.graph_managers)")
    parser.add_argument("--op-census", type=int, default=0, metavar="TOP",
                        help="also list the TOP tac_loco functions that dispatch the most of the step's torch ops")
    parser.add_argument("--physics", action="append", default=[], metavar="FIELD=VALUE",
                        help="set a PhysicsCfg field of the task's scene (e.g. iterations=5)")
    parser.add_argument("--watchdog-s", type=float, default=0.0, metavar="N",
                        help="print every thread's traceback and exit after N seconds (0: no watchdog)")
    args = parser.parse_args(argv)
    if args.watchdog_s < 0:
        parser.error(f"--watchdog-s must be >= 0 (0: no watchdog), got {args.watchdog_s}")
    if args.op_census < 0:
        parser.error(f"--op-census must be >= 0 (0: no census), got {args.op_census}")
    for flag, given in (("--cuda-graph", args.cuda_graph), ("--graph-managers", args.graph_managers)):
        if given and not args.device.startswith("cuda"):
            parser.error(f"{flag} needs a CUDA --device, got {args.device!r}")
    if args.warmup < 2 and args.graph_managers:
        parser.error(f"--graph-managers needs --warmup >= 2 (an eager step, then the capture), got {args.warmup}")

    try:
        set_physics, physics_fields = physics_transform(args.physics)
    except ValueError as error:
        parser.error(str(error))

    if args.watchdog_s:
        faulthandler.dump_traceback_later(args.watchdog_s, exit=True)
    with stdout_to_stderr():  # Warp and MuJoCo-Warp print to stdout; the JSON line must stand alone
        start = time.perf_counter()
        phase = _phase_reporter(start)
        phase("build")
        env = gymnasium.make(args.task, num_envs=args.num_envs, device=args.device, cfg_transform=set_physics)
        assert isinstance(env, ManagerBasedRlEnv)  # registered unwrapped (tac_loco.envs.register_task)
        build_s = time.perf_counter() - start
        torch.manual_seed(0)
        actions = 0.3 * torch.randn(args.num_envs, env.num_actions, device=env.device)
        phase("eager env steps")
        _timed(lambda: env.step(actions), args.warmup, args.device)
        env_s = _timed(lambda: env.step(actions), args.steps, args.device)
        phase("paced env steps and the physics inside them")
        pacing = _pacing(env, lambda: env.step(actions), args.steps, args.device)
        phase("physics steps")
        physics_s = _timed(env.sim.step, args.steps, args.device)
        phase("host syncs and op count")
        syncs = _host_syncs(lambda: env.step(actions), args.device)
        ops = _torch_ops_per_step(env, actions, attribute=args.op_census > 0)
        if args.compile_managers:
            phase("compiled managers")
            compile_managers(env)
            compile_s = _timed(lambda: env.step(actions), args.warmup, args.device)
            compiled_s = _timed(lambda: env.step(actions), args.steps, args.device)
        if args.graph_managers:
            phase("managers' graph")
            env.graph_managers = True
            _timed(lambda: env.step(actions), args.warmup, args.device)
            managers_graph_s = _timed(lambda: env.step(actions), args.steps, args.device)
            graph_pacing = _pacing(env, lambda: env.step(actions), args.steps, args.device)
            env.graph_managers = False  # the whole-step capture below records the managers itself
        if args.cuda_graph:  # last: eager steps after a capture would rebind the state the graph replays
            phase("whole-step graph")
            graphed = CapturedGraph(lambda: env.step(actions), args.device, env.graph_state_roots)
            _timed(graphed, args.warmup, args.device)
            graph_s = _timed(graphed, args.steps, args.device)
    result = {
        "task": args.task,
        "physics": physics_fields,
        "num_envs": args.num_envs,
        "device": args.device,
        "device_name": device_name(args.device),
        "steps": args.steps,
        "build_s": round(build_s, 2),
        "env_steps_per_s": round(args.steps * args.num_envs / env_s),
        "physics_env_steps_per_s": round(args.steps * args.num_envs / physics_s),
        "manager_overhead": round(env_s / physics_s - 1.0, 4),
        "manager_ms_per_step": round((env_s - physics_s) / args.steps * 1e3, 3),
        **pacing,
        "host_syncs": syncs,
        "torch_ops_per_step": ops.count,
    }
    if args.op_census:
        result["torch_ops_by_function"] = dict(ops.by_function.most_common(args.op_census))
    if args.compile_managers:
        result["compile_s"] = round(compile_s, 2)
        result["compiled_env_steps_per_s"] = round(args.steps * args.num_envs / compiled_s)
        result["compiled_physics_share"] = round(physics_s / compiled_s, 4)
    if args.graph_managers:
        result["managers_graph_env_steps_per_s"] = round(args.steps * args.num_envs / managers_graph_s)
        result["managers_graph_physics_share"] = round(physics_s / managers_graph_s, 4)
        result["managers_graph_compiled"] = args.compile_managers
        result.update({f"managers_graph_{key}": value for key, value in graph_pacing.items()})
    if args.cuda_graph:
        result["graph_env_steps_per_s"] = round(args.steps * args.num_envs / graph_s)
        result["graph_physics_share"] = round(physics_s / graph_s, 4)
        result["graph_restored_state"] = len(graphed.restored)
    if args.watchdog_s:
        faulthandler.cancel_dump_traceback_later()
    print(json.dumps(result))
    return result


def _phase_reporter(start: float) -> Callable[[str], None]:
    """``phase(name)`` prints ``env benchmark: <name> (<s> s)`` to stderr: where a run cut off by a timeout was."""

    def phase(name: str) -> None:
        print(f"env benchmark: {name} ({time.perf_counter() - start:.1f} s)", file=sys.stderr, flush=True)

    return phase


if __name__ == "__main__":
    main()
