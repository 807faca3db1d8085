"""The taxel force kernel: one thread per (env, finger, taxel), SDF penetration and a Kelvin-Voigt normal force.

Shape ids are Newton's ``GeoType`` values and shape parameters follow Newton's ``shape_scale`` convention, so a
Newton object shape can be passed through unchanged. Axial shapes (cylinder, capsule) run along the object's local z,
as Newton's do. The analytic SDFs return value and outward gradient together (Newton's public helpers give only the
value).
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


@wp.func
def _sdf_mesh(mesh: wp.uint64, p: wp.vec3, scale: wp.vec3, max_dist: float):
    """Signed distance to a mesh stored unscaled and drawn with per-axis ``scale``.

    The closest point is found in the unscaled mesh and the distance measured after scaling back: exact for uniform
    scale, the usual correction for mildly non-uniform scale.
    """
    s_min = wp.min(scale[0], wp.min(scale[1], scale[2]))
    query = wp.mesh_query_point_sign_normal(mesh, wp.cw_div(p, scale), max_dist / s_min)
    if not query.result:
        return wp.vec4(_FAR, 0.0, 0.0, 1.0)
    sign = _signed(query.sign)
    v = p - wp.cw_mul(wp.mesh_eval_position(mesh, query.face, query.u, query.v), scale)
    dist = wp.length(v)
    g = wp.normalize(wp.cw_div(wp.mesh_eval_face_normal(mesh, query.face), scale))
    if dist > _EPS:
        g = sign * v / dist
    return wp.vec4(sign * dist, g[0], g[1], g[2])


@wp.func
def object_sdf(shape: int, param: wp.vec4, mesh: wp.uint64, p: wp.vec3, max_dist: float):
    """(signed distance, outward unit gradient) of the object at ``p`` (object frame); far for unknown shapes."""
    if shape == SPHERE:
        return _sdf_sphere(p, param[0])
    if shape == BOX:
        return _sdf_box(p, wp.vec3(param[0], param[1], param[2]))
    if shape == CAPSULE:
        return _sdf_capsule(p, param[0], param[1])
    if shape == CYLINDER:
        return _sdf_cylinder(p, param[0], param[1])
    if shape == MESH and mesh != wp.uint64(0):
        return _sdf_mesh(mesh, p, wp.vec3(param[0], param[1], param[2]), max_dist)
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
    mesh_id: wp.array[wp.uint64],
    stiffness: wp.array[float],
    offset: wp.array[float],
    taxel_point: wp.array[wp.vec3],
    taxel_normal: wp.array[wp.vec3],
    kn_per_stiffness: float,
    kd: float,
    max_dist: float,
    forces: wp.array3d[float],
):
    """forces[e, f, t] = max(-(n . m) (kn d + kd d_dot), 0) with d = max(offset - phi, 0) and m the pad normal."""
    e, f, t = wp.tid()
    x_ws = sensor_pose[e, f]
    x_wo = object_pose[e]
    p = wp.transform_point(x_ws, taxel_point[t])
    sdf = object_sdf(
        shape_id[e], shape_param[e], mesh_id[e], wp.transform_point(wp.transform_inverse(x_wo), p), max_dist
    )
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
