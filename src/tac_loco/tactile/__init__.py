"""Tactile arrays on the gripper pads: taxel layout, the SDF force kernel, the sensor and a map renderer.

The sensor and its kernels (which import Newton) load on first access, so the sensor's config is named in a scene
config without loading the simulator.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from tac_loco.tactile.layout import TaxelLayout, fin_pad_mesh, flat_layout, flat_pad_mesh, planar_grid, project_grid
from tac_loco.tactile.render import render_tactile_pair
from tac_loco.tactile.sensor_cfg import TactileSensorCfg

if TYPE_CHECKING:
    from tac_loco.tactile.sensor import NUM_FINGERS, OBS_DIM, SHAPES, TactileSensor, compute_taxel_forces, shape_id

_ON_FIRST_USE = ("NUM_FINGERS", "OBS_DIM", "SHAPES", "TactileSensor", "compute_taxel_forces", "shape_id")
"""Names of ``tac_loco.tactile.sensor``, the module that loads the kernels."""


def __getattr__(name: str) -> Any:
    if name not in _ON_FIRST_USE:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module("tac_loco.tactile.sensor"), name)
    globals()[name] = value
    return value


__all__ = [
    "NUM_FINGERS",
    "OBS_DIM",
    "SHAPES",
    "TactileSensor",
    "TactileSensorCfg",
    "TaxelLayout",
    "compute_taxel_forces",
    "fin_pad_mesh",
    "flat_layout",
    "flat_pad_mesh",
    "planar_grid",
    "project_grid",
    "render_tactile_pair",
    "shape_id",
]
