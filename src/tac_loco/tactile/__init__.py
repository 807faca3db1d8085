"""Tactile arrays on the gripper pads: taxel layout, the SDF force kernel, the sensor and a map renderer.

The sensor and its kernels (which import Newton) load on first access, so the sensor's config is named in a scene
config without loading the simulator.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from tac_loco.tactile.layout import TaxelLayout, fin_pad_mesh, flat_layout, flat_pad_mesh, planar_grid, project_grid
from tac_loco.tactile.render import render_tactile_pair
from tac_loco.tactile.sensor_cfg import TactileSensorCfg
from tac_loco.utils.lazy import on_first_use

if TYPE_CHECKING:
    from tac_loco.tactile.sensor import NUM_FINGERS, OBS_DIM, SHAPES, TactileSensor, compute_taxel_forces, shape_id

_SENSOR_NAMES = ("NUM_FINGERS", "OBS_DIM", "SHAPES", "TactileSensor", "compute_taxel_forces", "shape_id")
__getattr__, __dir__ = on_first_use(__name__, dict.fromkeys(_SENSOR_NAMES, "tac_loco.tactile.sensor"))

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
