"""Newton simulation of a scene: a robot entity, an optional grasped object, sensors.

The configs are imported here directly; the simulation and the sensors, which load Newton and MuJoCo Warp (seconds
of kernel definitions), on first access, so building and checking a task config never pays for the simulator.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import warp as wp

# Warp 1.19 logs every kernel-module load at INFO level; a batch of envs loads ~60 modules per process.
wp.config.log_level = wp.LOG_WARNING

from tac_loco.sim.entity import ActuatorGroupCfg, ArticulationCfg, MimicJointCfg
from tac_loco.sim.object_cfg import OBJECT_SHAPES, ObjectCfg, strawberry_mesh
from tac_loco.sim.scene_cfg import PhysicsCfg, SceneCfg
from tac_loco.sim.sensor_cfg import ContactForceSensorCfg, ContactSlotCfg, SensorCfg, TactileArrayCfg
from tac_loco.utils.lazy import on_first_use

if TYPE_CHECKING:
    from tac_loco.sim.sensors import ContactForceSensor, Sensor
    from tac_loco.sim.simulation import SimData, Simulation
    from tac_loco.sim.tactile_bridge import TactileArraySensor

__getattr__, __dir__ = on_first_use(
    __name__,
    {
        "ContactForceSensor": "tac_loco.sim.sensors",
        "Sensor": "tac_loco.sim.sensors",
        "SimData": "tac_loco.sim.simulation",
        "Simulation": "tac_loco.sim.simulation",
        "TactileArraySensor": "tac_loco.sim.tactile_bridge",
    },
)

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
