"""Taxel layout: the 12 x 32 grid projected onto a pad surface by ray casting.

Everything here is in the sensor frame (the tactile site at the centre of the pad face): +z is the face normal toward
the object, +x runs along the finger (32 columns), +y = z x x (12 rows). Taxel (row i, col j) sits above
((j - 15.5) * pitch, (i - 5.5) * pitch) and is stored at flat index i * 32 + j.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import warp as wp

from tac_loco.robots.go2_wx250s import PAD_FACE_SIZE, PAD_THICKNESS, TAXEL_GRID, TAXEL_PITCH

NUM_TAXELS = TAXEL_GRID[0] * TAXEL_GRID[1]
_RAY_CLEARANCE = 0.01
"""Rays start this far (m) above the highest pad vertex, so every first hit is on the object-facing surface."""


@dataclass(frozen=True)
class TaxelLayout:
    """Taxel points and unit surface normals (both (384, 3) float32, sensor frame, row-major)."""

    points: np.ndarray
    normals: np.ndarray


def planar_grid() -> np.ndarray:
    """The (384, 3) taxel grid in the face plane z = 0, row-major over (rows along y, columns along x)."""
    rows, cols = TAXEL_GRID
    y = (np.arange(rows) - (rows - 1) / 2) * TAXEL_PITCH
    x = (np.arange(cols) - (cols - 1) / 2) * TAXEL_PITCH
    yy, xx = np.meshgrid(y, x, indexing="ij")
    return np.stack([xx, yy, np.zeros_like(xx)], axis=-1).reshape(NUM_TAXELS, 3).astype(np.float32)


def _slab_mesh(xs: np.ndarray, top_z: np.ndarray, width: float, thickness: float) -> tuple[np.ndarray, np.ndarray]:
    """A closed slab whose top surface is z = top_z(x) over x in xs, y in [-width/2, width/2], of uniform thickness.

    Vertex 4k + (0, 1, 2, 3) = (top -y, top +y, bottom -y, bottom +y) at xs[k]; faces wind outward.
    """
    half = width / 2
    verts = np.stack(
        [
            np.stack([xs, np.full_like(xs, -half), top_z], -1),
            np.stack([xs, np.full_like(xs, half), top_z], -1),
            np.stack([xs, np.full_like(xs, -half), top_z - thickness], -1),
            np.stack([xs, np.full_like(xs, half), top_z - thickness], -1),
        ],
        axis=1,
    ).reshape(-1, 3)
    k = 4 * np.arange(len(xs) - 1)[:, None]
    tl, tr, bl, br = k, k + 1, k + 2, k + 3
    tl1, tr1, bl1, br1 = k + 4, k + 5, k + 6, k + 7
    faces = [
        np.hstack([tl, tl1, tr1]), np.hstack([tl, tr1, tr]),  # top (+z)
        np.hstack([bl, br1, bl1]), np.hstack([bl, br, br1]),  # bottom (-z)
        np.hstack([tl, bl, bl1]), np.hstack([tl, bl1, tl1]),  # side -y
        np.hstack([tr, tr1, br1]), np.hstack([tr, br1, br]),  # side +y
    ]
    last = 4 * (len(xs) - 1)
    caps = np.array([[0, 1, 3], [0, 3, 2], [last, last + 2, last + 3], [last, last + 3, last + 1]])
    return verts.astype(np.float32), np.vstack([*faces, caps]).astype(np.int32)


def flat_pad_mesh() -> tuple[np.ndarray, np.ndarray]:
    """The pad as a box: the PAD_FACE_SIZE face at z = 0, PAD_THICKNESS deep behind it."""
    half_len = PAD_FACE_SIZE[0] / 2
    return _slab_mesh(np.array([-half_len, half_len]), np.zeros(2), PAD_FACE_SIZE[1], PAD_THICKNESS)


def fin_pad_mesh(radius: float = 0.25, segments: int = 64) -> tuple[np.ndarray, np.ndarray]:
    """A fin-like pad whose face bows outward along the finger: a circular arc of ``radius`` (m), apex at z = 0.

    With the default radius the face drops 2.2 mm at the pad's ends, like a lightly curved TPU fin finger.
    """
    if radius <= PAD_FACE_SIZE[0] / 2:
        raise ValueError(f"radius must exceed half the pad length {PAD_FACE_SIZE[0] / 2} m, got {radius}")
    xs = np.linspace(-PAD_FACE_SIZE[0] / 2, PAD_FACE_SIZE[0] / 2, segments + 1)
    top_z = np.sqrt(radius**2 - xs**2) - radius
    return _slab_mesh(xs, top_z, PAD_FACE_SIZE[1], PAD_THICKNESS)


@wp.kernel
def _cast_grid(
    mesh: wp.uint64,
    grid: wp.array[wp.vec3],
    start_z: float,
    points: wp.array[wp.vec3],
    normals: wp.array[wp.vec3],
    hit: wp.array[wp.int32],
):
    i = wp.tid()
    start = wp.vec3(grid[i][0], grid[i][1], start_z)
    direction = wp.vec3(0.0, 0.0, -1.0)
    query = wp.mesh_query_ray(mesh, start, direction, 1.0e3)
    if query.result:
        points[i] = start + query.t * direction
        # Orient by the ray, not the winding, so meshes of either orientation work.
        normals[i] = wp.where(query.normal[2] < 0.0, -query.normal, query.normal)
        hit[i] = 1


def project_grid(vertices: np.ndarray, faces: np.ndarray) -> TaxelLayout:
    """Cast one ray per taxel down the pad's thin axis (-z) and keep its first hit on the pad surface.

    Args:
        vertices: (V, 3) pad surface vertices in the sensor frame (m).
        faces: (F, 3) triangle vertex indices.

    Returns:
        The taxel points on the surface and the hit faces' normals, oriented toward +z (the object side).
    """
    vertices = np.asarray(vertices, dtype=np.float32)
    faces = np.asarray(faces, dtype=np.int32)
    if vertices.ndim != 2 or vertices.shape[1] != 3:
        raise ValueError(f"vertices must have shape (V, 3), got {vertices.shape}")
    if faces.ndim != 2 or faces.shape[1] != 3:
        raise ValueError(f"faces must have shape (F, 3), got {faces.shape}")
    device = "cpu"  # a one-off set-up; the sensor copies the result to its own device
    mesh = wp.Mesh(
        points=wp.array(vertices, dtype=wp.vec3, device=device),
        indices=wp.array(faces.reshape(-1), dtype=wp.int32, device=device),
    )
    points = wp.zeros(NUM_TAXELS, dtype=wp.vec3, device=device)
    normals = wp.zeros(NUM_TAXELS, dtype=wp.vec3, device=device)
    hit = wp.zeros(NUM_TAXELS, dtype=wp.int32, device=device)
    grid = wp.array(planar_grid(), dtype=wp.vec3, device=device)
    start_z = float(vertices[:, 2].max()) + _RAY_CLEARANCE
    wp.launch(
        _cast_grid, dim=NUM_TAXELS, inputs=[mesh.id, grid, start_z], outputs=[points, normals, hit], device=device
    )
    missed = np.flatnonzero(hit.numpy() == 0)
    if missed.size:
        raise ValueError(
            f"the pad mesh does not cover the taxel grid: {missed.size} of {NUM_TAXELS} rays missed "
            f"(first flat indices {missed[:5].tolist()}); the grid spans "
            f"{(TAXEL_GRID[1] - 1) * TAXEL_PITCH:.3f} x {(TAXEL_GRID[0] - 1) * TAXEL_PITCH:.3f} m in x, y"
        )
    return TaxelLayout(points=points.numpy(), normals=normals.numpy())


def flat_layout() -> TaxelLayout:
    """The default layout: the grid projected onto the flat box pad."""
    return project_grid(*flat_pad_mesh())
