"""Resolving configured names to the columns of batched arrays, once, with an error that lists the allowed names."""

from __future__ import annotations

from collections.abc import Sequence

import torch


def name_ids(names: Sequence[str], allowed: Sequence[str], kind: str = "joint") -> list[int]:
    """Positions of ``names`` in ``allowed``; raises ``ValueError`` naming the unknown ones and the allowed ones."""
    unknown = [name for name in names if name not in allowed]
    if unknown or not names:
        raise ValueError(f"unknown {kind} names {unknown or list(names)}; allowed: {list(allowed)}")
    return [list(allowed).index(name) for name in names]


def columns_of(names: Sequence[str], allowed: Sequence[str], device: str, kind: str = "joint") -> slice | torch.Tensor:
    """An index into the last-but-batch axis for ``names``: a slice (a view, no gather kernel) when they are
    contiguous in ``allowed``, else an index tensor already on ``device``."""
    ids = name_ids(names, allowed, kind)
    if ids == list(range(ids[0], ids[0] + len(ids))):
        return slice(ids[0], ids[0] + len(ids))
    return torch.tensor(ids, device=device)
