"""Taxel layout: the planar grid, the pad meshes and ray-cast projection onto flat and curved faces."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from tac_loco.robots.go2_wx250s import PAD_FACE_SIZE, PAD_THICKNESS, TAXEL_PITCH
from tac_loco.tactile import compute_taxel_forces, fin_pad_mesh, flat_layout, flat_pad_mesh, planar_grid, project_grid


def test_planar_grid_ordering():
    grid = planar_grid()
    assert grid.shape == (384, 3)
    i, j = 3, 20
    np.testing.assert_allclose(grid[i * 32 + j], [(j - 15.5) * TAXEL_PITCH, (i - 5.5) * TAXEL_PITCH, 0.0], atol=1e-9)


@pytest.mark.parametrize("make", [flat_pad_mesh, fin_pad_mesh])
def test_pad_meshes_are_closed_outward_slabs(make):
    mesh = trimesh.Trimesh(*make(), process=False)
    assert mesh.is_watertight and mesh.is_winding_consistent
    assert mesh.volume == pytest.approx(PAD_FACE_SIZE[0] * PAD_FACE_SIZE[1] * PAD_THICKNESS, rel=1e-3)


def test_flat_layout_is_the_grid_with_normals_up():
    layout = flat_layout()
    np.testing.assert_allclose(layout.points, planar_grid(), atol=1e-8)
    np.testing.assert_allclose(layout.normals, np.tile([0.0, 0.0, 1.0], (384, 1)), atol=1e-6)


def test_fin_layout_lies_on_the_arc_with_tilted_normals():
    radius = 0.25
    layout = project_grid(*fin_pad_mesh(radius, segments=64))
    x = planar_grid()[:, 0]
    np.testing.assert_allclose(layout.points[:, :2], planar_grid()[:, :2], atol=1e-8)
    np.testing.assert_allclose(layout.points[:, 2], np.sqrt(radius**2 - x**2) - radius, atol=1e-6)
    analytic = np.stack([x, np.zeros_like(x), np.sqrt(radius**2 - x**2)], -1) / radius
    cos = np.sum(layout.normals * analytic, axis=1)
    assert cos.min() > np.cos(np.radians(0.5))
    assert layout.normals[0, 0] < -0.1 and layout.normals[31, 0] > 0.1  # tilted outward at both ends


def test_fin_pad_reads_less_toward_its_ends():
    """A flat plate pressed 1 mm: each taxel reads (1 mm - sag(x)) times its normal's z; beyond sag = 1 mm, zero."""
    radius, depth = 0.25, 1.0e-3
    layout = project_grid(*fin_pad_mesh(radius))
    pads = np.array([[0, 0, 0, 0, 0, 0, 1.0]] * 2)
    plate = [0.0, 0.0, 0.05 - depth, 0, 0, 0, 1.0]
    forces = compute_taxel_forces(pads, plate, "box", [0.05, 0.05, 0.05], kd=0.0, layout=layout)[0]
    expected = np.maximum(depth + layout.points[:, 2], 0.0) * layout.normals[:, 2]
    np.testing.assert_allclose(forces.reshape(-1), expected, atol=1e-8)
    contact_cols = np.flatnonzero(forces[0] > 0)
    half = np.sqrt(2 * radius * depth - depth**2)
    assert np.abs(planar_grid()[contact_cols, 0]).max() < half
    assert len(contact_cols) < 32


def test_pad_smaller_than_the_grid_is_rejected():
    vertices, faces = flat_pad_mesh()
    with pytest.raises(ValueError, match="does not cover the taxel grid"):
        project_grid(vertices * np.array([0.5, 1.0, 1.0], np.float32), faces)
    with pytest.raises(ValueError, match=r"vertices must have shape \(V, 3\)"):
        project_grid(vertices[:, :2], faces)
