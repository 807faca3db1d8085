"""``OnPolicyRunner`` with a rollout loop free of host syncs (optionally replayed as one CUDA graph), atomic and
safely loaded checkpoints, a clean stop on SIGINT / SIGTERM or a time budget, and final checkpoints that carry the
resolved config and the env's full state, so ``resume`` continues bit for bit: a 2-iteration run resumed for 1 ends
with the parameters of a 3-iteration run.
"""

from __future__ import annotations

import contextlib
import os
import signal
import threading
import time
from collections.abc import Iterator
from typing import Any

import torch
import torch.distributed
from rsl_rl.runners import OnPolicyRunner
from tensordict import TensorDict

from tac_loco.envs import snapshot
from tac_loco.launch import torchrun_ranks
from tac_loco.rl.checkpoint import load_checkpoint
from tac_loco.rl.logger import DeviceLogger
from tac_loco.utils.atomic import atomic_torch_save
from tac_loco.utils.cuda_graph import CapturedGraph

STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)


class TacLocoRunner(OnPolicyRunner):
    """Adds to every checkpoint the resolved run config and the adaptive learning rate (rsl_rl keeps it outside the
    optimizer state); the last checkpoint of a ``learn`` call also carries ``env_state`` (``tac_loco.envs.snapshot``).

    Interval checkpoints leave the env state out: it grows with the env count (about 113 KB per env for the tactile
    task, 465 MB at 4096 envs) and only the checkpoint a run is resumed from needs it. A distributed run's
    checkpoints (written by rank 0) never hold it, since every rank simulates envs of its own.
    """

    current_learning_iteration: int  # set by rsl_rl's constructor

    def __init__(self, env, train_cfg: dict, log_dir: str | None, device: str, run_config: dict[str, Any]) -> None:
        if train_cfg.get("cuda_graph", False) and torch.device(device).type != "cuda":
            raise ValueError(f"cuda_graph=true (train.cuda_graph) needs a CUDA device, got device={device!r}")
        super().__init__(env, train_cfg, log_dir=log_dir, device=device)
        if self.cfg.get("cuda_graph_update", False) and not getattr(self.alg, "graph_update", False):
            raise ValueError(
                f"cuda_graph_update=true (train.cuda_graph_update) replays TwoStreamPPO's update; this task's "
                f"algorithm is {type(self.alg).__name__}: set it to false"
            )
        if self.cfg.get("tf32", False) and str(device).startswith("cuda"):
            torch.backends.cuda.matmul.allow_tf32 = True
            torch.backends.cudnn.allow_tf32 = True
        self.logger = DeviceLogger(
            log_dir=log_dir,
            cfg=self.cfg,
            env_cfg=self.env.cfg,
            num_envs=self.env.num_envs,
            is_distributed=self.is_distributed,
            gpu_world_size=self.gpu_world_size,
            gpu_global_rank=self.gpu_global_rank,
            device=self.device,
        )
        self.run_config = run_config
        self._learning_until: int | None = None
        """The last iteration of the ``learn`` call in progress; None outside one (every save is then final)."""
        self.stopped_by: str | None = None
        """Why the last ``learn`` ended early: "time budget", "SIGINT", "SIGTERM" or "another rank" (whose stop
        every rank follows); None when it ran through."""
        self.last_checkpoint: str | None = None
        """The path of the last checkpoint written (on rank 0; None elsewhere or before any save)."""
        self.iteration_times: list[tuple[float, float]] = []
        """(collection, learning) seconds of each iteration of the last ``learn`` call."""
        self.rollout_graphs: dict[Any, CapturedGraph[tuple[TensorDict, torch.Tensor | None]]] = {}
        """With ``cuda_graph``: the captured rollout per ``rollout_variant`` of the algorithm (the host-side branch
        its ``act`` takes in an iteration, e.g. TwoStreamPPO's adaptation iterations), captured on first use."""
        self._eager_rollouts = 0

    def learn(
        self, num_learning_iterations: int, init_at_random_ep_len: bool = False, max_seconds: float | None = None
    ) -> None:
        """rsl_rl 5.5.1's loop, without host syncs inside the rollout: NaN checks and episode statistics stay on
        the device and are read once per iteration.

        It ends early, after a full iteration and with the final checkpoint a finished run writes (env state
        included), when ``max_seconds`` of wall-clock time have passed or on SIGINT / SIGTERM (a second one aborts
        at once); ``stopped_by`` then says why. Several ranks stop at the same iteration.
        """
        if init_at_random_ep_len:
            self.env.episode_length_buf = torch.randint_like(
                self.env.episode_length_buf, high=int(self.env.max_episode_length)
            )
        obs = self.env.get_observations().to(self.device)
        self.alg.train_mode()
        if self.is_distributed:
            print(f"Synchronizing parameters for rank {self.gpu_global_rank}...")
            self.alg.broadcast_parameters()
        self.logger.init_logging_writer()

        start_it = self.current_learning_iteration
        total_it = start_it + num_learning_iterations
        self._learning_until = total_it - 1
        self.stopped_by = None
        self.iteration_times = []
        deadline = None if max_seconds is None else time.monotonic() + max_seconds
        check_for_nan = self.cfg.get("check_for_nan", True)
        try:
            with _stop_requests() as signals:
                for it in range(start_it, total_it):
                    start = time.time()
                    with torch.inference_mode():
                        obs, nan_found = self._collect(obs, check_for_nan)
                        if nan_found is not None:
                            _raise_on_nan(nan_found, list(map(str, obs.keys())))
                        elif str(self.device).startswith("cuda"):
                            torch.cuda.synchronize(self.device)  # the collection time is the GPU's, not the queue's
                        stop = time.time()
                        collect_time = stop - start
                        start = stop
                        self.alg.compute_returns(obs)
                    with _tensors_kept_in_place(*self._learner_modules()):
                        loss_dict = self.alg.update()
                    stop = time.time()
                    learn_time = stop - start
                    self.current_learning_iteration = it
                    self.iteration_times.append((collect_time, learn_time))
                    self.logger.log(
                        it=it,
                        start_it=start_it,
                        total_it=total_it,
                        collect_time=collect_time,
                        learn_time=learn_time,
                        loss_dict=loss_dict,
                        learning_rate=self.alg.learning_rate,
                        action_std=self.alg.get_policy().output_std,
                        rnd_weight=None,
                    )
                    budget_spent = deadline is not None and time.monotonic() >= deadline
                    if self._all_ranks_agree(budget_spent or bool(signals)):
                        self.stopped_by = signals[0] if signals else "time budget" if budget_spent else "another rank"
                        break
                    if self.logger.writer is not None and it % self.cfg["save_interval"] == 0:
                        self.save(os.path.join(self.logger.log_dir, f"model_{it}.pt"))
            self._learning_until = None
            if self.logger.writer is not None:
                self.save(os.path.join(self.logger.log_dir, f"model_{self.current_learning_iteration}.pt"))
                self.logger.stop_logging_writer()
        finally:
            self._learning_until = None

    def _rollout(self, obs: TensorDict, check_for_nan: bool) -> tuple[TensorDict, torch.Tensor | None]:
        """``num_steps_per_env`` env steps into the storage and the logger; returns the last observations and, with
        ``check_for_nan``, the (G + 2,) flags of where a NaN appeared (``_nan_flags``, or-ed over the steps)."""
        nan_found = None
        for _ in range(self.cfg["num_steps_per_env"]):
            actions = self.alg.act(obs)
            obs, rewards, dones, extras = self.env.step(actions.to(self.env.device))
            if check_for_nan:
                found = _nan_flags(obs, rewards, dones)
                nan_found = found if nan_found is None else nan_found | found
            obs, rewards, dones = (obs.to(self.device), rewards.to(self.device), dones.to(self.device))
            self.alg.process_env_step(obs, rewards, dones, extras)
            self.logger.process_env_step(rewards, dones, extras, None)
        return obs, nan_found

    def _collect(self, obs: TensorDict, check_for_nan: bool) -> tuple[TensorDict, torch.Tensor | None]:
        """One rollout: eager, or with ``cuda_graph`` a replay of the rollout captured for this iteration's variant.

        The first rollout of the runner is eager (it loads every kernel and builds the lazily made buffers, which a
        capture cannot). A replay starts from the env's current observations (``obs`` is those). A capture records
        without running and a replay runs no Python, so after each replay ``env.common_step_counter`` and the
        storage's ``step`` are set as an eager rollout leaves them."""
        if not self.cfg.get("cuda_graph", False) or self._eager_rollouts == 0:
            self._eager_rollouts += 1
            return self._rollout(obs, check_for_nan)
        steps = self.cfg["num_steps_per_env"]
        variant = getattr(self.alg, "rollout_variant", None)
        graph = self.rollout_graphs.get(variant)
        if graph is None:
            graph = self.rollout_graphs[variant] = CapturedGraph(
                lambda: self._rollout(self.env.get_observations(), check_for_nan), str(self.device), self._graph_state
            )
        counter = self.env.common_step_counter
        outputs = graph()
        self.env.common_step_counter = counter + steps
        self.alg.storage.step = steps
        return outputs

    def _graph_state(self) -> dict[str, Any]:
        """The objects whose state a captured rollout carries from one replay to the next (``CapturedGraph``)."""
        return {**self.env.graph_state_roots(), "alg": self.alg, "logger": self.logger}

    def _learner_modules(self) -> list[torch.nn.Module]:
        """The actor and the critic (rsl_rl's PPO and TwoStreamPPO hold both)."""
        return [module for module in (self.alg.actor, self.alg.critic) if isinstance(module, torch.nn.Module)]

    def _configure_multi_gpu(self) -> None:
        """rsl_rl's rank set-up (NCCL, one GPU per rank) on CUDA; on the CPU the same ranks over gloo, so
        ``torchrun`` runs the whole multi-GPU path (parameter broadcast, gradient and KL averaging) without a GPU."""
        ranks = torchrun_ranks()
        if ranks.world_size == 1 or self.device != "cpu":
            super()._configure_multi_gpu()
            return
        self.is_distributed = True
        self.gpu_global_rank, self.gpu_local_rank, self.gpu_world_size = ranks
        self.cfg["multi_gpu"] = {
            "global_rank": ranks.rank,
            "local_rank": ranks.local_rank,
            "world_size": ranks.world_size,
        }
        if not torch.distributed.is_initialized():
            torch.distributed.init_process_group(backend="gloo", rank=ranks.rank, world_size=ranks.world_size)

    def _all_ranks_agree(self, stop: bool) -> bool:
        """True when any rank wants to stop, so every rank leaves the loop at the same iteration (one all-reduce
        per iteration on several ranks)."""
        if not self.is_distributed:
            return stop
        flag = torch.tensor(float(stop), device=self.device)
        torch.distributed.all_reduce(flag, op=torch.distributed.ReduceOp.MAX)
        return bool(flag.item())

    def save(self, path: str, infos: dict | None = None) -> None:
        """rsl_rl's checkpoint layout (``alg.save()`` plus ``iter`` and ``infos``), written atomically: a crash or a
        kill mid-write leaves the previous file under ``path``. The env state goes only into saves of the loop's
        last iteration (or outside ``learn``)."""
        extra = {"config": self.run_config, "learning_rate": self.alg.learning_rate}
        final = self._learning_until is None or self.current_learning_iteration >= self._learning_until
        if final and not self.is_distributed:
            extra["env_state"] = snapshot.capture(self.env)
        saved = self.alg.save()
        saved["iter"] = self.current_learning_iteration
        saved["infos"] = {**(infos or {}), **extra}
        atomic_torch_save(saved, path)
        self.last_checkpoint = path
        self.logger.save_model(path, self.current_learning_iteration)

    def load(
        self, path: str, load_cfg: dict | None = None, strict: bool = True, map_location: str | None = None
    ) -> dict:
        """rsl_rl's ``load`` through the safe loader (``torch.load(weights_only=True)``); returns the infos."""
        return self.load_checkpoint_dict(load_checkpoint(path, "checkpoint", map_location), load_cfg, strict)

    def load_checkpoint_dict(self, checkpoint: dict, load_cfg: dict | None = None, strict: bool = True) -> dict:
        """Restore what ``load_cfg`` selects (everything when None) from a loaded checkpoint; returns its infos."""
        if self.alg.load(checkpoint, load_cfg, strict):
            self.current_learning_iteration = checkpoint["iter"]
        return checkpoint["infos"]

    def resume(self, path: str, fresh_envs: bool = False, checkpoint: dict | None = None) -> None:
        """Load a checkpoint of this run's config (``checkpoint``: already loaded from ``path``) and continue after
        its last iteration.

        Its env state makes the continuation bit-exact; ``fresh_envs`` restores the learner only and every env
        starts a new episode, which a checkpoint without env state (an interval or a multi-rank one) needs.
        """
        if checkpoint is None:
            checkpoint = load_checkpoint(path, "train.resume")
        infos = self.load_checkpoint_dict(checkpoint)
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
                    f"train.resume={path!r} holds no env state (only a run's last checkpoint and an interrupted "
                    "run's one do), so it cannot continue bit for bit; pass train.fresh_envs=true to continue it "
                    "with every env starting a new episode"
                )
            try:
                snapshot.restore(self.env, infos["env_state"])
            except ValueError as error:
                raise ValueError(
                    f"train.resume={path!r}: {error}; the env has changed since the checkpoint was written (by an "
                    "older version of tac-loco), so pass train.fresh_envs=true to continue it with every env "
                    "starting a new episode"
                ) from error
        self.alg.learning_rate = infos["learning_rate"]
        self.current_learning_iteration += 1  # rsl_rl stores the index of the last finished iteration


