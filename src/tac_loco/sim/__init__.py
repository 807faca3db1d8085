"""Newton simulation of the tactile loco-manipulation scene."""

from tac_loco.sim.contact_forces import CONTACT_SLOTS
from tac_loco.sim.objects import OBJECT_SHAPES, ObjectCfg, strawberry_mesh
from tac_loco.sim.scene import PhysicsCfg, SceneCfg
from tac_loco.sim.simulation import SimData, Simulation

__all__ = [
    "CONTACT_SLOTS", "OBJECT_SHAPES", "ObjectCfg", "PhysicsCfg", "SceneCfg", "SimData", "Simulation", "strawberry_mesh",
]  # fmt: skip
