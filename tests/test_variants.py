"""The five TAC-LOCO variants differ only where the paper's comparisons differ; the physics is the same in all.

The paper removes the tactile input (proprioception-only baseline), the gripper action and tactile input (Deep
Whole-Body Control, FixedGripper), or reward terms (the two ablations). Everything else (scene, solver, objects, the
tactile sensor's pad-stiffness randomisation, every event, command and termination) must be identical, or a
variant's result would mix the removed component with a physics change.
"""

import dataclasses

import pytest

from tac_loco.robots.entities import TACTILE_SENSOR
from tac_loco.sim.sensor_cfg import TactileArrayCfg
from tac_loco.tasks.tac_loco.env_cfg import TASK_IDS, tac_loco_env_cfg, variant_cfg

VARIANTS = tuple(TASK_IDS)
REFERENCE = "tactile"
PAPER_DIFFERENCES = {"observations", "actions", "rewards"}
"""The only env-config fields a variant may change; which entries of them is checked below."""


@pytest.fixture(scope="module")
def cfgs():
    return {name: tac_loco_env_cfg(variant_cfg(name)) for name in VARIANTS}


@pytest.mark.parametrize("variant", VARIANTS)
def test_scene_physics_events_commands_and_terminations_are_identical(cfgs, variant):
    reference, cfg = cfgs[REFERENCE], cfgs[variant]
    fields = {f.name for f in dataclasses.fields(cfg)} - PAPER_DIFFERENCES
    assert {"scene", "events", "commands", "terminations", "episode_length_s"} <= fields
    for name in sorted(fields):
        assert getattr(cfg, name) == getattr(reference, name), f"{variant} changes {name}"
    # the pad compliance exists whether or not the maps are observed
    assert isinstance(cfg.scene.sensors.get(TACTILE_SENSOR), TactileArrayCfg)
    assert cfg.scene.physics == reference.scene.physics and cfg.scene.object == reference.scene.object
    for name, event in reference.events.items():
        mine = cfg.events[name]
        assert (mine.func, mine.mode, mine.params) == (event.func, event.mode, event.params), name
    assert "tactile" in cfg.events  # the pad-stiffness and offset randomisation


@pytest.mark.parametrize("variant", VARIANTS)
def test_observations_differ_only_by_the_tactile_group(cfgs, variant):
    reference, cfg = cfgs[REFERENCE].observations, cfgs[variant].observations
    tactile = variant not in ("proprio", "fixed_gripper")
    assert ("tactile" in cfg) == tactile
    assert {k: v for k, v in cfg.items() if k != "tactile"} == {k: v for k, v in reference.items() if k != "tactile"}


@pytest.mark.parametrize("variant", VARIANTS)
def test_actions_differ_only_by_the_gripper(cfgs, variant):
    reference, cfg = cfgs[REFERENCE].actions, cfgs[variant].actions
    assert ("gripper" in cfg) == (variant != "fixed_gripper")
    assert {k: v for k, v in cfg.items() if k != "gripper"} == {k: v for k, v in reference.items() if k != "gripper"}
    if "gripper" in cfg:
        assert cfg["gripper"] == reference["gripper"]


def _terms(cfg) -> dict[str, object]:
    return {f"{group}/{name}": term for group, g in cfg.rewards.items() for name, term in g.terms.items()}


@pytest.mark.parametrize(
    ("variant", "removed"),
    [
        ("tactile", set()),
        ("proprio", set()),
        ("no_force_reward", {"manip/force_moderation"}),
        ("no_slip_retention", {"manip/slip", "manip/retention"}),
        ("fixed_gripper", set()),
    ],
)
def test_rewards_differ_only_by_the_removed_terms(cfgs, variant, removed):
    reference, cfg = _terms(cfgs[REFERENCE]), _terms(cfgs[variant])
    assert set(reference) - set(cfg) == removed and set(cfg) <= set(reference)
    rated_without_gripper = {"manip/action_rate", "manip/action_smoothness"} if variant == "fixed_gripper" else set()
    for name in set(cfg) - rated_without_gripper:
        assert cfg[name] == reference[name], name
    for name in rated_without_gripper:  # the gripper has no action to rate; the arm's is rated as in the others
        assert cfg[name].params == {"action_terms": ("arm",)}
        assert (cfg[name].func, cfg[name].weight) == (reference[name].func, reference[name].weight)
    assert list(cfgs[variant].rewards) == list(cfgs[REFERENCE].rewards)