NAN_MESSAGES = {
    "rewards": "The rewards returned by the environment contain NaN values. This usually indicates a bug in the"
    " environment's reward computation.",
    "dones": "The dones returned by the environment contain NaN values. This usually indicates a bug in the"
    " environment's termination logic.",
}
"""rsl_rl's ``check_nan`` texts; the one for an observation group is ``_observation_nan_message``."""


def _nan_flags(obs: TensorDict, rewards: torch.Tensor, dones: torch.Tensor) -> torch.Tensor:
    """(G + 2,) bool on the device: NaN in each observation group, in the rewards, in the dones."""
    tensors = [*obs.values(), rewards]
    if dones.is_floating_point():
        tensors.append(dones)
    flags = [torch.isnan(tensor).any() for tensor in tensors]  # type: ignore[arg-type]  # rsl_rl's groups: tensors
    if not dones.is_floating_point():
        flags.append(torch.zeros((), dtype=torch.bool, device=rewards.device))  # bool / int dones cannot be NaN
    return torch.stack(flags)


def _observation_nan_message(group: str) -> str:
    return (
        f"The observation group '{group}' returned by the environment contains NaN values. This usually indicates"
        " a bug in the environment's step() or reset() function."
    )


def _raise_on_nan(found: torch.Tensor, groups: list[str]) -> None:
    """rsl_rl's ``check_nan`` error for the first source (observation groups, rewards, dones) that held a NaN in
    any step of the rollout; one host transfer."""
    flags = found.tolist()
    for source, flag in zip([*groups, "rewards", "dones"], flags, strict=True):
        if flag:
            raise ValueError(NAN_MESSAGES.get(source) or _observation_nan_message(source))


