"""Compile a task's CUDA kernels on a machine without a GPU, so that a fresh GPU machine starts without compiling.

    python benchmarks/precompile_cuda.py --task TacLoco-Go2-WX250s-Tactile-v0 --task TacLoco-Go2-Flat-v0 \
        --cache-dir /tmp/warp_sm90
    python benchmarks/precompile_cuda.py --task TacLoco-Go2-WX250s-Tactile-v0 --src .before/src \
        --cache-dir /tmp/warp_sm90 --pack .kernel_cache/kernel_cache.tgz   # the older code of the before/after pairs

A fresh GPU lease spends minutes in Warp's compiler before its first step (MuJoCo Warp specialises its kernels on the
model). Warp's NVRTC runs without a GPU, so here each task runs a few control steps on the CPU (which loads every
module the step uses, with the model's sizes and the generic kernels' overloads), and each loaded module is then
compiled ahead of time for ``--arch`` into the kernel cache, under the name a CUDA launch looks for. Modules that only
a CUDA run loads still compile on the GPU machine. ``--pack`` writes the CUDA artifacts alone (cubin, meta, the LTO
objects of the tile kernels) as a gzipped tar in 15 MiB parts, as ``benchmarks/gpu_suite.sh start`` restores them.
``--src`` compiles another source tree's ``tac_loco`` (e.g. ``.before/src``) into the same cache. Prints one JSON line.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tarfile
import time
from pathlib import Path

PART_BYTES = 15 * 1024 * 1024
"""The largest file a device call brings back or is comfortable carrying (gpu_suite.sh splits alike)."""

CUDA_ARTIFACT_SUFFIXES = (".cubin", ".ptx", ".meta", ".lto")


def main(argv: list[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--task", action="append", required=True, help="task id; repeat for several")
    parser.add_argument("--arch", type=int, default=90, help="CUDA compute capability x10 (90: H100 and H200)")
    parser.add_argument("--cache-dir", type=Path, required=True,
                        help="Warp kernel cache to fill; runs with another --src may add to it")
    parser.add_argument("--src", type=Path, help="source tree whose tac_loco to compile (default: the installed one)")
    parser.add_argument("--num-envs", type=int, default=2)
    parser.add_argument("--steps", type=int, default=3)
    parser.add_argument("--pack", type=Path, help="write the CUDA artifacts to PACK.part.aa, .ab, ...")
    args = parser.parse_args(argv)
    env = compile_env(args.cache_dir, args.src)  # checks --src before any compile
    start = time.perf_counter()
    compiled: dict[str, int] = {}
    for task_id in args.task:
        # each task in its own process: the modules a CPU run loads are those of one model
        sizes = [str(args.arch), str(args.num_envs), str(args.steps)]
        command = [sys.executable, __file__, "--compile-one", task_id, *sizes]
        result = subprocess.run(command, env=env, capture_output=True, text=True)
        sys.stderr.write(result.stderr)
        if result.returncode != 0:
            raise SystemExit(f"error: compiling {task_id} failed (exit {result.returncode}); its output is above")
        loaded = json.loads(result.stdout.strip().splitlines()[-1])
        compiled[task_id] = loaded["modules"]
    summary: dict = {
        "arch": args.arch,
        "modules": compiled,
        "compile_s": round(time.perf_counter() - start, 1),
        "tac_loco": loaded["tac_loco"],  # the package that was compiled: the same for every task
    }
    if args.pack is not None:
        summary["parts"] = [str(path) for path in pack(args.cache_dir, args.pack)]
    print(json.dumps(summary))
    return summary


def compile_env(cache_dir: Path, src: Path | None) -> dict[str, str]:
    """The environment of one task's compile: Warp's cache at ``cache_dir``; ``src`` first on the import path."""
    env = {**os.environ, "WARP_CACHE_PATH": str(cache_dir.resolve())}
    if src is not None:
        if not (src / "tac_loco").is_dir():
            raise SystemExit(f"error: --src {src} holds no tac_loco package")
        env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(src.resolve()), os.environ.get("PYTHONPATH")]))
    return env


def compile_one(task_id: str, arch: int, num_envs: int, steps: int) -> None:
    """Run ``task_id`` on the CPU, then compile every module it loaded for ``arch``; prints ``{"modules": N,
    "tac_loco": <the package's folder>}``."""
    import torch
    import warp as wp
    from warp._src import context

    import tac_loco.tasks  # registers the task ids
    from tac_loco.launch import make_task_env

    env = make_task_env(task_id, num_envs, "cpu", seed=0)
    for _ in range(steps):
        env.step(torch.zeros(env.num_envs, env.num_actions))
    modules = [module for module in context.user_modules.values() if module.execs]
    for index, module in enumerate(modules):
        wp.compile_aot_module(module, arch=arch)
        print(f"[{index + 1}/{len(modules)}] {module.name}", file=sys.stderr, flush=True)
    print(json.dumps({"modules": len(modules), "tac_loco": str(Path(tac_loco.tasks.__file__).parents[1])}))


def pack(cache_dir: Path, target: Path) -> list[Path]:
    """The CUDA artifacts of ``cache_dir`` as ``target``'s parts (paths relative to the cache root)."""
    target.parent.mkdir(parents=True, exist_ok=True)
    for old in target.parent.glob(f"{target.name}.part.*"):
        old.unlink()
    files = sorted(path for path in cache_dir.rglob("*") if path.is_file() and path.suffix in CUDA_ARTIFACT_SUFFIXES)
    with tarfile.open(target, "w:gz") as archive:
        for path in files:
            archive.add(path, arcname=str(path.relative_to(cache_dir)))
    data = target.read_bytes()
    target.unlink()
    parts = []
    for index in range(0, len(data), PART_BYTES):
        part = target.with_name(f"{target.name}.part.a{chr(ord('a') + index // PART_BYTES)}")
        part.write_bytes(data[index : index + PART_BYTES])
        parts.append(part)
    return parts


if __name__ == "__main__":
    if len(sys.argv) == 6 and sys.argv[1] == "--compile-one":
        compile_one(sys.argv[2], int(sys.argv[3]), int(sys.argv[4]), int(sys.argv[5]))
    else:
        main()
