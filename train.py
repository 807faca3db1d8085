"""Train a TAC-LOCO policy with two-stream PPO (rsl-rl-lib 5.5.1), configured by Hydra overrides.

    python train.py task=tac_loco                                   # the paper's setup on a GPU (4096 envs)
    python train.py task=tac_loco env.num_envs=4 train.max_iterations=2 sim.device=cpu
    python train.py task=tac_loco train.resume=logs/tac_loco/<run>/model_1.pt train.max_iterations=1
    python train.py task=tac_loco train.max_minutes=9                 # stop and checkpoint after 9 minutes

Ctrl-C (SIGINT) or SIGTERM stops after the running iteration with a resumable checkpoint and prints the command
that resumes it; the exit status is then 128 + the signal number (130 for Ctrl-C, 143 for SIGTERM). A second Ctrl-C
aborts at once.

Several GPUs: ``torchrun --nproc_per_node=K train.py ...`` (one simulation per GPU, rsl_rl's multi-GPU PPO); with
``sim.device=cpu`` the same ranks run on the CPU over gloo.
"""

from __future__ import annotations

import copy
import re
import shlex
import signal
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, cast

import hydra
import torch
from omegaconf import DictConfig, OmegaConf

from tac_loco.agent_cfg import register_agent_group
from tac_loco.env_tree import RUN_KEYS as ENV_RUN_KEYS
from tac_loco.env_tree import register_env_group
from tac_loco.run_checks import RunConfigError, check_run_cfg, input_errors_exit

GPU_DEFAULTS = {"num_envs": 4096, "max_iterations": 10000}
CPU_DEFAULTS = {"num_envs": 4, "max_iterations": 10}
CHECKPOINT_NAME = re.compile(r"^model_(\d+)\.pt$")
RESUMED_TREES = {"env": ENV_RUN_KEYS, "agent": ()}
"""Trees of the run config a resumed run takes from its checkpoint, with the keys that stay this run's."""


@dataclass(frozen=True)
class TrainOutcome:
    checkpoint: Path
    """The last checkpoint of the run (written by rank 0)."""
    stopped_by: str | None
    """None when every iteration ran; else "time budget", "SIGINT" or "SIGTERM"."""


def train(cfg: DictConfig) -> Path:
    """Run the configured training; returns the last checkpoint's path."""
    return run(cfg).checkpoint


def run(cfg: DictConfig) -> TrainOutcome:
    """Check the config, build the env and runner, train, export; prints where everything went."""
    check_run_cfg(cfg, "train")
    from tac_loco.agent_cfg import learner_cfg
    from tac_loco.env_tree import env_cfg_transform
    from tac_loco.launch import make_task_env, rank_device, torchrun_ranks
    from tac_loco.rl.checkpoint import checkpoint_task_id_of, load_checkpoint
    from tac_loco.rl.export import export_env_policy
    from tac_loco.rl.runner import TacLocoRunner
    from tac_loco.utils.atomic import atomic_write_text

    ranks = torchrun_ranks()
    rank, device = ranks.rank, rank_device(cfg.sim.device, ranks)
    defaults = GPU_DEFAULTS if device.startswith("cuda") else CPU_DEFAULTS
    num_envs = cfg.env.num_envs or defaults["num_envs"]
    iterations = cfg.train.max_iterations or defaults["max_iterations"]
    resume = Path(cfg.train.resume) if cfg.train.resume else None
    checkpoint = None
    if resume is not None:
        checkpoint = load_checkpoint(resume, "train.resume")
        trained_on = checkpoint_task_id_of(checkpoint, resume)
        if trained_on != cfg.task.id:
            raise ValueError(
                f"train.resume={str(resume)!r} was trained on task {trained_on!r}, this run is task {cfg.task.id!r} "
                f"(task={cfg.task.name}): a checkpoint continues only its own task, with or without train.fresh_envs"
            )
        cfg, changed = resumed_cfg(cfg, checkpoint)
        if not cfg.train.fresh_envs:
            _refuse_env_changes(resume, [key for key in changed if key.startswith("env.")])

    env_transform = env_cfg_transform(cfg)
    variant = cfg.task.name
    train_cfg = learner_cfg(
        cfg,
        seed=cfg.seed,
        max_iterations=iterations,
        save_interval=cfg.train.save_interval,
        experiment_name=variant,
        run_name=cfg.train.run_name,
        logger=cfg.train.logger,
        print_model=cfg.train.print_model,
        tf32=cfg.train.tf32,
        cuda_graph=cfg.train.cuda_graph,
        cuda_graph_update=cfg.train.cuda_graph_update,
    )
    env = make_task_env(cfg.task.id, num_envs, device, seed=cfg.seed + rank, cfg_transform=env_transform)
    run_dir = _run_dir(cfg, variant, resume, checkpoint)
    run_config = OmegaConf.to_container(cfg, resolve=True) | {"resolved": {"device": device, "num_envs": num_envs}}  # type: ignore[operator]  # DictConfig -> dict
    runner = TacLocoRunner(env, train_cfg, log_dir=str(run_dir), device=device, run_config=run_config)
    if resume is not None:
        runner.resume(str(resume), fresh_envs=cfg.train.fresh_envs, checkpoint=checkpoint)
        del checkpoint  # the env state (hundreds of MB at 4096 envs) is in the env now
    if rank == 0 and (resume is None or run_dir != resume.parent):
        # other ranks write nothing (rsl_rl's logger is off there), so their clocks need not agree
        run_dir.mkdir(parents=True, exist_ok=True)
        resumed_from = {"resumed_from": str(resume)} if resume is not None else {}
        atomic_write_text(
            run_dir / "config.yaml", OmegaConf.to_yaml(OmegaConf.to_container(cfg, resolve=True) | resumed_from)  # type: ignore[operator]  # DictConfig -> dict
        )
    start = runner.current_learning_iteration
    print(
        f"train: {variant} ({cfg.task.id}), {num_envs} envs on {device}, {iterations} iterations from {start}, "
        f"logs in {run_dir}",
        flush=True,
    )
    max_seconds = None if cfg.train.max_minutes is None else 60.0 * cfg.train.max_minutes
    fresh_start = resume is None or cfg.train.fresh_envs
    runner.learn(num_learning_iterations=iterations, init_at_random_ep_len=fresh_start, max_seconds=max_seconds)
    last = runner.current_learning_iteration
    outcome = TrainOutcome(run_dir / f"model_{last}.pt", runner.stopped_by)
    interrupted = outcome.stopped_by in ("SIGINT", "SIGTERM")
    exported = run_dir / "exported"
    if cfg.train.export and rank == 0 and not interrupted:
        export_env_policy(runner, env, exported)
    if rank == 0:
        remaining = start + iterations - 1 - last
        more = remaining if remaining > 0 else iterations
        exported_to = exported if cfg.train.export and not interrupted else None
        _print_summary(cfg, outcome, exported_to, more, num_envs, exact=not runner.is_distributed)
    return outcome


