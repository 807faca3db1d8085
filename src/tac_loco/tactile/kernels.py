"""The taxel force kernel: one thread per (env, finger, taxel), SDF penetration and a Kelvin-Voigt normal force.

Shape ids are Newton's ``GeoType`` values and shape parameters follow Newton's ``shape_scale`` convention, so a
Newton object shape can be passed through unchanged. Axial shapes (cylinder, capsule) run along the object's local z,
as Newton's do. The analytic SDFs return value and outward gradient together (Newton's public helpers give only the
value). Meshes are sampled from a signed-distance grid built once per mesh (``mesh_grid_samples``): eight reads per
taxel instead of a BVH closest-point query, which dominated the update.
"""

from __future__ import annotations

import warp as wp
from newton import GeoType

SPHERE = wp.constant(int(GeoType.SPHERE))
CAPSULE = wp.constant(int(GeoType.CAPSULE))
CYLINDER = wp.constant(int(GeoType.CYLINDER))
BOX = wp.constant(int(GeoType.BOX))
MESH = wp.constant(int(GeoType.MESH))

_EPS = wp.constant(1.0e-9)
_FAR = wp.constant(1.0e6)
"""Distance reported where the object is out of reach (or unknown): never within any offset."""


@wp.func
def _signed(x: float):
    return wp.where(x < 0.0, -1.0, 1.0)


@wp.func
def _sdf_sphere(p: wp.vec3, radius: float):
    r = wp.length(p)
    g = wp.vec3(0.0, 0.0, 1.0)
    if r > _EPS:
        g = p / r
    return wp.vec4(r - radius, g[0], g[1], g[2])


@wp.func
def _sdf_box(p: wp.vec3, half: wp.vec3):
    q = wp.vec3(wp.abs(p[0]) - half[0], wp.abs(p[1]) - half[1], wp.abs(p[2]) - half[2])
    q_max = wp.max(q[0], wp.max(q[1], q[2]))
    if q_max > 0.0:
        e = wp.vec3(wp.max(q[0], 0.0), wp.max(q[1], 0.0), wp.max(q[2], 0.0))
        dist = wp.length(e)
        g = wp.vec3(_signed(p[0]) * e[0], _signed(p[1]) * e[1], _signed(p[2]) * e[2]) / dist
        return wp.vec4(dist, g[0], g[1], g[2])
    # Inside: the nearest face's normal.
    if q[0] >= q[1] and q[0] >= q[2]:
        return wp.vec4(q_max, _signed(p[0]), 0.0, 0.0)
    if q[1] >= q[2]:
        return wp.vec4(q_max, 0.0, _signed(p[1]), 0.0)
    return wp.vec4(q_max, 0.0, 0.0, _signed(p[2]))


@wp.func
def _sdf_capsule(p: wp.vec3, radius: float, half_height: float):
    v = p - wp.vec3(0.0, 0.0, wp.clamp(p[2], -half_height, half_height))
    r = wp.length(v)
    g = wp.vec3(1.0, 0.0, 0.0)
    if r > _EPS:
        g = v / r
    return wp.vec4(r - radius, g[0], g[1], g[2])


@wp.func
def _sdf_cylinder(p: wp.vec3, radius: float, half_height: float):
    rho = wp.sqrt(p[0] * p[0] + p[1] * p[1])
    radial = wp.vec3(1.0, 0.0, 0.0)
    if rho > _EPS:
        radial = wp.vec3(p[0] / rho, p[1] / rho, 0.0)
    axial = wp.vec3(0.0, 0.0, _signed(p[2]))
    dr = rho - radius
    dz = wp.abs(p[2]) - half_height
    if dr > 0.0 and dz > 0.0:
        dist = wp.sqrt(dr * dr + dz * dz)
        g = (radial * dr + axial * dz) / dist
        return wp.vec4(dist, g[0], g[1], g[2])
    if dr > dz:
        return wp.vec4(dr, radial[0], radial[1], radial[2])
    return wp.vec4(dz, axial[0], axial[1], axial[2])


@wp.struct
class MeshGrid:
    """Where one mesh's SDF samples lie in the packed sample array: nodes at ``origin + (i, j, k) * voxel``."""

    origin: wp.vec3
    voxel: float
    dims: wp.vec3i
    start: int


