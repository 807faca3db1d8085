"""Newton simulation of a scene: a robot entity, an optional grasped object, sensors."""

import warp as wp

# Warp 1.19 logs every kernel-module load at INFO level; a batch of envs loads ~60 modules per process.
wp.config.log_level = wp.LOG_WARNING

from tac_loco.sim.entity import ActuatorGroupCfg, ArticulationCfg, MimicJointCfg
from tac_loco.sim.objects import OBJECT_SHAPES, ObjectCfg, strawberry_mesh
from tac_loco.sim.scene import PhysicsCfg, SceneCfg
from tac_loco.sim.sensors import ContactForceSensor, ContactForceSensorCfg, ContactSlotCfg, Sensor, SensorCfg
from tac_loco.sim.simulation import SimData, Simulation
from tac_loco.sim.tactile_bridge import TactileArrayCfg, TactileArraySensor

__all__ = [
    "OBJECT_SHAPES",
    "ActuatorGroupCfg",
    "ArticulationCfg",
    "ContactForceSensor",
    "ContactForceSensorCfg",
    "ContactSlotCfg",
    "MimicJointCfg",
    "ObjectCfg",
    "PhysicsCfg",
    "SceneCfg",
    "Sensor",
    "SensorCfg",
    "SimData",
    "Simulation",
    "TactileArrayCfg",
    "TactileArraySensor",
    "strawberry_mesh",
]
