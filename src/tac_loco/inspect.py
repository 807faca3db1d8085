"""What a task is: ``python -m tac_loco.inspect TASK_ID --num-envs 2 --device cpu [--json]``.

Builds the env, steps it once with zero actions and prints the observation groups and dims, the action terms and
dims, the reward groups with each term's weight, the terminations, commands, events and curriculum terms. With
``--json`` it prints one JSON object (what task checks against the paper's tables parse).
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import sys
from collections.abc import Iterator
from typing import Any

import gymnasium
import torch

import tac_loco.tasks  # noqa: F401  (registers the task ids)
from tac_loco.envs import ManagerBasedRlEnv


def describe(env: ManagerBasedRlEnv) -> dict[str, Any]:
    """The task's structure as plain data, plus the result of one zero-action step."""
    cfg = env.cfg
    observations = env.observation_manager
    actions = env.action_manager
    obs, reward, dones, extras = env.step(torch.zeros(env.num_envs, env.num_actions, device=env.device))
    return {
        "task": env.spec.id if env.spec is not None else None,
        "num_envs": env.num_envs,
        "device": str(env.device),
        "physics_dt": env.physics_dt,
        "step_dt": env.step_dt,
        "episode_length_s": env.max_episode_length_s,
        "max_episode_length": env.max_episode_length,
        "observations": {
            group: {
                "dim": list(dims) if isinstance(dims, tuple) else {t: list(s) for t, s in dims.items()},
                "concatenate": cfg.observations[group].concatenate,
                "enable_corruption": cfg.observations[group].enable_corruption,
                "terms": {term: list(shape) for term, shape in observations.term_shapes[group].items()},
            }
            for group, dims in observations.group_dims.items()
        },
        "num_actions": env.num_actions,
        "actions": {
            name: {
                "dim": actions.term_dims[name],
                "joints": list(term.joint_names),
                "scale": term.scale,
                "use_default_offset": term.use_default_offset,
                "clip": term.clip,
            }
            for name, term in cfg.actions.items()
        },
        "commands": {
            name: {
                "dim": list(env.command_manager.get_command(name).shape[1:]),
                "resampling_time_range": term.resampling_time_range,
            }
            for name, term in cfg.commands.items()
        },
        "rewards": {
            group: {term: {"weight": term_cfg.weight} for term, term_cfg in group_cfg.terms.items()}
            for group, group_cfg in cfg.rewards.items()
        },
        "terminations": {name: {"time_out": term.time_out} for name, term in cfg.terminations.items()},
        "events": {
            name: {"mode": term.mode, "interval_range_s": term.interval_range_s} for name, term in cfg.events.items()
        },
        "curriculum": list(cfg.curriculum),
        "step": {
            "obs_finite": all(
                bool(torch.isfinite(value).all())  # type: ignore[arg-type]  # leaves_only=True: tensors only
                for value in obs.values(True, True)
            ),
            "reward_mean": float(reward.mean()),
            "reward_groups_mean": {
                group: float(extras["reward_groups"][:, index].mean()) for index, group in enumerate(cfg.rewards)
            },
            "dones": int(dones.sum()),
        },
    }


def _print_text(description: dict[str, Any]) -> None:
    for key, value in description.items():
        if isinstance(value, dict):
            print(f"{key}:")
            for name, entry in value.items():
                print(f"  {name}: {entry}")
        else:
            print(f"{key}: {value}")


def device_name(device: str | torch.device) -> str:
    """The GPU model a benchmark's JSON line names beside its figures (``"cpu"`` on the CPU)."""
    device = torch.device(device)
    return torch.cuda.get_device_name(device) if device.type == "cuda" else "cpu"


@contextlib.contextmanager
def stdout_to_stderr() -> Iterator[None]:
    """Send everything written to stdout (Warp's and MuJoCo-Warp's native prints included) to stderr."""
    sys.stdout.flush()
    saved = os.dup(1)
    os.dup2(2, 1)
    try:
        yield
    finally:
        sys.stdout.flush()
        os.dup2(saved, 1)
        os.close(saved)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("task_id", help=f"one of {[i for i in gymnasium.registry if i.startswith('TacLoco-')]}")
    parser.add_argument("--num-envs", type=int, default=2)
    parser.add_argument("--device", default="cpu")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    args = parser.parse_args(argv)
    with stdout_to_stderr():  # so that stdout carries the description only
        env = gymnasium.make(args.task_id, num_envs=args.num_envs, device=args.device)
        assert isinstance(env, ManagerBasedRlEnv)  # registered unwrapped (tac_loco.envs.register_task)
        description = describe(env)
    if args.json:
        print(json.dumps(description))
    else:
        _print_text(description)


if __name__ == "__main__":
    main()
