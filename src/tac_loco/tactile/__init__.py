"""Tactile arrays on the gripper pads: taxel layout, the SDF force kernel, the sensor and a map renderer."""

from tac_loco.tactile.layout import TaxelLayout, fin_pad_mesh, flat_layout, flat_pad_mesh, planar_grid, project_grid
from tac_loco.tactile.render import render_tactile_pair
from tac_loco.tactile.sensor import (
    NUM_FINGERS,
    OBS_DIM,
    SHAPES,
    TactileSensor,
    TactileSensorCfg,
    compute_taxel_forces,
    shape_id,
)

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
