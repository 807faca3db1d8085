"""The taxel force kernel against closed-form contact geometry (CPU, tiny batches)."""

from __future__ import annotations

import numpy as np
import pytest
import torch
import trimesh
import warp as wp

from tac_loco.robots.go2_wx250s import TAXEL_PITCH
from tac_loco.sim.object_cfg import strawberry_mesh
from tac_loco.tactile import TactileSensor, TactileSensorCfg, compute_taxel_forces, planar_grid
from tac_loco.tactile.kernels import MeshGrid, mesh_grid_sdf
from tac_loco.tactile.sensor import build_mesh_grids

PADS = np.array([[0, 0, 0, 0, 0, 0, 1]] * 2, dtype=np.float32)
"""Both sensor frames at the world origin: the pad face is the plane z = 0 and objects press from above."""
CENTRE = (0.5 * TAXEL_PITCH, 0.5 * TAXEL_PITCH)
"""The (x, y) of taxel (row 6, col 16)."""
ALONG_X = (0.0, np.sin(np.pi / 4), 0.0, np.cos(np.pi / 4))
"""Turns an object's local z axis onto the pad's x axis."""
GRID = planar_grid().reshape(12, 32, 3)


def pose(z: float, xy=CENTRE, quat=(0.0, 0.0, 0.0, 1.0)) -> np.ndarray:
    return np.array([xy[0], xy[1], z, *quat], dtype=np.float32)


def sphere_map(radius: float, depth: float, **kw) -> np.ndarray:
    return compute_taxel_forces(PADS, pose(radius - depth), "sphere", [radius], **kw)


def cylinder_mesh(radius: float, half_height: float) -> wp.Mesh:
    m = trimesh.creation.cylinder(radius=radius, height=2 * half_height, sections=256)
    return wp.Mesh(
        points=wp.array(m.vertices.astype(np.float32), dtype=wp.vec3),
        indices=wp.array(m.faces.astype(np.int32).reshape(-1), dtype=wp.int32),
    )


@pytest.mark.parametrize("depth", [0.5e-3, 1.0e-3, 2.0e-3])
def test_sphere_gives_the_hertz_contact_disc(depth):
    radius = 0.01
    forces = sphere_map(radius, depth, kd=0.0)
    a = np.sqrt(2 * radius * depth - depth**2)
    r = np.hypot(GRID[..., 0] - CENTRE[0], GRID[..., 1] - CENTRE[1])
    for f in forces:
        assert np.unravel_index(f.argmax(), f.shape) == (6, 16)
        assert f.max() == pytest.approx(depth, rel=1e-5)
        # Exact map: d = R - |x - c| at each taxel, projected by the normal's z component.
        dist = np.hypot(r, radius - depth)
        expected = np.maximum(radius - dist, 0.0) * (radius - depth) / dist
        np.testing.assert_allclose(f, expected, atol=2e-8)
        contact = f > 0
        assert np.array_equal(contact, r < a)
        radius_from_area = np.sqrt(contact.sum() * TAXEL_PITCH**2 / np.pi)
        assert abs(radius_from_area - a) < TAXEL_PITCH


def test_cylinder_along_the_pad_gives_a_strip_of_the_contact_width():
    radius, depth = 0.015, 1.0e-3
    forces = compute_taxel_forces(PADS, pose(radius - depth, quat=ALONG_X), "cylinder", [radius, 0.05], kd=0.0)
    half_width = np.sqrt(2 * radius * depth - depth**2)
    rows = np.flatnonzero(forces[0].max(axis=1) > 0)
    assert np.array_equal(rows, np.flatnonzero(np.abs(GRID[:, 0, 1] - CENTRE[1]) < half_width))
    assert abs(len(rows) * TAXEL_PITCH - 2 * half_width) < TAXEL_PITCH
    dist = np.hypot(GRID[..., 1] - CENTRE[1], radius - depth)
    expected = np.maximum(radius - dist, 0.0) * (radius - depth) / dist  # the same in every column
    np.testing.assert_allclose(forces[0], expected, atol=2e-8)


