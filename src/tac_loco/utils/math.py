"""Batched quaternion helpers in Newton's (x, y, z, w) convention, vectorised over leading dimensions."""

from __future__ import annotations

import torch


def quat_apply(quat: torch.Tensor, vec: torch.Tensor) -> torch.Tensor:
    """Rotate ``vec`` (..., 3) by unit quaternions ``quat`` (..., 4)."""
    xyz, w = quat[..., :3], quat[..., 3:4]
    t = 2.0 * torch.linalg.cross(xyz, vec, dim=-1)
    return vec + w * t + torch.linalg.cross(xyz, t, dim=-1)


def quat_apply_inverse(quat: torch.Tensor, vec: torch.Tensor) -> torch.Tensor:
    """Rotate ``vec`` by the inverse of ``quat``: world vectors into the quaternion's frame."""
    xyz, w = quat[..., :3], quat[..., 3:4]
    t = 2.0 * torch.linalg.cross(xyz, vec, dim=-1)
    return vec - w * t + torch.linalg.cross(xyz, t, dim=-1)


def frame_relative_position(frame_pose: torch.Tensor, point: torch.Tensor) -> torch.Tensor:
    """``point`` (..., 3) in the frame of ``frame_pose`` (..., 7: position, quaternion)."""
    return quat_apply_inverse(frame_pose[..., 3:7], point - frame_pose[..., :3])


def quat_mul(a: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
    """Hamilton product ``a * b`` of (x, y, z, w) quaternions: rotate by ``b``, then by ``a``."""
    ax, ay, az, aw = a.unbind(-1)
    bx, by, bz, bw = b.unbind(-1)
    return torch.stack(
        (
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz,
        ),
        dim=-1,
    )
