"""Scene configuration: how many worlds, the robot entity, the object in its grasp, the sensors and the solver
settings. Plain data, importable without Newton (``scene.py`` builds the model from it)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from tac_loco.sim.entity import ArticulationCfg
from tac_loco.sim.object_cfg import ObjectCfg
from tac_loco.sim.sensor_cfg import SensorCfg


@dataclass
class PhysicsCfg:
    """Solver and contact settings; the values and their reasons are in docs/physics.md."""

    physics_dt: float = 0.005
    decimation: int = 4
    iterations: int = 7
    """The constraint solver's iteration cap. On a GPU every world waits for the slowest one's iterations, and at
    4096 envs under a policy that one hits the cap at every step: 7 instead of 10 made the replayed env step 10.8 %
    faster on an H100 with the same evaluation of the shipped policy (docs/physics.md, "Solver"). Runs before 2026-12-22
    trained with 10, which a resumed run keeps from its checkpoint."""
    ls_iterations: int = 10
    cone: str = "elliptic"
    impratio: float = 10.0
    enable_multiccd: bool = True
    """Up to four contact points per pad-object pair: a contact patch instead of a pivot point."""
    nconmax: int = 32
    njmax: int = 192
    contact_gap: float = 0.005
    ground_friction: float = 0.8
    use_graph: bool = True
    solver_options: dict[str, Any] = field(default_factory=dict)
    """Further ``SolverMuJoCo`` keyword arguments (e.g. ``{"solver": "cg", "ls_tolerance": 0.01}``), for option
    sweeps (``benchmarks/physics.py --solver-option``); empty keeps Newton's defaults."""
    warn_on_iteration_limits: bool = False
    """Print mujoco_warp's warnings when a step hits the solver or line-search iteration cap. Off by default: the
    caps are a deliberate speed trade-off. Capacity overflows (contacts, constraints) are always reported."""
    max_joint_speed: float = 1000.0
    """A joint velocity above this (rad/s or m/s) marks the env's state as exploded. A released 50 g object can
    legitimately spin at a few hundred rad/s, so the bound sits well above that and far below a diverged solve."""


@dataclass(kw_only=True)
class SceneCfg:
    """Everything needed to build the simulation: how many worlds, where, which robot, what in the hand, which sensors.

    A robot module fills it (``tac_loco.robots.entities``); nothing in the generic layers names a robot."""

    robot: ArticulationCfg
    num_envs: int = 1
    device: str = "cpu"
    env_spacing: float = 2.0
    physics: PhysicsCfg = field(default_factory=PhysicsCfg)
    object: ObjectCfg | None = None
    """A free object held at ``robot.ee_body`` between the pads (re-grasped at every reset); None: no object."""
    sensors: dict[str, SensorCfg] = field(default_factory=dict)
    """Named sensors, updated inside the captured step in this order and read as ``sim.sensor(name).data``."""
    initial_gripper_squeeze: float = 0.004
    """How far the gripper target closes past the object's surface at reset (m): the initial grip, and the target
    of gripper action 0. On the 30 mm cylinder: ~13 N per pad and a 23.5 mm pad gap at the mean pad stiffness,
    ~2 N at the softest, enough to hold it at the lowest randomised friction (docs/physics.md, "Gripper")."""
    initial_pad_penetration: float = 0.001
    """How far the pads start inside the object's surface (m), near the squeeze's equilibrium, so the grip holds
    from the first substep instead of the object dropping while the contact builds up."""
