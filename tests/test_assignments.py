"""``KEY=VALUE`` options: JSON values where they parse, and a refusal naming the bad key before anything is set."""

import pytest

from tac_loco.sim import PhysicsCfg
from tac_loco.utils.assignments import assign_fields, parse_assignment


def test_values_are_read_as_json_else_kept_as_text():
    assert parse_assignment("iterations=5") == ("iterations", 5)
    assert parse_assignment("solver_options={\"tolerance\": 1e-4}") == ("solver_options", {"tolerance": 1e-4})
    assert parse_assignment("cone=pyramidal") == ("cone", "pyramidal")
    assert parse_assignment("a=b=c") == ("a", "b=c")
    with pytest.raises(ValueError, match="'iterations' is not KEY=VALUE"):
        parse_assignment("iterations")


def test_assign_fields_sets_known_fields_and_refuses_an_unknown_one_before_setting_any():
    physics = PhysicsCfg()
    assert assign_fields(physics, ["iterations=5", "use_graph=false"], "--physics") == {
        "iterations": 5, "use_graph": False}
    assert physics.iterations == 5 and physics.use_graph is False
    with pytest.raises(ValueError, match=r"--physics 'iteration' is not a field of PhysicsCfg; allowed: \['cone'"):
        assign_fields(physics, ["ls_iterations=3", "iteration=2"], "--physics")
    assert physics.ls_iterations == 10
