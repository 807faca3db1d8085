"""Markdown tables of a GPU suite's results.jsonl (``benchmarks/gpu_suite.sh``), for docs/benchmarks.md.

    python benchmarks/suite_report.py results.jsonl
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

ENV_COLUMNS = ("num_envs", "physics", "env_steps_per_s", "physics_env_steps_per_s", "graph_env_steps_per_s",
               "manager_overhead", "host_syncs", "build_s")
TRAIN_COLUMNS = ("num_envs", "cuda_graph", "cuda_graph_update", "tf32", "iterations_cap", "env_steps_per_s",
                 "iteration_s", "collect_s", "learn_s", "gpu_memory_gb", "gpu_used_gb", "build_s")
SCALING_SETUP = ("task", "num_envs", "cuda_graph", "cuda_graph_update", "tf32", "iterations_cap", "device_name")
"""What a training line shares with the one-rank line it is scaled against (``num_envs`` is per rank)."""
SCALING_COLUMNS = ("world_size", "num_envs", "env_steps_per_s", "scaling_efficiency", "gpu_memory_gb")
PROFILE_COLUMNS = ("benchmark", "cuda_graph", "compile_managers", "step_ms", "kernel_ms_per_step",
                   "warp_kernel_ms_per_step", "torch_kernel_ms_per_step", "kernels_per_step", "idle_ms_per_step",
                   "loop_body_launches_per_step", "loop_body_runs_per_step")
SOLVER_COLUMNS = ("num_envs", "physics", "iterations_cap", "niter_mean", "at_cap_fraction", "loop_iterations_mean",
                  "loop_at_cap_fraction", "env_steps_per_s", "held_fraction", "mean_grasp_force_n")
"""``benchmarks/solver_iterations.py``: the solver's iteration counts, the GPU loop's length, the grasp beside."""
TOP_KERNELS = 5


def table(rows: list[dict], columns: tuple[str, ...]) -> str:
    """One markdown table: the suite step, its exit status, then ``columns`` of its JSON result."""
    lines = ["| step | rc | " + " | ".join(columns) + " |", "|" + " --- |" * (len(columns) + 2)]
    for row in rows:
        result = row.get("result") or {}
        values = [json.dumps(result.get(column)) if column in result else "-" for column in columns]
        lines.append(f"| {row['step']} | {row['rc']} | " + " | ".join(values) + " |")
    return "\n".join(lines)


def scaling_efficiencies(results: list[dict]) -> list[float | None]:
    """Per training result, its scaling efficiency (issue 16): its env-steps/s of all ranks over ``world_size``
    times the env-steps/s of the one-rank result of the same setup (``SCALING_SETUP``); None without one."""
    one_rank = {
        tuple(result.get(key) for key in SCALING_SETUP): result["env_steps_per_s"]
        for result in results
        if result.get("world_size") == 1 and result.get("env_steps_per_s")
    }
    efficiencies: list[float | None] = []
    for result in results:
        baseline = one_rank.get(tuple(result.get(key) for key in SCALING_SETUP))
        ranks, rate = result.get("world_size"), result.get("env_steps_per_s")
        efficiencies.append(round(rate / (ranks * baseline), 3) if baseline and ranks and rate else None)
    return efficiencies


def scaling_table(rows: list[dict]) -> str:
    """``table`` of the training steps' rank count, per-rank envs, throughput, scaling efficiency and memory."""
    results = [row.get("result") or {} for row in rows]
    scaled = [
        {**row, "result": result | ({"scaling_efficiency": efficiency} if efficiency is not None else {})}
        for row, result, efficiency in zip(rows, results, scaling_efficiencies(results), strict=True)
    ]
    return table(scaled, SCALING_COLUMNS)


def _kind(result: dict) -> str:
    """Which table a step's JSON result goes in, told by the keys only its benchmark writes."""
    if "manager_overhead" in result:
        return "env"
    if result.get("benchmark") == "train":
        return "train"
    if "kernel_ms_per_step" in result:  # benchmarks/physics_profile.py, whichever of its modes
        return "profile"
    if result.get("benchmark") == "solver_iterations":
        return "solver"
    return "other"


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("results", type=Path, help="results.jsonl of a suite run")
    args = parser.parse_args(argv)
    rows = [json.loads(line) for line in args.results.read_text().splitlines() if line.strip()]
    kinds: dict[str, list[dict]] = {"env": [], "train": [], "profile": [], "solver": [], "other": []}
    for row in rows:
        kinds[_kind(row.get("result") or {})].append(row)
    names = {(row.get("result") or {}).get("device_name") for row in rows}
    print(f"GPU: {', '.join(sorted(n for n in names if n))}\n")
    print(table(kinds["env"], ENV_COLUMNS), "\n")
    print(table(kinds["train"], TRAIN_COLUMNS), "\n")
    if any((row.get("result") or {}).get("world_size", 1) > 1 for row in kinds["train"]):
        print(scaling_table(kinds["train"]), "\n")
    print(table(kinds["profile"], PROFILE_COLUMNS), "\n")
    print(table(kinds["solver"], SOLVER_COLUMNS), "\n")
    for row in kinds["profile"]:
        top = ", ".join(f"{k['kernel']} {100 * k['share']:.1f} %" for k in row["result"].get("top", [])[:TOP_KERNELS])
        print(f"- {row['step']}, top kernels by share of kernel time: {top}")
    for row in kinds["other"]:
        print(f"- {row['step']} (rc {row['rc']}, {row['wall_s']} s): {json.dumps(row.get('result'))[:400]}")


if __name__ == "__main__":
    main()
