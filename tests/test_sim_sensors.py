"""The sensor lifecycle on the Go2 scene: config -> build on the model -> update at its own rate inside the captured
step -> reset -> data by name; and the contact-force sensor's slot resolution."""

from dataclasses import dataclass

import pytest
import torch
import warp as wp

from tac_loco.robots.entities import go2_scene_cfg
from tac_loco.sim import ContactForceSensorCfg, ContactSlotCfg, PhysicsCfg, Sensor, SensorCfg, Simulation


@wp.kernel
def count_update(data: wp.array2d[float], body_q: wp.array[wp.transform], stride: int):
    env = wp.tid()
    data[env, 0] = data[env, 0] + 1.0
    data[env, 1] = wp.transform_get_translation(body_q[env * stride])[2]


class UpdateCounter(Sensor):
    """``data`` (N, 2): how many updates since the last reset, and the trunk height (m) at the last one."""

    def __init__(self, name: str, cfg: SensorCfg, sim: Simulation) -> None:
        super().__init__(name, cfg, sim)
        self._data = torch.zeros(sim.num_envs, 2, device=sim.device)
        self._data_wp = wp.from_torch(self._data)
        self.built_with_bodies = list(sim.body_names)

    @property
    def data(self) -> torch.Tensor:
        return self._data

    def update(self, sim: Simulation) -> None:
        """Warp launches only: the captured graph replays nothing else."""
        wp.launch(count_update, dim=sim.num_envs, inputs=[self._data_wp, sim.state.body_q, sim.bodies_per_env])


@dataclass(kw_only=True)
class UpdateCounterCfg(SensorCfg):
    def build(self, name: str, sim: Simulation) -> UpdateCounter:
        return UpdateCounter(name, self, sim)


def scene(use_graph: bool, **sensors: SensorCfg):
    cfg = go2_scene_cfg(num_envs=2, physics=PhysicsCfg(use_graph=use_graph))
    cfg.sensors |= sensors
    return Simulation(cfg)


@pytest.mark.parametrize("use_graph", [False, True])
def test_sensor_lifecycle_config_build_update_reset_data(use_graph):
    sim = scene(use_graph, every_step=UpdateCounterCfg(), fast=UpdateCounterCfg(update_period=0.01))
    every_step, fast = sim.sensor("every_step"), sim.sensor("fast")
    assert every_step.built_with_bodies[0] == "base" and fast.substeps_per_update == 2
    sim.step()  # the graph capture's warm-up pass must not count
    assert every_step.data[:, 0].tolist() == [1.0, 1.0] and fast.data[:, 0].tolist() == [2.0, 2.0]
    sim.step()
    sim.reset_masked(torch.tensor([True, False]))
    assert fast.data[:, 0].tolist() == [0.0, 4.0] and every_step.data[0].tolist() == [0.0, 0.0]
    sim.step()
    assert fast.data[:, 0].tolist() == [2.0, 6.0]
    assert torch.allclose(every_step.data[:, 1], sim.data.root_pose[:, 2])  # read after the last substep


def test_sensor_errors_name_the_sensor_and_the_allowed_values():
    with pytest.raises(ValueError, match=r"sensor 'slow': update_period=0.03 s must divide the control step"):
        scene(False, slow=UpdateCounterCfg(update_period=0.03))
    sim = scene(False)
    with pytest.raises(KeyError, match=r"no sensor 'lidar'; sensors: \['contact_forces'\]"):
        sim.sensor("lidar")
    contacts = sim.sensor("contact_forces")
    with pytest.raises(KeyError, match=r"unknown slot group 'pads'; allowed: \['feet'\]"):
        contacts.group("pads")
    bad = ContactForceSensorCfg(slots={"tail": ContactSlotCfg(shapes=("tail",))})
    with pytest.raises(ValueError, match=r"sensor 'bad': shape 'tail' is unknown"):
        scene(False, bad=bad)
    with pytest.raises(ValueError, match=r"against='wall' is unknown; allowed: \['ground', 'object'\]"):
        ContactSlotCfg(against="wall")


def test_go2_contact_sensor_carries_the_weight_on_the_feet():
    sim = scene(True)
    for _ in range(50):
        sim.step()
    contacts = sim.sensor("contact_forces")
    assert contacts.slot_names == ("FL_foot", "FR_foot", "RL_foot", "RR_foot", "trunk")
    weight = float(sim.model.body_mass.numpy()[: len(sim.body_names)].sum()) * 9.81
    assert torch.allclose(contacts.group("feet")[..., 2].sum(dim=1), torch.full((2,), weight), rtol=0.1)
    assert (contacts.data[:, contacts.slot("trunk")].abs() < 1e-6).all()