def test_no_contact_gives_zeros():
    forces = compute_taxel_forces(PADS, pose(0.01 + 1e-4), "sphere", [0.01])
    assert np.count_nonzero(forces) == 0
    assert np.count_nonzero(compute_taxel_forces(PADS, pose(0.5), "box", [0.1, 0.1, 0.1])) == 0


def test_offset_is_a_penetration_allowance():
    forces = compute_taxel_forces(PADS, pose(0.01 + 0.5e-3), "sphere", [0.01], offset=1e-3, kd=0.0)
    assert forces.max() == pytest.approx(0.5e-3, rel=1e-4)


@pytest.mark.parametrize("kn", [1.0, 2.5])
def test_force_is_linear_in_depth_with_slope_kn(kn):
    depths = np.linspace(0.2e-3, 2.0e-3, 6)
    peaks = [sphere_map(0.01, d, kn=kn, kd=0.0).max() for d in depths]
    slope, intercept = np.polyfit(depths, peaks, 1)
    assert slope == pytest.approx(kn, rel=1e-4)
    assert abs(intercept) < 1e-8


@pytest.mark.parametrize("speed", [0.1, -0.1])
def test_damping_term_is_kd_times_approach_rate(speed):
    """Approaching (object down or pad up at +speed) adds kd * speed; receding subtracts it."""
    kd, depth = 3.0e-3, 1.0e-3
    static = sphere_map(0.01, depth, kd=kd)
    falling = sphere_map(0.01, depth, kd=kd, object_vel=[0, 0, -speed, 0, 0, 0])
    rising_pads = sphere_map(0.01, depth, kd=kd, sensor_vels=[[0, 0, speed, 0, 0, 0]] * 2)
    for moving in (falling, rising_pads):
        assert moving.max() - static.max() == pytest.approx(kd * speed, rel=1e-4)
    sliding = sphere_map(0.01, depth, kd=kd, object_vel=[speed, 0, 0, 0, 0, 0])
    assert sliding[0, 6, 16] == pytest.approx(static[0, 6, 16], rel=1e-6)


def test_separating_fast_clamps_to_zero():
    forces = sphere_map(0.01, 1.0e-3, kd=3.0e-3, object_vel=[0, 0, 1.0, 0, 0, 0])
    assert np.count_nonzero(forces) == 0


def test_pad_spin_moves_taxels_through_the_lever_arm():
    """The sensor twist is taken at the site: taxel (6, 31) at r = (31 mm, 1 mm, 0) moves at omega x r."""
    kd, omega = 3.0e-3, -2.0
    tip = (15.5 * TAXEL_PITCH, 0.5 * TAXEL_PITCH)
    obj = pose(0.01 - 1e-3, xy=tip)
    static = compute_taxel_forces(PADS, obj, "sphere", [0.01], kd=kd)
    spun = compute_taxel_forces(PADS, obj, "sphere", [0.01], kd=kd, sensor_vels=[[0, 0, 0, 0, omega, 0]] * 2)
    approach = -omega * tip[0]  # (omega x r)_z, toward the sphere
    assert spun[0, 6, 31] - static[0, 6, 31] == pytest.approx(kd * approach, rel=1e-4)


def test_maps_do_not_depend_on_the_world_frame():
    rng = np.random.default_rng(0)
    q = rng.normal(size=4)
    q /= np.linalg.norm(q)
    t = 0.3 * rng.normal(size=3)
    world = wp.transform(wp.vec3(*t), wp.quat(*q))

    def moved(p: np.ndarray) -> np.ndarray:
        x = wp.transform_multiply(world, wp.transform(wp.vec3(*p[:3]), wp.quat(*p[3:])))
        return np.array([*x.p, *x.q], dtype=np.float32)

    obj = pose(0.015 - 1e-3, quat=ALONG_X)
    v_obj = np.array([0.0, 0.0, -0.05, 0.0, 0.0, 0.0], dtype=np.float32)
    local = compute_taxel_forces(PADS, obj, "capsule", [0.015, 0.02], object_vel=v_obj)
    rot = np.array(wp.quat_to_matrix(wp.quat(*q))).reshape(3, 3)
    v_world = np.concatenate([rot @ v_obj[:3], rot @ v_obj[3:]])
    pads = np.stack([moved(p) for p in PADS])
    world_map = compute_taxel_forces(pads, moved(obj), "capsule", [0.015, 0.02], object_vel=v_world)
    assert local.max() > 0.9e-3
    np.testing.assert_allclose(world_map, local, atol=5e-7)  # float32 positions at ~0.3 m


