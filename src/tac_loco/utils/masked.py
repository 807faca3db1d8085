"""Per-env selection by boolean masks, without reading the device.

Every env step resets the envs of the termination mask without the host knowing whether any env is done: the host
would otherwise wait for the GPU (a ``nonzero()``, ``.item()`` or boolean index stalls the queue). So reset work is
done for all envs and kept only where the mask is set: draws are made for all N envs, and ``assign_where`` writes
the new rows in place (views the simulation or a captured graph read stay valid).
"""

from __future__ import annotations

import torch


def as_env_mask(envs: torch.Tensor | None, num_envs: int, device: str | torch.device) -> torch.Tensor:
    """(num_envs,) bool from a mask (returned as is), an index tensor, or None (every env)."""
    if envs is None:
        return torch.ones(num_envs, dtype=torch.bool, device=device)
    envs = torch.as_tensor(envs, device=device)
    if envs.dtype == torch.bool:
        if envs.shape != (num_envs,):
            raise ValueError(f"an env mask must have shape ({num_envs},), got {tuple(envs.shape)}")
        return envs
    if envs.dtype not in (torch.int32, torch.int64) or envs.ndim != 1:
        raise ValueError(
            f"envs must be a ({num_envs},) bool mask or a 1-D index tensor, got {envs.dtype} {tuple(envs.shape)}"
        )
    return torch.zeros(num_envs, dtype=torch.bool, device=device).index_fill_(0, envs.long(), True)


def per_env_rows(values: torch.Tensor, envs: torch.Tensor | None, num_envs: int) -> torch.Tensor:
    """``values`` with one row per env: as given for a mask or None (N rows), scattered into N rows (zero elsewhere)
    for an index tensor (one row per index)."""
    if envs is None or envs.dtype == torch.bool:
        if values.shape[0] != num_envs:
            raise ValueError(f"values for an env mask need {num_envs} rows, got shape {tuple(values.shape)}")
        return values
    if values.shape[0] != envs.numel():
        raise ValueError(f"values for {envs.numel()} env indices need as many rows, got shape {tuple(values.shape)}")
    rows = torch.zeros((num_envs, *values.shape[1:]), dtype=values.dtype, device=values.device)
    rows[envs.long()] = values
    return rows


def rows(env_mask: torch.Tensor, ndim: int) -> torch.Tensor:
    """``env_mask`` (N,) viewed to broadcast over a (N, ...) tensor of ``ndim`` dimensions."""
    return env_mask.view(-1, *(1,) * (ndim - 1))


def assign_where(target: torch.Tensor, env_mask: torch.Tensor, value: torch.Tensor) -> None:
    """``target[env] = value[env]`` for the envs in ``env_mask``, in place (``target`` may be a view)."""
    torch.where(rows(env_mask, target.ndim), value, target, out=target)


def masked_mean(values: torch.Tensor, env_mask: torch.Tensor) -> torch.Tensor:
    """Mean over the envs in ``env_mask`` of ``values`` (N, ...) -> (...); 0 where no env is selected. Values of
    unselected envs (possibly NaN) do not leak into it."""
    total = torch.where(rows(env_mask, values.ndim), values, 0.0).sum(dim=0)
    return total / env_mask.sum().clamp(min=1)