def resumed_cfg(cfg: DictConfig, checkpoint: dict) -> tuple[DictConfig, list[str]]:
    """``cfg`` with the env and agent trees saved in ``checkpoint`` and this command line's overrides of them on top:
    a resumed run continues the env and learner it trained (``env.num_envs`` stays this run's). Also returns the
    overridden keys whose value differs from the saved one (``env.<key>``, ``agent.<key>``)."""
    saved = checkpoint["infos"].get("config") or {}
    overridden = {override.split("=", 1)[0].lstrip("+~") for override in _command_line_overrides()}
    resumed, changed = copy.deepcopy(cfg), []
    for tree, run_keys in RESUMED_TREES.items():
        if not saved.get(tree) or cfg.get(tree) is None or tree in overridden:
            continue  # a checkpoint from before the tree, a task without one, or the whole tree chosen anew
        keys = sorted(
            key.removeprefix(f"{tree}.")
            for key in overridden
            if key.startswith(f"{tree}.") and key.removeprefix(f"{tree}.") not in run_keys
        )
        resumed[tree] = _resumed_tree(cfg[tree], saved[tree], tree, [*keys, *run_keys])
        changed += [f"{tree}.{key}" for key in keys if _select(saved[tree], key) != _select(cfg[tree], key)]
    return resumed, changed


def _resumed_tree(current: DictConfig, saved: dict, tree: str, kept: list[str]) -> dict:
    """The ``saved`` tree over ``current`` (keys this task no longer has are left out, and named), then the dotted
    ``kept`` keys back from ``current``."""
    merged = cast(dict[str, Any], OmegaConf.to_container(current, resolve=True))
    dropped = _merge_saved(merged, saved, tree)
    if dropped:
        print(f"train: the checkpoint's {', '.join(dropped)} no longer exist in this task; left out", file=sys.stderr)
    merged_cfg = OmegaConf.create(merged)
    for key in kept:
        OmegaConf.update(merged_cfg, key, OmegaConf.select(current, key), merge=False)
    return cast(dict[str, Any], OmegaConf.to_container(merged_cfg))


def _select(tree: DictConfig | dict, key: str) -> object:
    """The plain value at a dotted key (None when absent)."""
    value = OmegaConf.select(OmegaConf.create(tree) if isinstance(tree, dict) else tree, key)
    return OmegaConf.to_container(value, resolve=True) if OmegaConf.is_config(value) else value


def _refuse_env_changes(resume: Path, changed: list[str]) -> None:
    """An exact resume restores the checkpoint's env state, which holds values built from its env settings (the
    reward manager's scaled weights, numbers terms keep): other settings would hold only in part, so need fresh envs."""
    if changed:
        raise RunConfigError(
            f"train.resume={str(resume)!r} restores the env's saved state, which would undo part of "
            f"{', '.join(changed)} (the checkpoint was trained with other values); pass train.fresh_envs=true to "
            "continue with them, every env starting a new episode"
        )