def test_each_finger_reads_its_own_pose():
    pads = PADS.copy()
    pads[1, 2] = -0.05  # the right pad 5 cm below: out of reach
    forces = compute_taxel_forces(pads, pose(0.01 - 1e-3), "sphere", [0.01])
    assert forces[0].max() > 0.9e-3 and forces[1].max() == 0.0


@pytest.mark.parametrize(
    ("scale", "quat"), [((1.0, 1.0, 1.0), ALONG_X), ((2.0, 2.0, 2.0), (0, 0, 0, 1)), ((2.0, 2.0, 1.0), ALONG_X)]
)
def test_mesh_path_matches_the_analytic_cylinder(scale, quat):
    """Within 0.05 mm of penetration per taxel (kn = 1, so force is metres of penetration times the normal cosine).

    Lying along the pad (side contact) or upright (end cap), unscaled, uniformly and non-uniformly scaled.
    """
    radius, half_height, depth = 0.015, 0.04, 1.5e-3
    mesh = cylinder_mesh(radius / scale[0], half_height / scale[2])
    # Lying along x the curved side presses the pad; upright, the flat end cap does.
    obj = pose(radius - depth, quat=quat) if quat == ALONG_X else pose(half_height - depth)
    analytic = compute_taxel_forces(PADS, obj, "cylinder", [radius, half_height], kd=0.0)
    meshed = compute_taxel_forces(PADS, obj, "mesh", scale, mesh=mesh, kd=0.0)
    assert np.count_nonzero(analytic) > 50
    assert np.abs(meshed - analytic).max() < 0.05e-3


@wp.kernel
def _grid_vs_mesh_query(
    mesh: wp.uint64,
    grids: wp.array[MeshGrid],
    samples: wp.array[wp.vec4],
    points: wp.array[wp.vec3],
    grid_sdf: wp.array[wp.vec4],
    mesh_sdf: wp.array[wp.vec4],
):
    t = wp.tid()
    p = points[t]
    grid_sdf[t] = mesh_grid_sdf(samples, grids[0], p)
    query = wp.mesh_query_point_sign_normal(mesh, p, 1.0)
    v = p - wp.mesh_eval_position(mesh, query.face, query.u, query.v)
    g = query.sign * wp.normalize(v)
    mesh_sdf[t] = wp.vec4(query.sign * wp.length(v), g[0], g[1], g[2])


@pytest.mark.parametrize("name", ["strawberry", "cylinder"])
def test_mesh_grid_matches_the_mesh_query(name):
    """Within 3 mm of the surface (every reachable offset) the grid's phi is within 0.05 mm of the BVH query's and
    99% of normals within 5 degrees (the rest lie on the creases of edges, where the normal jumps); outside the
    padded box it reads far."""
    if name == "strawberry":
        vertices, faces = strawberry_mesh()
        mesh = wp.Mesh(points=wp.array(vertices, dtype=wp.vec3), indices=wp.array(faces.ravel(), dtype=wp.int32))
    else:
        mesh = cylinder_mesh(0.015, 0.04)
    cfg = TactileSensorCfg()
    grids, samples = build_mesh_grids([mesh], cfg.mesh_voxel_size, cfg.mesh_padding, wp.get_device("cpu"))
    lo, hi = mesh.points.numpy().min(axis=0), mesh.points.numpy().max(axis=0)
    points = np.random.default_rng(0).uniform(lo - 4e-3, hi + 4e-3, (50_000, 3)).astype(np.float32)
    points[0] = hi + 2 * cfg.mesh_padding  # outside the grid's box
    grid_sdf, mesh_sdf = wp.zeros(len(points), dtype=wp.vec4), wp.zeros(len(points), dtype=wp.vec4)
    wp.launch(_grid_vs_mesh_query, len(points), [mesh.id, grids, samples, wp.array(points, dtype=wp.vec3)],
              outputs=[grid_sdf, mesh_sdf])
    grid_sdf, mesh_sdf = grid_sdf.numpy(), mesh_sdf.numpy()
    assert grid_sdf[0, 0] > 1.0
    band = np.abs(mesh_sdf[:, 0]) < 3e-3
    band[0] = False
    assert band.sum() > 10_000
    assert np.abs(grid_sdf[band, 0] - mesh_sdf[band, 0]).max() < 0.05e-3
    cosines = np.sum(grid_sdf[band, 1:] * mesh_sdf[band, 1:], axis=1)
    assert np.mean(cosines > np.cos(np.radians(5.0))) > 0.99


