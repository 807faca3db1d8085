"""The batched quaternion helpers against the scalar Hamilton product and rotation composition."""

import torch

from tac_loco.utils.math import quat_apply, quat_apply_inverse, quat_mul


def random_quats(n: int, generator: torch.Generator) -> torch.Tensor:
    quats = torch.randn(n, 4, generator=generator, dtype=torch.float64)
    return quats / quats.norm(dim=1, keepdim=True)


def hamilton_product(a: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
    """The sixteen scalar products of (x, y, z, w) quaternions, written out."""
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


def test_quat_mul_is_the_hamilton_product_and_composes_rotations():
    generator = torch.Generator().manual_seed(0)
    a, b = random_quats(64, generator), random_quats(64, generator)
    vectors = torch.randn(64, 3, generator=generator, dtype=torch.float64)
    assert torch.allclose(quat_mul(a, b), hamilton_product(a, b), atol=1e-12)
    assert torch.allclose(quat_apply(quat_mul(a, b), vectors), quat_apply(a, quat_apply(b, vectors)), atol=1e-12)


def test_quat_mul_broadcasts_over_leading_dimensions():
    generator = torch.Generator().manual_seed(1)
    a, b = random_quats(6, generator).view(3, 2, 4), random_quats(2, generator)
    assert torch.allclose(quat_mul(a, b.expand(3, 2, 4)), hamilton_product(a, b.expand(3, 2, 4)), atol=1e-12)


def test_quat_apply_inverse_undoes_quat_apply():
    generator = torch.Generator().manual_seed(2)
    quats, vectors = random_quats(32, generator), torch.randn(32, 3, generator=generator, dtype=torch.float64)
    assert torch.allclose(quat_apply_inverse(quats, quat_apply(quats, vectors)), vectors, atol=1e-12)
