"""Training throughput (rollout collection plus PPO update) of the TAC-LOCO policy: one JSON line on stdout.

    python benchmarks/train.py --num-envs 4096 --iterations 20 --device cuda:0
    torchrun --nproc_per_node=2 benchmarks/train.py --num-envs 4096 --iterations 20 --device cuda

Times whole iterations after ``--warmup`` untimed ones (graph capture, allocator, first kernels). Each iteration is
24 env steps per env, then 5 epochs x 4 mini-batches of the two-stream PPO update. Under ``torchrun`` every rank
runs ``--num-envs`` envs on its own GPU (``cuda:<local rank>``; on the CPU over gloo) and rank 0 prints the line:
``env_steps_per_s`` counts the steps of all ranks over the slowest rank's time; dividing it by ``world_size`` times
the one-rank figure gives the scaling efficiency. ``collect_s`` and ``learn_s`` are rank 0's mean rollout and update
seconds per timed iteration (as the runner times them: the rollout ends with one wait for the GPU), and
``gpu_memory_gb`` the peak GPU memory torch allocated on rank 0, ``gpu_used_gb`` all memory in use on rank 0's GPU
at the end (torch's cache, Warp's simulation arrays, the CUDA contexts; 0 on the CPU for both). The runner has no
log directory here, so the logger's per-step bookkeeping (a handful of small device ops) is not timed.
``--cuda-graph`` replays each rollout (policy, env steps, storage) as one captured CUDA graph after the first, eager
one (``train.cuda_graph``); the warm-up iterations include that capture. ``--tf32`` runs the policy and the PPO
update with TF32 matmuls (``train.tf32``: about 1e-3 relative error per matmul, off by default).
``--compile-managers`` builds the env with ``env.compile_managers`` (``tac_loco.envs.compiled_managers``); the
warm-up iterations include the compile. ``--cuda-graph-update`` replays each PPO update as one captured CUDA graph
(``train.cuda_graph_update``): the first iteration trains only the history encoder (an adaptation iteration), the
second runs the first PPO update eagerly and the third captures it, so it needs ``--warmup 3`` or more.
``--graph-managers`` builds the env with ``env.graph_managers`` (the managers after the physics replayed as one CUDA
graph at every env step, the rest eager); it excludes ``--cuda-graph``, whose captured rollout replays them already.
``--physics FIELD=VALUE`` (repeatable) sets a ``PhysicsCfg`` field of the task's scene, e.g. ``iterations=10`` for
the solver cap the runs before 2026-12-22 trained with, beside the default's figure on the same GPU.
``--breakdown`` adds one eager rollout after the timed iterations with each phase of every step timed alone (the GPU
waited for before and after it): ``breakdown_ms_per_step`` has the policy's ``act``, the env step's ``physics``
(``sim.step()``) and the rest of it (``env_other``: actions, managers, resets), the storage's ``process_env_step``,
the logger's and ``other`` (the NaN check, device moves), in ms a step; ``breakdown_rollout_ms_per_step`` is that
rollout's whole time a step (more than the pipelined ``collect_s`` / 24, since no phase overlaps the next one's
launches) and ``breakdown_done_fraction`` the share of env steps that ended an episode. It tells what a training
rollout step adds to ``benchmarks/env.py``'s env step.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import sys
import time
from collections.abc import Callable, Iterator
from typing import Any

import torch
import torch.distributed

from tac_loco.envs.manager_based_rl_env_cfg import ManagerBasedRlEnvCfg
from tac_loco.inspect import device_name, stdout_to_stderr
from tac_loco.launch import make_task_env, physics_transform, rank_device, torchrun_ranks


def main(argv: list[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--task", default="TacLoco-Go2-WX250s-Tactile-v0")
    parser.add_argument("--num-envs", type=int, default=4)
    parser.add_argument("--iterations", type=int, default=3, help="timed iterations")
    parser.add_argument("--warmup", type=int, default=1)
    parser.add_argument("--device", default="auto", help="cpu, cuda:N, or auto; under torchrun, cuda means cuda:<rank>")
    parser.add_argument("--cuda-graph", action="store_true", help="replay each rollout as one CUDA graph (CUDA only)")
    parser.add_argument("--tf32", action="store_true", help="TF32 matmuls and convolutions on CUDA (train.tf32)")
    parser.add_argument("--compile-managers", action="store_true",
                        help="torch.compile the pure-torch managers (env.compile_managers)")
    parser.add_argument("--cuda-graph-update", action="store_true",
                        help="replay each PPO update as one CUDA graph (train.cuda_graph_update; CUDA only)")
    parser.add_argument("--graph-managers", action="store_true",
                        help="replay the env's managers as one CUDA graph each step (env.graph_managers; CUDA only)")
    parser.add_argument("--physics", action="append", default=[], metavar="FIELD=VALUE",
                        help="set a PhysicsCfg field of the task's scene (e.g. iterations=10)")
    parser.add_argument("--breakdown", action="store_true",
                        help="time the phases of one more eager rollout (policy, physics, managers, storage, logger)")
    args = parser.parse_args(argv)
    if args.graph_managers and args.cuda_graph:
        parser.error("--graph-managers and --cuda-graph exclude each other: the captured rollout replays the managers")
    if args.cuda_graph and args.warmup < 2:
        parser.error(f"--cuda-graph needs --warmup >= 2 (an eager rollout, then the capture), got {args.warmup}")
    if args.cuda_graph_update and args.warmup < 3:
        parser.error(
            f"--cuda-graph-update needs --warmup >= 3 (an adaptation iteration, an eager PPO update, then the "
            f"capture), got {args.warmup}"
        )
    try:
        set_physics, physics_fields = physics_transform(args.physics)
    except ValueError as error:
        parser.error(str(error))
    ranks = torchrun_ranks()
    device = rank_device(args.device, ranks)

    from tac_loco.envs import rl_cfg
    from tac_loco.rl.runner import TacLocoRunner

    with stdout_to_stderr():  # rsl_rl and Warp print to stdout; the JSON line must stand alone
        start = time.perf_counter()
        env = make_task_env(
            args.task, args.num_envs, device, seed=ranks.rank, cfg_transform=_env_edits(args, set_physics)
        )
        train_cfg = rl_cfg(args.task)(
            env.cfg,
            logger="tensorboard",
            cuda_graph=args.cuda_graph,
            tf32=args.tf32,
            cuda_graph_update=args.cuda_graph_update,
        )
        runner = TacLocoRunner(env, train_cfg, log_dir=None, device=device, run_config={})
        build_s = time.perf_counter() - start
        runner.learn(args.warmup)
        _synchronize(device, runner.is_distributed)
        start = time.perf_counter()
        runner.learn(args.iterations)
        _synchronize(device, runner.is_distributed)
        elapsed = time.perf_counter() - start
    collect_s, learn_s = (sum(times) / len(times) for times in zip(*runner.iteration_times, strict=True))
    breakdown = rollout_breakdown(runner, env, device) if args.breakdown else {}
    steps = ranks.world_size * args.num_envs * train_cfg["num_steps_per_env"] * args.iterations
    result = {
        "benchmark": "train",
        "task": args.task,
        "device": device,
        "device_name": device_name(device),
        "world_size": ranks.world_size,
        "num_envs": args.num_envs,
        "iterations": args.iterations,
        "cuda_graph": args.cuda_graph,
        "tf32": args.tf32,
        "compile_managers": args.compile_managers,
        "cuda_graph_update": args.cuda_graph_update,
        "graph_managers": args.graph_managers,
        "physics": physics_fields,
        "iterations_cap": env.cfg.scene.physics.iterations,
        "build_s": round(build_s, 3),
        "iteration_s": round(elapsed / args.iterations, 4),
        "env_steps_per_s": round(steps / elapsed, 1),
        "collect_s": round(collect_s, 4),
        "learn_s": round(learn_s, 4),
        "gpu_memory_gb": round(torch.cuda.max_memory_allocated(device) / 2**30, 3)
        if device.startswith("cuda")
        else 0.0,
        "gpu_used_gb": _gpu_used_gb(device),
        **breakdown,
    }
    if ranks.rank == 0:
        print(json.dumps(result), flush=True)
        print(f"train benchmark: {result['env_steps_per_s']} env-steps/s", file=sys.stderr)
    return result


def rollout_breakdown(runner: Any, env: Any, device: str) -> dict[str, Any]:
    """One eager rollout of ``runner`` (``TacLocoRunner``) with each phase of every step timed alone; the
    ``--breakdown`` keys of the module docstring. The storage is cleared after it, as an update would."""
    phases = {
        "policy": (runner.alg, "act"),
        "env_step": (env, "step"),
        "physics": (env.sim, "step"),
        "storage": (runner.alg, "process_env_step"),
        "logger": (runner.logger, "process_env_step"),
    }
    steps = runner.cfg["num_steps_per_env"]
    with torch.inference_mode(), timed_calls(phases, device) as seconds:
        obs = env.get_observations().to(runner.device)
        _synchronize(device, False)
        start = time.perf_counter()
        runner._rollout(obs, runner.cfg.get("check_for_nan", True))
        _synchronize(device, False)
        rollout_s = time.perf_counter() - start
        done_fraction = runner.alg.storage.dones.float().mean().item()  # (steps, N, 1): this rollout's
    runner.alg.storage.clear()
    top_level = seconds["policy"] + seconds["env_step"] + seconds["storage"] + seconds["logger"]
    per_step = {
        "policy": seconds["policy"],
        "physics": seconds["physics"],
        "env_other": seconds["env_step"] - seconds["physics"],
        "storage": seconds["storage"],
        "logger": seconds["logger"],
        "other": rollout_s - top_level,
    }
    return {
        "breakdown_ms_per_step": {phase: round(1e3 * value / steps, 3) for phase, value in per_step.items()},
        "breakdown_rollout_ms_per_step": round(1e3 * rollout_s / steps, 3),
        "breakdown_done_fraction": round(done_fraction, 4),
    }


@contextlib.contextmanager
def timed_calls(methods: dict[str, tuple[object, str]], device: str) -> Iterator[dict[str, float]]:
    """Within the block, each ``(owner, name)`` method of ``methods`` waits for the GPU before and after every call
    and adds the call's seconds to the yielded dict under its phase; nested phases count inside their callers.
    The owners' own attributes are restored afterwards (an instance attribute shadows the class's method)."""
    targets = [(id(owner), name) for owner, name in methods.values()]
    if len(set(targets)) < len(targets):
        raise ValueError(f"timed_calls: each (owner, method) may be timed under one phase only, got {list(methods)}")
    seconds = dict.fromkeys(methods, 0.0)
    saved = [(owner, name, vars(owner).get(name)) for owner, name in methods.values()]
    for phase, (owner, name) in methods.items():
        setattr(owner, name, _timed(getattr(owner, name), phase, seconds, device))
    try:
        yield seconds
    finally:
        for owner, name, shadowed in saved:
            if shadowed is None:
                delattr(owner, name)
            else:
                setattr(owner, name, shadowed)


def _timed(method: Callable[..., Any], phase: str, seconds: dict[str, float], device: str) -> Callable[..., Any]:
    def call(*args: Any, **kwargs: Any) -> Any:
        _synchronize(device, False)
        start = time.perf_counter()
        result = method(*args, **kwargs)
        _synchronize(device, False)
        seconds[phase] += time.perf_counter() - start
        return result

    return call


def _env_edits(
    args: argparse.Namespace, set_physics: Callable[[ManagerBasedRlEnvCfg], None]
) -> Callable[[ManagerBasedRlEnvCfg], None]:
    """The env config edits of ``--physics``, ``--compile-managers`` and ``--graph-managers``."""

    def edit(cfg: ManagerBasedRlEnvCfg) -> None:
        set_physics(cfg)
        if args.compile_managers:
            cfg.compile_managers = True
        if args.graph_managers:
            cfg.graph_managers = True

    return edit


def _synchronize(device: str, distributed: bool) -> None:
    """Wait for the GPU and, with several ranks, for every rank: the timed span ends with the slowest one."""
    if device.startswith("cuda"):
        torch.cuda.synchronize(device)
    if distributed:
        torch.distributed.barrier()


def _gpu_used_gb(device: str) -> float:
    """Memory in use on the whole GPU (total minus free), which Warp's allocations count in and torch's do not."""
    if not device.startswith("cuda"):
        return 0.0
    free, total = torch.cuda.mem_get_info(device)
    return round((total - free) / 2**30, 3)


if __name__ == "__main__":
    main()