def test_mixed_shape_batch():
    names = ["sphere", "box", "capsule", "cylinder", "mesh"]
    depth = 1.0e-3
    params = np.array(
        [[0.01, 0, 0, 0], [0.0065, 0.0065, 0.0065, 0], [0.01, 0.02, 0, 0], [0.01, 0.02, 0, 0], [1, 1, 1, 0]], np.float32
    )
    lowest = [0.01, 0.0065, 0.01, 0.01, 0.01]
    quats = [(0, 0, 0, 1), (0, 0, 0, 1), ALONG_X, ALONG_X, ALONG_X]
    objs = np.stack([pose(z - depth, quat=q) for z, q in zip(lowest, quats, strict=True)])
    mesh = cylinder_mesh(0.01, 0.02)
    batch = compute_taxel_forces(np.stack([PADS] * 5), objs, names, params, mesh=mesh, kd=0.0)
    assert batch.shape == (5, 2, 12, 32)
    for k, name in enumerate(names):
        single = compute_taxel_forces(PADS, objs[k], name, params[k], mesh=mesh, kd=0.0)
        np.testing.assert_array_equal(batch[k], single)
        assert batch[k, 0, 6, 16] == pytest.approx(depth, rel=1e-3), name
    # The box's 13 x 13 mm face spans 7 x 7 taxels; within the depth (1 mm) of a side wall the SDF's nearest face is
    # that wall, whose normal is parallel to the pad, so the outer ring reads zero and 5 x 5 read the full depth.
    assert np.count_nonzero(batch[1, 0]) == 25
    np.testing.assert_allclose(batch[1, 0][batch[1, 0] > 0], depth, rtol=1e-5)


def test_mesh_shape_without_a_mesh_reads_zero():
    sensor = TactileSensor(TactileSensorCfg(), 1, "cpu")
    forces = sensor.update(
        torch.from_numpy(PADS[None]),
        torch.zeros(1, 2, 6),
        torch.from_numpy(pose(0.0)[None]),
        torch.zeros(1, 6),
        torch.tensor([8], dtype=torch.int32),
        torch.ones(1, 4),
    )
    assert torch.count_nonzero(forces) == 0


def test_bad_inputs_name_the_argument_and_the_allowed_values():
    with pytest.raises(
        ValueError, match=r"shape must be one of \['box', 'capsule', 'cylinder', 'mesh', 'sphere'\].*'cone'"
    ):
        compute_taxel_forces(PADS, pose(0.0), "cone", [0.01])
    with pytest.raises(ValueError, match="needs the mesh argument"):
        compute_taxel_forces(PADS, pose(0.0), "mesh", [1, 1, 1])
    with pytest.raises(ValueError, match=r"sensor_poses must have shape \(2, 7\) or \(1, 2, 7\)"):
        compute_taxel_forces(PADS[:, :6], pose(0.0), "sphere", [0.01])
    sensor = TactileSensor(TactileSensorCfg(), 3, "cpu")
    good = {
        "sensor_poses": torch.zeros(3, 2, 7),
        "sensor_vels": torch.zeros(3, 2, 6),
        "object_pose": torch.zeros(3, 7),
        "object_vel": torch.zeros(3, 6),
        "shape_ids": torch.zeros(3, dtype=torch.int32),
        "shape_params": torch.zeros(3, 4),
    }
    bad = {
        "sensor_poses": torch.zeros(3, 7),
        "object_vel": torch.zeros(2, 6),
        "shape_ids": torch.zeros(3, dtype=torch.int64),
        "shape_params": torch.zeros(3, 3),
    }
    for name, value in bad.items():
        with pytest.raises(ValueError, match=rf"{name} must be a .* tensor of shape \(3,"):
            sensor.update(**{**good, name: value})
