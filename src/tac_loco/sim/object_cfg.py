"""The grasped object's config and its procedural strawberry mesh: plain data and numpy, no Newton import, so
task configs are built and checked without loading the simulator (``objects.py`` adds the shape to a model).

Local frame convention (shared with the tactile SDFs): the cylinder and capsule axis is the object's local z; the
box is axis-aligned.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

OBJECT_SHAPES = ("cylinder", "sphere", "box", "capsule", "mesh")
DEFAULT_SIZES: dict[str, tuple[float, ...]] = {
    "cylinder": (0.015, 0.03),
    "sphere": (0.02,),
    "box": (0.02, 0.015, 0.02),
    "capsule": (0.015, 0.02),
    "mesh": (1.0,),
}
"""Sizes used when only a shape is named: all about 30-40 mm across the pads, like the paper's objects."""


@dataclass
class ObjectCfg:
    """A rigid object held between the pads.

    ``size`` is interpreted per shape: cylinder/capsule (radius, half_height), sphere (radius,), box
    (half_x, half_y, half_z), mesh (scale,) applied to the procedural strawberry (about 34 mm wide, 40 mm tall).
    """

    shape: str = "cylinder"
    size: tuple[float, ...] = DEFAULT_SIZES["cylinder"]
    mass: float = 0.05
    friction: float = 0.8

    def validate(self) -> None:
        if self.shape not in OBJECT_SHAPES:
            raise ValueError(f"object.shape={self.shape!r} is not a known shape; allowed: {list(OBJECT_SHAPES)}")
        expected = {"cylinder": 2, "capsule": 2, "sphere": 1, "box": 3, "mesh": 1}[self.shape]
        if len(self.size) != expected or any(s <= 0.0 for s in self.size):
            raise ValueError(
                f"object.size={tuple(self.size)!r} is invalid for shape {self.shape!r}: expected {expected} "
                "positive value(s)"
            )
        if self.mass <= 0.0:
            raise ValueError(f"object.mass={self.mass} must be positive")

    def grasp_half_width(self) -> float:
        """Half the object's extent across the pads (the gripper's y axis), where the pad faces touch it."""
        if self.shape == "box":
            return self.size[1]
        if self.shape == "mesh":
            vertices, _ = strawberry_mesh(self.size[0])
            return float(np.abs(vertices[:, 1]).max())
        return self.size[0]


def strawberry_mesh(scale: float = 1.0, rings: int = 16, segments: int = 24) -> tuple[np.ndarray, np.ndarray]:
    """A closed, convex-ish strawberry-like triangle mesh centred at its grasp height.

    Profile: a rounded shoulder near the top tapering to a blunt tip below, radius r(z) from a smooth bump.
    Returns (vertices (V, 3) float32, triangle indices (F, 3) int32) with outward winding.
    """
    height = 0.040 * scale
    max_radius = 0.017 * scale
    t = np.linspace(0.0, 1.0, rings + 2)[1:-1]  # exclude the poles, added below
    profile = max_radius * np.sin(np.pi * t) ** 0.8 * (0.55 + 0.45 * t)
    z = height * (t - 0.6)
    angles = np.linspace(0.0, 2.0 * np.pi, segments, endpoint=False)
    ring_vertices = np.stack(
        [
            (profile[:, None] * np.cos(angles)[None, :]).ravel(),
            (profile[:, None] * np.sin(angles)[None, :]).ravel(),
            np.repeat(z, segments),
        ],
        axis=1,
    )
    bottom = np.array([[0.0, 0.0, -0.6 * height]])
    top = np.array([[0.0, 0.0, 0.4 * height]])
    vertices = np.concatenate([ring_vertices, bottom, top]).astype(np.float32)
    bottom_index, top_index = len(ring_vertices), len(ring_vertices) + 1

    faces = []
    for ring in range(rings - 1):
        for seg in range(segments):
            a = ring * segments + seg
            b = ring * segments + (seg + 1) % segments
            c = a + segments
            d = b + segments
            faces += [(a, b, d), (a, d, c)]
    for seg in range(segments):
        faces.append((bottom_index, (seg + 1) % segments, seg))
        last = (rings - 1) * segments
        faces.append((top_index, last + seg, last + (seg + 1) % segments))
    return vertices, np.asarray(faces, dtype=np.int32)
