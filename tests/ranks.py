"""Run a function on several CPU ranks as ``torchrun`` would (gloo), for tests of the multi-GPU code paths."""

from __future__ import annotations

import os
import socket
from collections.abc import Callable
from pathlib import Path

import torch
import torch.distributed
import torch.multiprocessing


def _free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


def _rank_main(rank: int, world_size: int, port: int, fn: Callable[..., object], out_dir: Path, args: tuple) -> None:
    os.environ.update(MASTER_ADDR="127.0.0.1", MASTER_PORT=str(port), WORLD_SIZE=str(world_size), RANK=str(rank),
                      LOCAL_RANK=str(rank))
    torch.set_num_threads(1)
    try:
        torch.save(fn(rank, *args), out_dir / f"rank{rank}.pt")
    finally:
        if torch.distributed.is_initialized():
            torch.distributed.destroy_process_group()


def spawn_ranks(fn: Callable[..., object], world_size: int, out_dir: Path, *args: object) -> list:
    """``fn(rank, *args)`` in ``world_size`` processes with torchrun's variables set; returns what each rank
    returned (saved under ``out_dir``).

    ``fn`` must be importable (a module-level function), since the processes are spawned."""
    torch.multiprocessing.spawn(_rank_main, args=(world_size, _free_port(), fn, out_dir, args), nprocs=world_size)
    return [torch.load(out_dir / f"rank{rank}.pt", weights_only=False) for rank in range(world_size)]
