"""rsl_rl's training logger without host syncs in the rollout: episode statistics and ``extras["log"]`` are
accumulated on the device at every env step and brought to the host once per iteration, in ``log``.

rsl_rl 5.5.1's ``Logger.process_env_step`` calls ``nonzero()`` and ``.cpu()`` at every step (a stall of the GPU
pipeline each time) and keeps a list of every step's log dict. ``DeviceLogger`` keeps, on the device:

- the running reward sum and length of every env (as rsl_rl);
- ring buffers of the reward sum and length of the last 100 finished episodes: the content and order of rsl_rl's
  ``deque(maxlen=100)``; when more than 100 episodes end in one step, the last 100 in env order are kept;
- per ``extras["log"]`` key, the sum of its per-step values and the number of steps that count. A key with an
  entry in ``extras["log_counts"]`` counts in a step when that count is > 0 (the env's mean over the envs that reset
  then); a key without one (a per-step value) always counts; a key absent from a step does not count there.

``log`` turns that into what rsl_rl's ``Logger.log`` reads (its deques and one log dict holding the means) and calls
it, so tensorboard and the console get the same keys and values as with rsl_rl's logger (up to float rounding: the
sums are float64 here, rsl_rl averages float32).
"""

from __future__ import annotations

from collections import deque
from collections.abc import Mapping
from typing import Any

import torch
from rsl_rl.utils.logger import Logger

FINISHED_EPISODES = 100
"""Length of rsl_rl's reward and episode-length deques: the console's "Mean reward" covers that many episodes."""


