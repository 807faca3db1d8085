"""Where a policy's raw action for one action term lies against the clip the env applies to it.

    python -m tac_loco.eval.action_saturation POLICY [POLICY ...] \\
        [--task TacLoco-Go2-WX250s-Tactile-v0] [--term gripper] [--steps 200] [--num-envs 32] [--device cpu]

Prints one JSON line per policy (an exported ``policy.pt``, a training checkpoint or a built-in name): the
deterministic action's mean and quantiles over ``steps`` steps of ``num_envs`` envs, the share of them beyond the
term's clip, and, for a training checkpoint, the term's exploration std. When nearly every sampled action lies beyond
the clip, the env sees the same clipped action whatever was sampled, so the advantages carry no signal about the
term's mean and PPO cannot move it, whatever the reward says about that action (docs/results.md, "The gripper action
beyond its clip").
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import TYPE_CHECKING, Any

import torch

from tac_loco.inspect import stdout_to_stderr
from tac_loco.launch import make_task_env, task_env_cfg
from tac_loco.policies import Policy, check_policy, make_policy

if TYPE_CHECKING:
    from tac_loco.envs import ManagerBasedRlEnv

STD_KEY = "distribution.std_param"
"""rsl_rl 5.5's actor parameter of the per-action exploration std, in a training checkpoint's ``actor_state_dict``."""
QUANTILES = (0.05, 0.5, 0.95)


def term_columns(env: ManagerBasedRlEnv, term: str) -> slice:
    """The columns of action term ``term`` in ``env``'s action; ``ValueError`` naming the allowed terms."""
    slices = env.action_manager.term_slices
    if term not in slices:
        raise ValueError(f"action term {term!r} is not in this task; allowed: {sorted(slices)}")
    return slices[term]


def raw_action_stats(env: ManagerBasedRlEnv, policy: Policy, term: str, steps: int) -> dict[str, Any]:
    """Statistics of ``policy``'s raw (pre-clip) actions for ``term`` over ``steps`` env steps from a reset: mean,
    ``QUANTILES`` and the share of the (steps x num_envs x term dims) values outside the term's clip (None for a term
    without one)."""
    columns = term_columns(env, term)
    clip = env.action_manager.term(term).cfg.clip
    values = []
    obs, _ = env.reset()
    with torch.no_grad():
        for _ in range(steps):
            actions = policy(obs)
            values.append(actions[:, columns].flatten().clone())
            obs, _, _, _ = env.step(actions)
    raw = torch.cat(values).float()
    quantiles = torch.quantile(raw, torch.tensor(QUANTILES, device=raw.device)).tolist()
    beyond = None if clip is None else ((raw < clip[0]) | (raw > clip[1])).float().mean().item()
    return {
        "term": term,
        "clip": None if clip is None else list(clip),
        "mean": raw.mean().item(),
        "quantiles": {f"p{round(100 * q):02d}": value for q, value in zip(QUANTILES, quantiles, strict=True)},
        "beyond_clip": beyond,
    }


def exploration_std(policy: str, columns: slice) -> list[float] | None:
    """The exploration std of ``columns`` in a training checkpoint; None for an export or a built-in policy (they act
    deterministically and carry no std)."""
    path = Path(policy)
    if not path.is_file():
        return None
    try:
        checkpoint = torch.load(path, map_location="cpu", weights_only=False)
    except RuntimeError:
        return None
    if not isinstance(checkpoint, dict) or STD_KEY not in checkpoint.get("actor_state_dict", {}):
        return None
    return checkpoint["actor_state_dict"][STD_KEY][columns].tolist()


def main(argv: list[str] | None = None) -> list[dict[str, Any]]:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("policies", nargs="+", metavar="POLICY")
    parser.add_argument("--task", default="TacLoco-Go2-WX250s-Tactile-v0", help="gymnasium id of the policies' task")
    parser.add_argument("--term", default="gripper", help="the action term to look at")
    parser.add_argument("--steps", type=int, default=200)
    parser.add_argument("--num-envs", type=int, default=32)
    parser.add_argument("--device", default="cpu")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    for name in ("steps", "num_envs"):
        if getattr(args, name) < 1:
            parser.error(f"--{name.replace('_', '-')} must be >= 1, got {getattr(args, name)}")
    names = [check_policy("POLICY", policy) for policy in args.policies]
    terms = task_env_cfg(args.task).actions  # the task id and the term, checked before the (slow) env build
    if args.term not in terms:
        parser.error(f"--term {args.term!r} is not an action term of {args.task}; allowed: {sorted(terms)}")
    with stdout_to_stderr():  # Warp and the runner print to stdout; the JSON lines stand alone there
        env = make_task_env(args.task, args.num_envs, args.device, seed=args.seed)
    columns = term_columns(env, args.term)
    rows = []
    for name in names:
        torch.manual_seed(args.seed)
        row = {"policy": name, "task": args.task, "steps": args.steps, "num_envs": args.num_envs}
        with stdout_to_stderr():
            row |= raw_action_stats(env, make_policy("POLICY", name, env), args.term, args.steps)
        row["exploration_std"] = exploration_std(name, columns)
        print(json.dumps(row), flush=True)
        rows.append(row)
    return rows


if __name__ == "__main__":
    main()
