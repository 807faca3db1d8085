"""Package names that import their module on first access: the same objects as the module's, and a clear error for
a name the package does not have."""

import math
import sys
import types

import pytest

import tac_loco.sim
import tac_loco.tactile
from tac_loco.utils.lazy import on_first_use


def test_a_lazy_name_is_the_modules_object_and_is_kept_in_the_package():
    from tac_loco.sim import Simulation
    from tac_loco.sim.simulation import Simulation as module_simulation
    from tac_loco.tactile import TactileSensor
    from tac_loco.tactile.sensor import TactileSensor as module_sensor

    assert Simulation is module_simulation and TactileSensor is module_sensor
    assert vars(tac_loco.sim)["Simulation"] is Simulation


@pytest.mark.parametrize("package", [tac_loco.sim, tac_loco.tactile], ids=lambda package: package.__name__)
def test_every_exported_name_is_listed_and_resolves(package):
    assert set(package.__all__) <= set(dir(package))
    assert all(getattr(package, name) is not None for name in package.__all__)


def test_an_unknown_name_raises_attribute_error_naming_it():
    with pytest.raises(AttributeError, match="'tac_loco.sim' has no attribute 'Simulator'"):
        _ = tac_loco.sim.Simulator
    with pytest.raises(ImportError, match="Simulator"):
        from tac_loco.sim import Simulator  # noqa: F401


def test_a_name_is_fetched_from_its_module_and_set_on_the_package(monkeypatch):
    package = types.ModuleType("fake_package")
    monkeypatch.setitem(sys.modules, "fake_package", package)
    package_getattr, package_dir = on_first_use("fake_package", {"sqrt": "math"})
    assert "sqrt" in package_dir() and "sqrt" not in vars(package)
    assert package_getattr("sqrt") is math.sqrt and package.sqrt is math.sqrt
    with pytest.raises(AttributeError, match="'fake_package' has no attribute 'cbrt'"):
        package_getattr("cbrt")
