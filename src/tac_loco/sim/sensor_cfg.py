"""Sensor configs, named on the scene (``SceneCfg.sensors``): plain data, importable without Newton or MuJoCo Warp.

Each config's ``build`` imports its sensor's module on first use, so building and checking a task config never
loads the simulator's kernels (``sensors.py`` and ``tactile_bridge.py`` hold the sensors themselves).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from tac_loco.tactile.sensor_cfg import TactileSensorCfg

if TYPE_CHECKING:
    from tac_loco.sim.sensors import ContactForceSensor, Sensor
    from tac_loco.sim.simulation import Simulation
    from tac_loco.sim.tactile_bridge import TactileArraySensor

GROUND, OBJECT = 0, 1
"""Geom classes a contact slot can be measured against."""
COUNTERPARTS = {"ground": GROUND, "object": OBJECT}
"""``ContactSlotCfg.against`` names and their geom classes."""


@dataclass(kw_only=True)
class SensorCfg(ABC):
    """What every sensor config has: its update period."""

    update_period: float | None = None
    """Seconds between updates; None updates once per control step, after its last substep. A period must divide
    the control step into whole numbers of physics substeps."""

    @abstractmethod
    def build(self, name: str, sim: Simulation) -> Sensor:
        """The sensor of this config on a built simulation."""


@dataclass(frozen=True)
class ContactSlotCfg:
    """One measured contact force: the summed force on a set of robot shapes from contacts with ``against``.

    ``shapes`` None takes every robot shape that no other slot names and that is not on ``exclude_bodies`` (e.g.
    the trunk and the arm, measured against the ground to detect a fall)."""

    shapes: tuple[str, ...] | None = None
    against: str = "ground"
    exclude_bodies: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        if self.against not in COUNTERPARTS:
            raise ValueError(f"contact slot against={self.against!r} is unknown; allowed: {sorted(COUNTERPARTS)}")


@dataclass(kw_only=True)
class ContactForceSensorCfg(SensorCfg):
    """Net contact force per slot (world frame, N) from MuJoCo Warp's solved contacts of the last substep."""

    slots: dict[str, ContactSlotCfg]
    groups: dict[str, tuple[str, ...]] = field(default_factory=dict)
    """Named runs of consecutive slots (e.g. ``feet``), read as one (N, k, 3) view with ``ContactForceSensor.group``."""

    def build(self, name: str, sim: Simulation) -> ContactForceSensor:
        from tac_loco.sim.sensors import ContactForceSensor

        return ContactForceSensor(name, self, sim)


@dataclass(kw_only=True)
class TactileArrayCfg(SensorCfg):
    """Two taxel arrays at the pad sites, reading the grasped object's SDF; ``tactile`` is the sensor model."""

    tactile: TactileSensorCfg = field(default_factory=TactileSensorCfg)
    sites: tuple[str, str]
    """MJCF sites of the left and right pad faces (+z the face normal toward the object)."""
    pad_shapes: tuple[str, str]
    """The pads' collision shapes, whose MuJoCo contact stiffness follows the randomised pad stiffness."""

    def __post_init__(self) -> None:
        if self.update_period is None:
            self.update_period = self.tactile.update_period
        elif self.update_period != self.tactile.update_period:  # checked here too, so a config edit fails early
            raise ValueError(
                f"update_period={self.update_period} disagrees with tactile.update_period={self.tactile.update_period}"
            )

    def build(self, name: str, sim: Simulation) -> TactileArraySensor:
        from tac_loco.sim.tactile_bridge import TactileArraySensor

        return TactileArraySensor(name, self, sim)