class DeviceLogger(Logger):
    """``rsl_rl.utils.logger.Logger`` whose per-step bookkeeping is device arithmetic only."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        if self.cfg["algorithm"].get("rnd_cfg"):
            raise ValueError("DeviceLogger does not support RND (algorithm.rnd_cfg); TwoStreamPPO refuses it too")
        n = self.num_envs
        self._episodes = torch.zeros(2, FINISHED_EPISODES + n, device=self.device)
        """Rows (reward sum, length); columns [:100] are the ring, the others a per-env dump for episodes that end
        in a step but are not among its last 100, so every scatter index is distinct."""
        self._finished = torch.zeros((), dtype=torch.long, device=self.device)
        """Episodes finished since the start: the next ring slot is ``_finished % 100``."""
        self._dump_columns = FINISHED_EPISODES + torch.arange(n, device=self.device)
        self._extras_rows: dict[str, int] = {}
        """``extras["log"]`` key -> row of the accumulators, in the order the keys first appeared."""
        self._extras_sums = torch.zeros(0, dtype=torch.float64, device=self.device)
        self._extras_counts = torch.zeros(0, dtype=torch.float64, device=self.device)
        self._layouts: dict[tuple[tuple[str, ...], tuple[bool, ...], tuple[int, ...]], tuple[torch.Tensor, ...]] = {}
        """Per (keys, counted, sizes) of a step's log dict: cached index tensors of its scatter into the rows."""

    def process_env_step(
        self,
        rewards: torch.Tensor,
        dones: torch.Tensor,
        extras: dict,
        intrinsic_rewards: torch.Tensor | None = None,
    ) -> None:
        """Add one env step (rewards (N,), dones (N,)) to the device buffers; no host sync."""
        if self.writer is None:
            return
        if intrinsic_rewards is not None:
            raise ValueError("DeviceLogger does not support intrinsic (RND) rewards")
        log = extras["episode"] if "episode" in extras else extras.get("log")
        if log:
            self._accumulate_extras(log, extras.get("log_counts", {}))
        self.cur_reward_sum += rewards
        self.cur_episode_length += 1
        done = dones > 0
        self._record_finished(done)
        self.cur_reward_sum.masked_fill_(done, 0.0)
        self.cur_episode_length.masked_fill_(done, 0.0)

    def _record_finished(self, done: torch.Tensor) -> None:
        """Write the finished episodes of this step into the ring, in env order, keeping the last 100."""
        position = torch.cumsum(done, dim=0) - 1  # order of each finished env among this step's finished ones
        num_done = position[-1] + 1
        keep = done & (position >= num_done - FINISHED_EPISODES)
        slot = torch.where(keep, (self._finished + position) % FINISHED_EPISODES, self._dump_columns)
        self._episodes.index_copy_(1, slot, torch.stack((self.cur_reward_sum, self.cur_episode_length)))
        self._finished += num_done

    def _accumulate_extras(self, log: Mapping[str, Any], counts: Mapping[str, torch.Tensor]) -> None:
        """Add each entry's values, weighted by whether it counts this step, to its row's sum and count."""
        values = [torch.as_tensor(value, device=self.device).reshape(-1) for value in log.values()]
        keys = tuple(log)
        counted = tuple(key in counts for key in keys)
        sizes = tuple(value.numel() for value in values)
        layout = self._layouts.get((keys, counted, sizes))
        if layout is None:
            layout = self._layouts[(keys, counted, sizes)] = self._layout(keys, counted, sizes)
        element_rows, element_keys, counted_keys = layout
        weights = torch.ones(len(keys), dtype=torch.float64, device=self.device)
        if counted_keys.numel():
            present = torch.stack([counts[key].to(self.device) for key, c in zip(keys, counted, strict=True) if c])
            weights[counted_keys] = (present > 0).double()
        element_weights = weights[element_keys]
        self._extras_sums.index_add_(0, element_rows, torch.cat(values).double() * element_weights)
        self._extras_counts.index_add_(0, element_rows, element_weights)

    def _layout(
        self, keys: tuple[str, ...], counted: tuple[bool, ...], sizes: tuple[int, ...]
    ) -> tuple[torch.Tensor, ...]:
        new = [key for key in keys if key not in self._extras_rows]
        for key in new:
            self._extras_rows[key] = len(self._extras_rows)
        if new:  # normal tensors even inside the rollout's inference mode: log() zeroes them outside it
            with torch.inference_mode(False):
                zeros = torch.zeros(len(new), dtype=torch.float64, device=self.device)
                self._extras_sums = torch.cat((self._extras_sums, zeros))
                self._extras_counts = torch.cat((self._extras_counts, zeros))
        rows = [self._extras_rows[key] for key, size in zip(keys, sizes, strict=True) for _ in range(size)]
        element_keys = [i for i, size in enumerate(sizes) for _ in range(size)]
        counted_keys = [i for i, c in enumerate(counted) if c]

        def index(values: list[int]) -> torch.Tensor:
            return torch.tensor(values, dtype=torch.long, device=self.device)

        return index(rows), index(element_keys), index(counted_keys)

    def finished_episodes(self) -> tuple[list[float], list[float]]:
        """Reward sums and lengths of the last (up to) 100 finished episodes, oldest first, as rsl_rl's deques."""
        _, _, rewards, lengths = self._to_host()
        return rewards, lengths

    def _to_host(self) -> tuple[torch.Tensor, torch.Tensor, list[float], list[float]]:
        """(extras sums, extras counts, ring rewards, ring lengths) in one device-to-host transfer."""
        num_rows = len(self._extras_rows)
        ring = self._episodes[:, :FINISHED_EPISODES].double().flatten()
        host = torch.cat((self._extras_sums, self._extras_counts, ring, self._finished.double().reshape(1))).cpu()
        finished = int(host[-1])
        ring = host[2 * num_rows : -1].view(2, FINISHED_EPISODES)
        if finished > FINISHED_EPISODES:
            ring = ring.roll(-(finished % FINISHED_EPISODES), dims=1)
        else:
            ring = ring[:, :finished]
        return host[:num_rows], host[num_rows : 2 * num_rows], ring[0].tolist(), ring[1].tolist()

    def log(self, *args: Any, **kwargs: Any) -> None:
        """Bring the iteration's statistics to the host (one transfer), hand them to rsl_rl's ``Logger.log`` and
        zero the extras accumulators; rsl_rl's log then prints the console block and writes every scalar."""
        if self.writer is not None:
            sums, counts, rewards, lengths = self._to_host()
            self.rewbuffer = deque(rewards, maxlen=FINISHED_EPISODES)
            self.lenbuffer = deque(lengths, maxlen=FINISHED_EPISODES)
            self.ep_extras = [
                {key: sums[row] / counts[row] for key, row in self._extras_rows.items() if counts[row] > 0}
            ]
            self._extras_sums.zero_()
            self._extras_counts.zero_()
        super().log(*args, **kwargs)
