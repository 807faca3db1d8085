"""``OnPolicyRunner`` whose final checkpoint carries the resolved config and the env's full state, so ``resume``
continues bit for bit: a 2-iteration run resumed for 1 ends with the parameters of a 3-iteration run."""

from __future__ import annotations

import os
import time
from typing import Any

import torch
import torch.distributed
from rsl_rl.runners import OnPolicyRunner

from tac_loco.envs import snapshot
from tac_loco.launch import torchrun_ranks


class _TimeBudgetSpent(Exception):
    """Raised after the iteration that spent the wall-clock budget, once it is logged."""


class TacLocoRunner(OnPolicyRunner):
    """Adds to every checkpoint the resolved run config and the adaptive learning rate (rsl_rl keeps it outside the
    optimizer state); the last checkpoint of a ``learn`` call also carries ``env_state`` (``tac_loco.envs.snapshot``).

    Interval checkpoints leave the env state out: it grows with the env count (about 113 KB per env for the tactile
    task, 465 MB at 4096 envs) and only the checkpoint a run is resumed from needs it. A distributed run's
    checkpoints (written by rank 0) never hold it, since every rank simulates envs of its own.
    """

    def __init__(self, env, train_cfg: dict, log_dir: str | None, device: str, run_config: dict[str, Any]) -> None:
        super().__init__(env, train_cfg, log_dir=log_dir, device=device)
        self.run_config = run_config
        self._learning_until: int | None = None
        """The last iteration of the ``learn`` call in progress; None outside one (every save is then final)."""

    def learn(
        self, num_learning_iterations: int, init_at_random_ep_len: bool = False, max_seconds: float | None = None
    ) -> None:
        """rsl_rl's loop; with ``max_seconds`` it stops after the first iteration that ends past that wall-clock
        budget (all ranks at the same iteration) and writes the final checkpoint as a finished run does."""
        log = self.logger.log
        self._learning_until = self.current_learning_iteration + num_learning_iterations - 1
        deadline = None if max_seconds is None else time.monotonic() + max_seconds

        def log_then_check_budget(**kwargs: Any) -> None:
            log(**kwargs)
            if deadline is not None and self._all_ranks_agree(time.monotonic() >= deadline):
                raise _TimeBudgetSpent

        self.logger.log = log_then_check_budget
        try:
            super().learn(num_learning_iterations, init_at_random_ep_len=init_at_random_ep_len)
        except _TimeBudgetSpent:
            self._learning_until = None
            if self.logger.writer is not None:
                self.save(os.path.join(self.logger.log_dir, f"model_{self.current_learning_iteration}.pt"))
                self.logger.stop_logging_writer()
        finally:
            self.logger.log = log
            self._learning_until = None

    def _configure_multi_gpu(self) -> None:
        """rsl_rl's rank set-up (NCCL, one GPU per rank) on CUDA; on the CPU the same ranks over gloo, so
        ``torchrun`` runs the whole multi-GPU path (parameter broadcast, gradient and KL averaging) without a GPU."""
        ranks = torchrun_ranks()
        if ranks.world_size == 1 or self.device != "cpu":
            super()._configure_multi_gpu()
            return
        self.is_distributed = True
        self.gpu_global_rank, self.gpu_local_rank, self.gpu_world_size = ranks
        self.cfg["multi_gpu"] = dict(global_rank=ranks.rank, local_rank=ranks.local_rank, world_size=ranks.world_size)
        if not torch.distributed.is_initialized():
            torch.distributed.init_process_group(backend="gloo", rank=ranks.rank, world_size=ranks.world_size)

    def _all_ranks_agree(self, spent: bool) -> bool:
        """True when any rank has spent its budget, so every rank leaves the loop at the same iteration."""
        if not self.is_distributed:
            return spent
        flag = torch.tensor(float(spent), device=self.device)
        torch.distributed.all_reduce(flag, op=torch.distributed.ReduceOp.MAX)
        return bool(flag.item())

    def save(self, path: str, infos: dict | None = None) -> None:
        """rsl_rl saves every ``save_interval`` iterations inside its loop and once after it; the env state goes
        only into saves of the loop's last iteration (or outside ``learn``)."""
        extra = {"config": self.run_config, "learning_rate": self.alg.learning_rate}
        final = self._learning_until is None or self.current_learning_iteration >= self._learning_until
        if final and not self.is_distributed:
            extra["env_state"] = snapshot.capture(self.env)
        super().save(path, {**(infos or {}), **extra})

    def resume(self, path: str, fresh_envs: bool = False) -> None:
        """Load a checkpoint of this run's config and continue after its last iteration.

        Its env state makes the continuation bit-exact; ``fresh_envs`` restores the learner only and every env
        starts a new episode, which a checkpoint without env state (an interval or a multi-rank one) needs.
        """
        infos = self.load(path, map_location=self.device)
        if not infos or "learning_rate" not in infos:
            raise ValueError(f"train.resume={path!r} is not a tac-loco training checkpoint (no learning_rate in it)")
        if not fresh_envs:
            if self.is_distributed:
                raise ValueError(
                    f"train.resume={path!r} on {self.gpu_world_size} ranks: each rank simulates its own envs and a "
                    "checkpoint holds at most one env state, so pass train.fresh_envs=true (every env starts a new "
                    "episode)"
                )
            if "env_state" not in infos:
                raise ValueError(
                    f"train.resume={path!r} holds no env state (only a run's last checkpoint does), so it cannot "
                    "continue bit for bit; pass train.fresh_envs=true to continue it with every env starting a new "
                    "episode"
                )
            snapshot.restore(self.env, infos["env_state"])
        self.alg.learning_rate = infos["learning_rate"]
        self.current_learning_iteration += 1  # rsl_rl stores the index of the last finished iteration