def _merge_saved(into: dict, saved: dict, path: str) -> list[str]:
    """Set ``saved``'s values in ``into`` (nested dicts merged, lists and scalars replaced); returns the dotted keys
    of ``saved`` that ``into`` lacks."""
    dropped = []
    for key, value in saved.items():
        if key not in into:
            dropped.append(f"{path}.{key}")
        elif isinstance(value, dict) and isinstance(into[key], dict):
            dropped += _merge_saved(into[key], value, f"{path}.{key}")
        else:
            into[key] = value
    return dropped


def _run_dir(cfg: DictConfig, variant: str, resume: Path | None, checkpoint: dict | None) -> Path:
    """A new run's folder, ``<log_dir>/<variant>/<run_name or time stamp>``. A resumed run goes on in the folder
    ``train.run_name`` names when one is given (a continuation under its own name), else in its checkpoint's folder;
    when that folder already holds a later checkpoint, in a new sibling ``<run>_resumed_<it>`` instead, so that no
    later checkpoint of another history is overwritten."""
    named = Path(cfg.train.log_dir) / variant / cfg.train.run_name if cfg.train.run_name else None
    if resume is None or checkpoint is None:
        return named or Path(cfg.train.log_dir) / variant / time.strftime("%Y%m%d-%H%M%S")
    folder = named if named is not None and named.resolve() != resume.parent.resolve() else resume.parent
    iteration = int(checkpoint["iter"])
    existing = folder.iterdir() if folder.is_dir() else ()
    saved = [int(match[1]) for path in existing if (match := CHECKPOINT_NAME.match(path.name))]
    if max(saved, default=iteration) <= iteration:
        return folder
    base = folder.with_name(f"{folder.name}_resumed_{iteration}")
    candidate, copy = base, 1
    while candidate.exists():
        copy += 1
        candidate = base.with_name(f"{base.name}_{copy}")
    return candidate


def resume_command(cfg: DictConfig, checkpoint: Path, iterations: int, num_envs: int) -> str:
    """The command line that continues ``checkpoint`` for ``iterations`` more iterations with this run's settings:
    the command line's overrides (under Hydra) with the task, env count, device and seed made explicit."""
    fixed = {
        "task": cfg.task.name,
        "env.num_envs": str(num_envs),
        "sim.device": str(cfg.sim.device),
        "seed": str(cfg.seed),
        "train.resume": str(checkpoint),
        "train.max_iterations": str(iterations),
    }
    overrides = [
        override
        for override in _command_line_overrides()
        if override.split("=", 1)[0].lstrip("+~") not in (*fixed, "train.fresh_envs")
    ]
    words = ["python", "train.py", *(f"{key}={value}" for key, value in fixed.items()), *overrides]
    return " ".join(shlex.quote(word) for word in words)


def _command_line_overrides() -> list[str]:
    from hydra.core.hydra_config import HydraConfig

    return list(HydraConfig.get().overrides.task) if HydraConfig.initialized() else []


def _print_summary(
    cfg: DictConfig, outcome: TrainOutcome, exported: Path | None, more: int, num_envs: int, exact: bool
) -> None:
    """Where the run ended and what to do next with it; ``more`` is the iteration count of the resume command
    (what was left of the run, or as many as it ran), ``exact`` whether the checkpoint holds the env state."""
    checkpoint = outcome.checkpoint
    if outcome.stopped_by == "time budget":
        print(
            f"train: stopped on the time budget (train.max_minutes={cfg.train.max_minutes}) after iteration "
            f"{checkpoint.stem.removeprefix('model_')}",
            flush=True,
        )
    elif outcome.stopped_by is not None:
        print(f"train: stopped by {outcome.stopped_by} after iteration {checkpoint.stem.removeprefix('model_')}")
    policy = exported / "policy.pt" if exported is not None else checkpoint
    state = (
        "env state included: resumes exactly"
        if exact
        else "no env state (several ranks): resume it with train.fresh_envs=true"
    )
    fresh = "" if exact else " train.fresh_envs=true"
    lines = [
        f"last checkpoint: {checkpoint} ({state})",
        f"exported policy: {exported}"
        if exported is not None
        else f"export it: python -m tac_loco.export {shlex.quote(str(checkpoint))}",
        f"play:     python play.py task={cfg.task.name} play.policy={shlex.quote(str(policy))}",
        f"evaluate: python evaluate.py task={cfg.task.name} eval.policy={shlex.quote(str(checkpoint))}",
        f"resume:   {resume_command(cfg, checkpoint, more, num_envs)}{fresh}",
        "(interval checkpoints hold no env state: resume them with train.fresh_envs=true)",
    ]
    print("train: done\n  " + "\n  ".join(lines), flush=True)


register_agent_group(Path(__file__).resolve().parent / "tasks" / "task")
register_env_group(Path(__file__).resolve().parent / "tasks" / "task")


@hydra.main(config_path="tasks", config_name="config", version_base=None)
def main(cfg: DictConfig) -> None:
    torch.backends.cudnn.deterministic = True
    with input_errors_exit():
        outcome = run(cfg)
    if outcome.stopped_by in ("SIGINT", "SIGTERM"):
        sys.exit(128 + signal.Signals[outcome.stopped_by].value)


if __name__ == "__main__":
    main()
