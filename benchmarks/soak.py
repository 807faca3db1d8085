"""Soak test of the tactile task: random actions for many env-steps, counting crashes and non-finite resets.

    python benchmarks/soak.py --num-envs 4096 --env-steps 100000000 --device cuda:0

Every control step draws uniform actions in [-1, 1] for every joint, the gripper included, while the task's own
spring-damper pull acts on the object (its stiffness, damping and release threshold drawn per episode). An env whose
state goes non-finite or spins past ``physics.max_joint_speed`` is terminated and reset by the env itself
(``nonfinite``); the soak counts those resets, the episodes, and whether any exception ended the run. Prints one
JSON line on stdout and a progress line on stderr every tenth of the run.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
import traceback

import gymnasium
import torch

import tac_loco.tasks  # noqa: F401  (registers the task ids)
from tac_loco.envs import ManagerBasedRlEnv
from tac_loco.inspect import device_name, stdout_to_stderr
from tac_loco.managers.termination_manager import NONFINITE, NONFINITE_ACTION


def main(argv: list[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--task", default="TacLoco-Go2-WX250s-Tactile-v0")
    parser.add_argument("--num-envs", type=int, default=4)
    parser.add_argument("--env-steps", type=int, default=2000, help="total env-steps (control steps x envs)")
    parser.add_argument("--device", default="cuda:0" if torch.cuda.is_available() else "cpu")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument(
        "--max-minutes", type=float, default=None, help="stop early after this wall-clock time, reporting the counts"
    )
    args = parser.parse_args(argv)
    if args.num_envs < 1 or args.env_steps < args.num_envs:
        raise SystemExit("--num-envs must be >= 1 and --env-steps at least --num-envs")
    if args.max_minutes is not None and args.max_minutes <= 0:
        raise SystemExit(f"--max-minutes must be > 0, got {args.max_minutes}")
    deadline = float("inf") if args.max_minutes is None else time.perf_counter() + 60.0 * args.max_minutes

    steps = args.env_steps // args.num_envs
    error = None
    start = time.perf_counter()
    with stdout_to_stderr():
        torch.manual_seed(args.seed)
        env = gymnasium.make(args.task, num_envs=args.num_envs, device=args.device).unwrapped
        assert isinstance(env, ManagerBasedRlEnv)
        names = env.termination_manager.term_names
        columns = torch.tensor([names.index(NONFINITE), names.index(NONFINITE_ACTION)], device=env.device)
        nonfinite = torch.zeros(2, dtype=torch.long, device=env.device)
        episodes = torch.zeros((), dtype=torch.long, device=env.device)
        finite_outputs = torch.ones((), dtype=torch.bool, device=env.device)
        done_steps = 0
        try:
            for step in range(steps):
                actions = torch.rand(args.num_envs, env.num_actions, device=env.device) * 2.0 - 1.0
                obs, rewards, dones, _ = env.step(actions)
                nonfinite += env.termination_manager.term_dones[:, columns].sum(dim=0)
                episodes += dones.sum()
                finite_outputs &= torch.isfinite(rewards).all()
                for value in obs.values():
                    finite_outputs &= torch.isfinite(value).all()  # type: ignore[arg-type]  # groups: tensors
                done_steps = step + 1
                if step % max(steps // 10, 1) == 0:
                    print(f"soak: {done_steps * args.num_envs}/{steps * args.num_envs} env-steps", file=sys.stderr)
                if step % 100 == 99 and time.perf_counter() > deadline:
                    print(f"soak: --max-minutes {args.max_minutes} reached, stopping", file=sys.stderr)
                    break
        except Exception as exception:  # noqa: BLE001  (a crash is the finding: report it, keep the counts)
            error = "".join(traceback.format_exception_only(exception)).strip()
            traceback.print_exc()
    elapsed = time.perf_counter() - start
    env_steps = done_steps * args.num_envs
    state, action = (int(count) for count in nonfinite.tolist())
    result = {
        "benchmark": "soak",
        "task": args.task,
        "device": args.device,
        "device_name": device_name(args.device),
        "num_envs": args.num_envs,
        "env_steps": env_steps,
        "env_steps_asked": steps * args.num_envs,
        "episodes": int(episodes),
        "crashes": 0 if error is None else 1,
        "error": error,
        "nonfinite_resets": state,
        "nonfinite_action_resets": action,
        "nonfinite_resets_per_million_env_steps": round(1e6 * state / max(env_steps, 1), 3),
        "rewards_and_observations_finite": bool(finite_outputs),
        "wall_s": round(elapsed, 1),
    }
    print(json.dumps(result), flush=True)
    return result


if __name__ == "__main__":
    main()