@wp.kernel
def mesh_grid_samples(mesh: wp.uint64, grid: MeshGrid, max_dist: float, samples: wp.array[wp.vec4]):
    """(signed distance, outward unit gradient) of the mesh at every grid node, z fastest.

    ``max_dist`` must reach the surface from every node. On the surface (nodes on the bounding box often are, to
    rounding) the direction to the closest point is noise, so the gradient is the face normal there. The sign
    comes from ray parity: the pseudo-normal test of ``mesh_query_point_sign_normal`` misclassifies points
    equidistant from many faces, e.g. nodes on the axis of a tessellated cylinder, which a regular grid hits.
    """
    i, j, k = wp.tid()
    p = grid.origin + wp.vec3(float(i), float(j), float(k)) * grid.voxel
    query = wp.mesh_query_point_sign_parity(mesh, p, max_dist, 3)
    sample = wp.vec4(max_dist, 0.0, 0.0, 1.0)
    if query.result:
        sign = _signed(query.sign)
        v = p - wp.mesh_eval_position(mesh, query.face, query.u, query.v)
        dist = wp.length(v)
        g = wp.mesh_eval_face_normal(mesh, query.face)
        if dist > 1.0e-4 * grid.voxel:
            g = sign * v / dist
        sample = wp.vec4(sign * dist, g[0], g[1], g[2])
    samples[grid.start + (i * grid.dims[1] + j) * grid.dims[2] + k] = sample


@wp.func
def mesh_grid_sdf(samples: wp.array[wp.vec4], grid: MeshGrid, q: wp.vec3):
    """(signed distance, outward unit gradient) at ``q`` (mesh frame) from the grid cell around it; far outside.

    Each corner's sample defines a tangent plane of the SDF. A convex SDF lies above its tangent planes and below
    its trilinear interpolant, a concave one the other way round, so the trilinear value clamped to the corners'
    plane values is the tightest plane where the SDF bends (exact across a convex edge's crease, where trilinear
    would blur the jump of the normal) and the trilinear value elsewhere. The normal is that of the plane nearest
    the result.
    """
    u = wp.cw_div(q - grid.origin, wp.vec3(grid.voxel))
    nx, ny, nz = grid.dims[0], grid.dims[1], grid.dims[2]
    if u[0] < 0.0 or u[1] < 0.0 or u[2] < 0.0:
        return wp.vec4(_FAR, 0.0, 0.0, 1.0)
    if u[0] > float(nx - 1) or u[1] > float(ny - 1) or u[2] > float(nz - 1):
        return wp.vec4(_FAR, 0.0, 0.0, 1.0)
    i = wp.min(int(u[0]), nx - 2)
    j = wp.min(int(u[1]), ny - 2)
    k = wp.min(int(u[2]), nz - 2)
    frac = wp.vec3(u[0] - float(i), u[1] - float(j), u[2] - float(k))
    base = grid.start + (i * ny + j) * nz + k
    trilinear = 0.0
    plane_min = float(_FAR)
    plane_max = float(-_FAR)
    planes = wp.vector(dtype=float, length=8)
    for c in range(8):
        corner = wp.vec3(float(c >> 2), float((c >> 1) & 1), float(c & 1))
        s = samples[base + (c >> 2) * ny * nz + ((c >> 1) & 1) * nz + (c & 1)]
        w = wp.vec3(1.0) - corner - frac
        trilinear += s[0] * wp.abs(w[0] * w[1] * w[2])
        planes[c] = s[0] + wp.dot(wp.vec3(s[1], s[2], s[3]), (frac - corner) * grid.voxel)
        plane_min = wp.min(plane_min, planes[c])
        plane_max = wp.max(plane_max, planes[c])
    phi = wp.clamp(trilinear, plane_min, plane_max)
    nearest = 0
    for c in range(1, 8):
        if wp.abs(planes[c] - phi) < wp.abs(planes[nearest] - phi):
            nearest = c
    s = samples[base + (nearest >> 2) * ny * nz + ((nearest >> 1) & 1) * nz + (nearest & 1)]
    return wp.vec4(phi, s[1], s[2], s[3])


