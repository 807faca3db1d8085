"""Capture a function of torch and Warp work once as a single CUDA graph and replay it.

Launching kernels one by one costs the host a few microseconds each, and the tactile task's env step dispatches
600-700 torch ops besides its physics, the policy and the rollout storage a few hundred more; a replayed graph
launches all of them in one call. It does not shorten the kernels: where the GPU is busy all step anyway, replaying
gains little (docs/benchmarks.md, "CUDA graphs"). The function must be free of host syncs and of host decisions that
depend on device values (the env step is, on CUDA: ``host_checks`` off); whatever the host decides during capture
(which branch, which Python number) is frozen into the graph.

Warp joins the capture the way Warp's PyTorch interop documents: both frameworks launch on one non-default torch
stream, and ``wp.capture_begin(external=True)`` tells Warp a capture is running, so code that checks
``device.is_capturing`` (Newton's solver, our ``Simulation.step``) takes its capture-safe path. A Warp graph cannot
be launched inside another capture, so ``Simulation.step`` runs its substeps eagerly while capturing and they become
part of this graph.

Persistent state must keep its memory: a replay reads and writes the addresses seen during capture. Code that
rebinds state to a new tensor each step (``self.buf = torch.cat(...)``) would leave the next replay reading the
stale one. ``capture`` therefore walks the given state roots before and after the function and, still inside the
capture, copies every rebound tensor back into the tensor it replaced and restores that binding; a rebound tensor
of another shape or dtype is an error naming its path.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, MutableMapping
from dataclasses import dataclass
from typing import Any, ClassVar, Generic, TypeVar

import torch
from tensordict import TensorDict

from tac_loco.utils.state_tree import walk_state

T = TypeVar("T")
STATE_SKIPPED_KEYS = frozenset({"cfg", "sim", "env", "_env", "state_cache", "writer"})
"""Attributes ``state_leaves`` does not follow: back-references (walked from their own root), configs, caches that
every step empties, the tensorboard writer."""


@dataclass(frozen=True)
class StateLeaf:
    """A tensor reachable from a state root: ``owner[key]`` (a mapping or list) or ``owner.key`` (an object)."""

    owner: Any
    key: Any
    tensor: torch.Tensor

    def rebind(self, tensor: torch.Tensor) -> None:
        if isinstance(self.owner, MutableMapping | TensorDict | list):
            self.owner[self.key] = tensor
        else:
            setattr(self.owner, self.key, tensor)


def state_leaves(roots: Mapping[str, Any]) -> dict[str, StateLeaf]:
    """Every tensor reachable from ``roots`` (name -> object), by path (``env.obs_buf.policy``): the walk of
    ``tac_loco.utils.state_tree.walk_state``."""
    return {path: StateLeaf(owner, key, value) for path, owner, key, value in walk_state(roots, STATE_SKIPPED_KEYS,
                                                                                        scalars=False)}


def copy_all(pairs: list[tuple[torch.Tensor, torch.Tensor]]) -> None:
    """``destination.copy_(source)`` for every ``(destination, source)`` pair, as one ``torch._foreach_copy_`` per
    dtype and device: on CUDA a few multi-tensor kernels instead of one copy node per pair in a captured graph (the
    env step restores about a hundred tensors a replay). Where a source shares memory with a destination (state
    swapped between two attributes), the pairs are copied one after another in their order instead, since one
    multi-tensor kernel would read and write that memory at once."""
    written = {destination.untyped_storage().data_ptr() for destination, _ in pairs}
    if any(source.untyped_storage().data_ptr() in written for _, source in pairs):
        for destination, source in pairs:
            destination.copy_(source)
        return
    groups: dict[tuple[torch.dtype, torch.device], tuple[list[torch.Tensor], list[torch.Tensor]]] = {}
    for destination, source in pairs:
        destinations, sources = groups.setdefault((destination.dtype, destination.device), ([], []))
        destinations.append(destination)
        sources.append(source)
    for destinations, sources in groups.values():
        torch._foreach_copy_(destinations, sources)


def restore_rebound_state(before: Mapping[str, StateLeaf], after: Mapping[str, StateLeaf]) -> list[str]:
    """Copy each tensor that replaced one of ``before`` into the old tensor and bind the old one again; returns the
    paths restored. Inside a capture the copies are part of the graph, so every replay ends with the state in the
    tensors the next replay reads. Paths that shared a tensor before and after (the env's per-key episode counts are
    one tensor) cost one copy, and the copies run grouped by dtype (``copy_all``)."""
    restored = []
    copies: list[tuple[torch.Tensor, torch.Tensor]] = []
    copied: set[tuple[int, int]] = set()
    for path, new in after.items():
        old = before.get(path)
        if old is None or new.tensor is old.tensor:
            continue
        if new.tensor.shape != old.tensor.shape or new.tensor.dtype != old.tensor.dtype:
            raise RuntimeError(
                f"{path} changed from {old.tensor.dtype} {tuple(old.tensor.shape)} to {new.tensor.dtype} "
                f"{tuple(new.tensor.shape)} inside a captured CUDA graph; state that a graph replays must keep its "
                "shape and dtype"
            )
        if isinstance(new.owner, tuple):
            raise RuntimeError(f"{path} was rebound inside a tuple, which cannot be restored after graph capture")
        if (id(old.tensor), id(new.tensor)) not in copied:
            copied.add((id(old.tensor), id(new.tensor)))
            copies.append((old.tensor, new.tensor))
        new.rebind(old.tensor)
        restored.append(path)
    copy_all(copies)
    return restored


class CapturedGraph(Generic[T]):
    """``fn()`` captured on its first call and replayed on every call after; returns ``fn``'s outputs, the same
    tensors each time (overwritten by every replay).

    ``state_roots`` gives the objects whose rebound tensors are restored (see the module docstring); it is called at
    capture time, so it sees the objects of then. ``restored`` lists the paths that needed it. ``stream`` is the
    stream to record on (a new one when None): a function with a backward pass must be captured on the stream its
    eager warm-up ran on, since autograd's gradient-accumulation nodes keep the stream they were made on and a
    capture cannot wait on another stream (torch's "whole network capture" recipe).
    """

    holds_state: ClassVar[bool] = False
    """A state walk (``tac_loco.utils.state_tree``) does not enter a graph: its outputs are overwritten by each replay,
    not state of their own (the env's managers' graph is an attribute of the env it replays)."""

    def __init__(
        self,
        fn: Callable[[], T],
        device: str,
        state_roots: Callable[[], Mapping[str, Any]],
        stream: torch.cuda.Stream | None = None,
    ) -> None:
        if torch.device(device).type != "cuda":
            raise ValueError(f"CUDA graphs need a CUDA device, got device={device!r}")
        self._fn = fn
        self.device = torch.device(device)
        self._state_roots = state_roots
        self._stream = stream
        self._graph: torch.cuda.CUDAGraph | None = None
        self._outputs: T | None = None
        self.restored: list[str] = []

    @property
    def captured(self) -> bool:
        return self._graph is not None

    def __call__(self) -> T:
        if self._graph is None:
            self._capture()
        assert self._graph is not None
        self._graph.replay()
        return self._outputs  # type: ignore[return-value]  # set by _capture

    def _capture(self) -> None:
        import warp as wp  # the heavy import stays out of CPU-only users of this module

        wp.init()  # a no-op once Warp runs; a pure-torch function (the PPO update) may be the first to need it
        torch.cuda.synchronize(self.device)
        wp.synchronize_device(str(self.device))
        stream = self._stream if self._stream is not None else torch.cuda.Stream(device=self.device)
        warp_stream = wp.stream_from_torch(stream)
        graph = torch.cuda.CUDAGraph()
        before = state_leaves(self._state_roots())
        with wp.ScopedStream(warp_stream), torch.cuda.graph(graph, stream=stream):
            wp.capture_begin(stream=warp_stream, force_module_load=False, external=True)
            try:
                outputs = self._fn()
                self.restored = restore_rebound_state(before, state_leaves(self._state_roots()))
            finally:
                wp.capture_end(stream=warp_stream)
        self._graph, self._outputs = graph, outputs
