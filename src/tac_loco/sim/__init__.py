"""Newton simulation of the tactile loco-manipulation scene."""

import warp as wp

# Warp 1.19 logs every kernel-module load at INFO level; a batch of envs loads ~60 modules per process.
wp.config.log_level = wp.LOG_WARNING

from tac_loco.sim.contact_forces import CONTACT_SLOTS
from tac_loco.sim.objects import OBJECT_SHAPES, ObjectCfg, strawberry_mesh
from tac_loco.sim.scene import PhysicsCfg, SceneCfg
from tac_loco.sim.simulation import SimData, Simulation

__all__ = [
    "CONTACT_SLOTS", "OBJECT_SHAPES", "ObjectCfg", "PhysicsCfg", "SceneCfg", "SimData", "Simulation", "strawberry_mesh",
]  # fmt: skip