@wp.func
def _sdf_mesh(samples: wp.array[wp.vec4], grid: MeshGrid, p: wp.vec3, scale: wp.vec3):
    """Signed distance to a mesh sampled unscaled on ``grid`` and drawn with per-axis ``scale``.

    Locally the surface is the plane of the sampled normal n; scaling maps it to the plane with normal n / scale at
    distance phi / |n / scale|: exact for uniform scale and for flat faces under any scale.
    """
    sdf = mesh_grid_sdf(samples, grid, wp.cw_div(p, scale))
    if sdf[0] >= _FAR:
        return sdf
    n = wp.cw_div(wp.vec3(sdf[1], sdf[2], sdf[3]), scale)
    n_len = wp.length(n)
    n = n / n_len
    return wp.vec4(sdf[0] / n_len, n[0], n[1], n[2])


@wp.func
def object_sdf(
    shape: int, param: wp.vec4, mesh: int, grids: wp.array[MeshGrid], samples: wp.array[wp.vec4], p: wp.vec3
):
    """(signed distance, outward unit gradient) of the object at ``p`` (object frame); far for unknown shapes."""
    if shape == SPHERE:
        return _sdf_sphere(p, param[0])
    if shape == BOX:
        return _sdf_box(p, wp.vec3(param[0], param[1], param[2]))
    if shape == CAPSULE:
        return _sdf_capsule(p, param[0], param[1])
    if shape == CYLINDER:
        return _sdf_cylinder(p, param[0], param[1])
    if shape == MESH and mesh >= 0 and mesh < grids.shape[0]:
        return _sdf_mesh(samples, grids[mesh], p, wp.vec3(param[0], param[1], param[2]))
    return wp.vec4(_FAR, 0.0, 0.0, 1.0)


@wp.func
def _point_velocity(twist: wp.spatial_vector, origin: wp.vec3, p: wp.vec3):
    """World velocity of point ``p`` on a body whose frame origin has (linear, angular) ``twist``."""
    lin = wp.vec3(twist[0], twist[1], twist[2])
    ang = wp.vec3(twist[3], twist[4], twist[5])
    return lin + wp.cross(ang, p - origin)


@wp.kernel
def taxel_forces(
    sensor_pose: wp.array2d[wp.transform],
    sensor_vel: wp.array2d[wp.spatial_vector],
    object_pose: wp.array[wp.transform],
    object_vel: wp.array[wp.spatial_vector],
    shape_id: wp.array[wp.int32],
    shape_param: wp.array[wp.vec4],
    mesh_id: wp.array[wp.int32],
    mesh_grids: wp.array[MeshGrid],
    mesh_samples: wp.array[wp.vec4],
    stiffness: wp.array[float],
    offset: wp.array[float],
    taxel_point: wp.array[wp.vec3],
    taxel_normal: wp.array[wp.vec3],
    kn_per_stiffness: float,
    kd: float,
    forces: wp.array3d[float],
):
    """forces[e, f, t] = max(-(n . m) (kn d + kd d_dot), 0) with d = max(offset - phi, 0) and m the pad normal."""
    e, f, t = wp.tid()
    x_ws = sensor_pose[e, f]
    x_wo = object_pose[e]
    p = wp.transform_point(x_ws, taxel_point[t])
    p_obj = wp.transform_point(wp.transform_inverse(x_wo), p)
    sdf = object_sdf(shape_id[e], shape_param[e], mesh_id[e], mesh_grids, mesh_samples, p_obj)
    depth = offset[e] - sdf[0]
    if depth <= 0.0:
        forces[e, f, t] = 0.0
        return
    n = wp.quat_rotate(wp.transform_get_rotation(x_wo), wp.vec3(sdf[1], sdf[2], sdf[3]))
    m = wp.transform_vector(x_ws, taxel_normal[t])
    # phi falls (penetration grows) when the object surface moves along its outward normal relative to the taxel.
    v_rel = _point_velocity(object_vel[e], wp.transform_get_translation(x_wo), p) - _point_velocity(
        sensor_vel[e, f], wp.transform_get_translation(x_ws), p
    )
    depth_rate = wp.dot(n, v_rel)
    normal_force = kn_per_stiffness * stiffness[e] * depth + kd * depth_rate
    forces[e, f, t] = wp.max(-wp.dot(n, m) * normal_force, 0.0)
