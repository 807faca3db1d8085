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
    """Hamilton product ``a * b`` of (x, y, z, w) quaternions: rotate by ``b``, then by ``a``.

    In vector form, (a_v, a_w)(b_v, b_w) = (a_w b_v + b_w a_v + a_v x b_v, a_w b_w - a_v . b_v): ten torch ops where
    the sixteen scalar products took 29, and each op is a kernel on the GPU.
    """
    a_xyz, a_w = a[..., :3], a[..., 3:4]
    b_xyz, b_w = b[..., :3], b[..., 3:4]
    xyz = a_w * b_xyz + b_w * a_xyz + torch.linalg.cross(a_xyz, b_xyz, dim=-1)
    w = a_w * b_w - (a_xyz * b_xyz).sum(dim=-1, keepdim=True)
    return torch.cat((xyz, w), dim=-1)
