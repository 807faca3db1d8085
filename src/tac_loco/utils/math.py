"""Batched quaternion helpers in Newton's (x, y, z, w) convention, vectorised over leading dimensions."""

from __future__ import annotations

import torch


def quat_apply(quat: torch.Tensor, vec: torch.Tensor) -> torch.Tensor:
    """Rotate ``vec`` (..., 3) by unit quaternions ``quat`` (..., 4).

    v' = v + 2 w (q x v) + 2 q x (q x v), with q the vector part: four torch ops (each a kernel on the GPU), the
    factors of 2 folded into the fused multiply-adds (scaling by 2 is exact in floating point)."""
    return _rotate(quat, vec, sign=1.0)


def quat_apply_inverse(quat: torch.Tensor, vec: torch.Tensor) -> torch.Tensor:
    """Rotate ``vec`` by the inverse of ``quat``: world vectors into the quaternion's frame (``quat_apply`` with
    -w)."""
    return _rotate(quat, vec, sign=-1.0)


def _rotate(quat: torch.Tensor, vec: torch.Tensor, sign: float) -> torch.Tensor:
    xyz, w = quat[..., :3], quat[..., 3:4]
    q_cross_v = torch.linalg.cross(xyz, vec, dim=-1)
    rotated = torch.addcmul(vec, w, q_cross_v, value=2.0 * sign)
    return rotated.add_(torch.linalg.cross(xyz, q_cross_v, dim=-1), alpha=2.0)


def frame_relative_position(frame_pose: torch.Tensor, point: torch.Tensor) -> torch.Tensor:
    """``point`` (..., 3) in the frame of ``frame_pose`` (..., 7: position, quaternion)."""
    return quat_apply_inverse(frame_pose[..., 3:7], point - frame_pose[..., :3])


def quat_mul(a: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
    """Hamilton product ``a * b`` of (x, y, z, w) quaternions: rotate by ``b``, then by ``a``.

    In vector form, (a_v, a_w)(b_v, b_w) = (a_w b_v + b_w a_v + a_v x b_v, a_w b_w - a_v . b_v): eight torch ops
    (the CPU op census's count) with fused multiply-adds where the sixteen scalar products took 29, and each op is a
    kernel on the GPU.
    """
    a_xyz, a_w = a[..., :3], a[..., 3:4]
    b_xyz, b_w = b[..., :3], b[..., 3:4]
    xyz = torch.addcmul(torch.addcmul(torch.linalg.cross(a_xyz, b_xyz, dim=-1), a_w, b_xyz), b_w, a_xyz)
    w = torch.addcmul(-torch.linalg.vecdot(a_xyz, b_xyz, dim=-1).unsqueeze(-1), a_w, b_w)
    return torch.cat((xyz, w), dim=-1)
