"""A training checkpoint without its env state, small enough to keep in git and move between machines.

    python -m tac_loco.rl.slim logs/tac_loco/<run>/model_278.pt runs/tac_loco/<run>/model_278.pt

A run's last checkpoint carries the state of every env (``tac_loco.envs.snapshot``, ~465 MB at 4096 envs) so that
it resumes bit for bit on the same machine. The learner alone (actor, critic, optimiser, iteration, learning rate,
config) is ~10 MB; it resumes with ``train.fresh_envs=true``, every env starting a new episode.
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path

from tac_loco.rl.checkpoint import load_checkpoint
from tac_loco.utils.atomic import atomic_torch_save


def slim_checkpoint(source: str | os.PathLike[str], target: str | os.PathLike[str]) -> bool:
    """Write ``source`` without ``infos["env_state"]`` to ``target`` (atomically); True when it had an env state."""
    checkpoint = load_checkpoint(source, "source")
    had_env_state = checkpoint.get("infos", {}).pop("env_state", None) is not None
    Path(target).parent.mkdir(parents=True, exist_ok=True)
    atomic_torch_save(checkpoint, target)
    return had_env_state


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("source", help="a training checkpoint (model_<it>.pt)")
    parser.add_argument("target", help="where the slim copy goes (its folder is created)")
    args = parser.parse_args(argv)
    dropped = slim_checkpoint(args.source, args.target)
    size_mb = Path(args.target).stat().st_size / 1e6
    print(f"{args.target}: {size_mb:.1f} MB ({'env state dropped' if dropped else 'had no env state'})")


if __name__ == "__main__":
    main()
