"""The grasped object as a Newton body: its shape and inertia from ``ObjectCfg`` (``object_cfg.py``).

Objects are built in code rather than MJCF because generalisation tests swap them per run.
"""

from __future__ import annotations

import newton
import warp as wp

from tac_loco.sim.object_cfg import ObjectCfg, strawberry_mesh


def add_object(builder: newton.ModelBuilder, cfg: ObjectCfg, xform: wp.transform) -> int:
    """Add the object as a free body at ``xform``; returns its body index."""
    cfg.validate()
    shape_cfg = newton.ModelBuilder.ShapeConfig(mu=cfg.friction, density=0.0, gap=0.005)
    attributes = {"mujoco:condim": 4}
    body = builder.add_body(xform=xform, label="object", mass=cfg.mass, inertia=_inertia(cfg))
    if cfg.shape == "cylinder":
        builder.add_shape_cylinder(
            body, radius=cfg.size[0], half_height=cfg.size[1], cfg=shape_cfg, custom_attributes=attributes
        )
    elif cfg.shape == "capsule":
        builder.add_shape_capsule(
            body, radius=cfg.size[0], half_height=cfg.size[1], cfg=shape_cfg, custom_attributes=attributes
        )
    elif cfg.shape == "sphere":
        builder.add_shape_sphere(body, radius=cfg.size[0], cfg=shape_cfg, custom_attributes=attributes)
    elif cfg.shape == "box":
        builder.add_shape_box(
            body, hx=cfg.size[0], hy=cfg.size[1], hz=cfg.size[2], cfg=shape_cfg, custom_attributes=attributes
        )
    else:
        vertices, faces = strawberry_mesh(cfg.size[0])
        mesh = newton.Mesh(vertices, faces.ravel(), compute_inertia=False)
        builder.add_shape_mesh(body, mesh=mesh, cfg=shape_cfg, custom_attributes=attributes)
    return body


def _inertia(cfg: ObjectCfg) -> wp.mat33:
    """Solid-body inertia about the centre of mass (the mesh uses its bounding cylinder)."""
    m = cfg.mass
    if cfg.shape == "sphere":
        i = 0.4 * m * cfg.size[0] ** 2
        return wp.mat33(i, 0.0, 0.0, 0.0, i, 0.0, 0.0, 0.0, i)
    if cfg.shape == "box":
        x, y, z = (2.0 * s for s in cfg.size)
        return wp.mat33(m * (y * y + z * z) / 12, 0.0, 0.0, 0.0, m * (x * x + z * z) / 12, 0.0, 0.0, 0.0,
                        m * (x * x + y * y) / 12)
    if cfg.shape == "mesh":
        radius, half_height = 0.017 * cfg.size[0], 0.020 * cfg.size[0]
    else:
        radius, half_height = cfg.size
    axial = 0.5 * m * radius**2
    transverse = m * (3.0 * radius**2 + (2.0 * half_height) ** 2) / 12.0
    return wp.mat33(transverse, 0.0, 0.0, 0.0, transverse, 0.0, 0.0, 0.0, axial)
