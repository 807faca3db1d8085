"""``evaluate(cfg)``: the whole evaluation behind ``evaluate.py``, from the run config to the JSON summary and PNGs.

Every config value is checked before the env is built; outputs are written atomically, so a failed run leaves the
previous files in place.
"""

from __future__ import annotations

import dataclasses
import json
import os
import sys
from pathlib import Path
from typing import Any

from omegaconf import DictConfig

from tac_loco.env_tree import env_cfg_transform, run_env_changes
from tac_loco.eval.metrics import headline, summarize
from tac_loco.eval.plots import plot_retention, write_plots
from tac_loco.eval.rollout import (
    GraspProbe,
    PullProbe,
    SlipProbe,
    TraceProbe,
    TrackingProbe,
    check_evaluable,
    run_episodes,
)
from tac_loco.eval.scenario import CfgTransform, Scenario, chain
from tac_loco.launch import make_task_env, resolve_device
from tac_loco.policies import BUILTIN_POLICIES, check_policy, make_policy
from tac_loco.rl.checkpoint import LATENTS
from tac_loco.run_checks import RunConfigError, check_positive_int, check_run_cfg
from tac_loco.utils.atomic import atomic_write_text

GPU_NUM_ENVS = 4096
CPU_NUM_ENVS = 4
"""``env.num_envs=null``: this many envs (at most ``eval.episodes``) on a GPU / on the CPU."""


def check_output_folder(key: str, path: object) -> Path | None:
    """An existing, writable folder (or None when unset); otherwise ``RunConfigError`` naming ``key``."""
    if path is None or str(path) == "":
        return None
    folder = Path(str(path))
    if not folder.is_dir():
        raise RunConfigError(f"{key}={str(path)!r} is not an existing folder; create it first")
    if not os.access(folder, os.W_OK):
        raise RunConfigError(f"{key}={str(path)!r} is not writable")
    return folder


def check_latent(latent: object, policy_name: str) -> str:
    """``eval.latent`` as one of ``LATENTS``; the privileged one only for a checkpoint (a built-in policy has no
    latent), else ``RunConfigError`` naming the key and the allowed values."""
    if latent not in LATENTS:
        raise RunConfigError(f"eval.latent={latent!r} is not one of {list(LATENTS)}")
    if latent != "history" and policy_name in BUILTIN_POLICIES:
        raise RunConfigError(
            f"eval.latent={latent} needs a training checkpoint as eval.policy, got the built-in {policy_name!r}; "
            "allowed for it: history"
        )
    return str(latent)


def evaluate(cfg: DictConfig, cfg_transform: CfgTransform | None = None) -> dict[str, Any]:
    """Run ``cfg.eval.episodes`` counted episodes of ``cfg.task`` and return the summary (also printed, and written
    to ``eval.out`` / ``eval.plot`` / ``eval.plots_dir`` when set). The env config is the task's with the ``env``
    tree's overrides (the summary's ``env_changes``), then the scenario's edits; ``cfg_transform`` further edits it
    after those (not recorded)."""
    check_run_cfg(cfg, "evaluate")
    policy_name = check_policy("eval.policy", cfg.eval.policy)
    latent = check_latent(cfg.eval.latent, policy_name)
    scenario = Scenario.from_eval_cfg(cfg.eval)
    env_transform = env_cfg_transform(cfg)
    plots_dir = check_output_folder("eval.plots_dir", cfg.eval.plots_dir)
    episodes = int(cfg.eval.episodes)
    device = resolve_device(cfg.sim.device)
    num_envs = cfg.env.num_envs or min(episodes, CPU_NUM_ENVS if device == "cpu" else GPU_NUM_ENVS)
    traced = check_positive_int("eval.traces", cfg.eval.traces, allow_null=False)
    assert traced is not None  # allow_null=False
    first_round = min(num_envs, episodes)
    if traced > first_round:
        print(
            f"evaluate: tracing {first_round} rollouts, not eval.traces={traced}: only {first_round} envs count in "
            f"the first round (env.num_envs={num_envs}, eval.episodes={episodes})",
            file=sys.stderr,
            flush=True,
        )
        traced = first_round

    transform = chain(env_transform, scenario.transform(), cfg_transform)
    env = make_task_env(cfg.task.id, num_envs, device, seed=cfg.seed, cfg_transform=transform)
    monitor, object_pull = check_evaluable(env, cfg.task.id)
    policy = scenario.wrap_policy(make_policy("eval.policy", policy_name, env, latent), env)
    grasp, tracking, pull = GraspProbe(env, monitor), TrackingProbe(env), PullProbe(env, object_pull)
    slip, traces = SlipProbe(env, monitor), TraceProbe(env, traced)
    run_episodes(env, policy, episodes, [grasp, tracking, pull, slip, traces])

    per_episode = grasp.collect()
    ended_by = per_episode.pop("ended_by")
    per_episode.update(tracking.collect())
    per_episode.update(pull.collect())
    per_episode.update(slip.collect())
    header = {
        "task": cfg.task.name,
        "task_id": cfg.task.id,
        "policy": policy_name,
        "latent": latent,
        "seed": cfg.seed,
        "device": device,
        "num_envs": env.num_envs,
        "scenario": dataclasses.asdict(scenario),
        "env_changes": run_env_changes(cfg),
    }
    summary = summarize(header, per_episode, ended_by, env.termination_manager.term_names, traces.traces)
    _write_outputs(cfg, summary, plots_dir)
    print(json.dumps(headline(summary)), flush=True)
    return summary


def _write_outputs(cfg: DictConfig, summary: dict[str, Any], plots_dir: Path | None) -> None:
    written = []
    if cfg.eval.out:
        written.append(atomic_write_text(cfg.eval.out, json.dumps(summary, indent=1, allow_nan=False)))
    if cfg.eval.plot:
        written.append(plot_retention([summary], cfg.eval.plot))
    if plots_dir is not None:
        written += write_plots(summary, plots_dir).values()
    for path in written:
        print(f"evaluate: wrote {path}", file=sys.stderr, flush=True)