@contextlib.contextmanager
def _tensors_kept_in_place(*modules: torch.nn.Module) -> Iterator[None]:
    """During the block, a buffer that a module rebinds to a new tensor is afterwards copied into its old tensor and
    bound again: rsl_rl's ``EmpiricalNormalization.update`` assigns a new ``_std``, and a captured rollout reads the
    old one's memory."""
    kept = [
        (module, name, tensor)
        for root in modules
        for module in root.modules()
        for name, tensor in module._buffers.items()
        if tensor is not None
    ]
    yield
    with torch.no_grad():
        for module, name, tensor in kept:
            current = module._buffers[name]
            if current is not tensor and current is not None:
                tensor.copy_(current)
                module._buffers[name] = tensor


@contextlib.contextmanager
def _stop_requests() -> Iterator[list[str]]:
    """During the block, SIGINT and SIGTERM append their name to the yielded list instead of killing the process,
    and put back the previous handlers, so a second one acts at once (Ctrl-C: KeyboardInterrupt). Off the main
    thread (where Python cannot install handlers) the list stays empty."""
    requests: list[str] = []
    if threading.current_thread() is not threading.main_thread():
        yield requests
        return
    previous = {sig: signal.getsignal(sig) for sig in STOP_SIGNALS}

    def restore() -> None:
        for sig, handler in previous.items():
            signal.signal(sig, handler)

    def request_stop(signum: int, frame: Any) -> None:
        name = signal.Signals(signum).name
        requests.append(name)
        restore()
        message = f"{name} received: stopping after this iteration with a resumable checkpoint"
        print(f"\ntrain: {message} ({name} again aborts at once)", flush=True)

    for sig in STOP_SIGNALS:
        signal.signal(sig, request_stop)
    try:
        yield requests
    finally:
        restore()
