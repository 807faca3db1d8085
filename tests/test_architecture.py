"""The generic layers stay robot-agnostic: no module under sim/, managers/ or envs/ imports a robot module or names a
robot's joints, and no magic joint index survives in code or docs. Configs stay plain data that load no simulator."""

import ast
import re
import subprocess
import sys
from pathlib import Path

import pytest

from tac_loco.robots.go2_wx250s import ACTUATED_JOINTS, EE_BODY, PAD_GEOMS

ROOT = Path(__file__).resolve().parents[1]
GENERIC = [ROOT / "src" / "tac_loco" / layer for layer in ("sim", "managers", "envs")]
MODULES = sorted(path for layer in GENERIC for path in layer.rglob("*.py"))


def imported_modules(path: Path) -> set[str]:
    """Every module an ``import`` or ``from ... import`` of the file names, the imported names included."""
    names = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            names |= {alias.name for alias in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module:
            names |= {node.module} | {f"{node.module}.{alias.name}" for alias in node.names}
    return names


def test_the_generic_layers_are_found():
    assert len(MODULES) > 20 and all(layer.is_dir() for layer in GENERIC)


@pytest.mark.parametrize("path", MODULES, ids=lambda path: str(path.relative_to(ROOT)))
def test_generic_module_imports_no_robot(path):
    robots = sorted(name for name in imported_modules(path) if name.startswith("tac_loco.robots"))
    assert robots == [], f"{path.relative_to(ROOT)} imports {robots}"


@pytest.mark.parametrize("path", MODULES, ids=lambda path: str(path.relative_to(ROOT)))
def test_generic_module_names_no_robot_part(path):
    text = path.read_text()
    parts = [*(joint for joint in ACTUATED_JOINTS if "_" in joint), EE_BODY, *PAD_GEOMS]  # not plain words
    named = [name for name in parts if re.search(rf"\b{name}\b", text)]
    assert named == [], f"{path.relative_to(ROOT)} names robot parts {named}"


def test_no_magic_joint_indices_in_code_or_docs():
    """rl/ (owned elsewhere) is left out until its checkpoint loader takes the task's learner config."""
    patterns = [r"slice\(0, 12\)", r"\[:, ?12:18\]", r"num_actions == 19", r"slice\(12, 18\)", r"\[:, ?:12\]"]
    code = [path for path in ROOT.glob("src/tac_loco/**/*.py") if "rl" not in path.relative_to(ROOT).parts]
    files = [*code, *ROOT.glob("docs/*.md"), ROOT / "README.md", ROOT / "train.py"]
    hits = [f"{path.relative_to(ROOT)}: {p}" for path in files for p in patterns if re.search(p, path.read_text())]
    assert hits == []


SIMULATOR_MODULES = ("newton", "mujoco", "mujoco_warp", "tac_loco.sim.simulation", "tac_loco.tactile.sensor")


def test_task_configs_build_without_loading_the_simulator():
    """Every task's env and learner config, registered for Hydra as train.py does, builds without importing Newton or
    MuJoCo Warp (seconds of kernel definitions), so that a bad override or ``--cfg job`` answers in seconds."""
    code = (
        "import sys; from pathlib import Path; from tac_loco.agent_cfg import register_agent_group; "
        "from tac_loco.env_tree import register_env_group; register_env_group(Path('tasks/task')); "
        f"register_agent_group(Path('tasks/task')); print([m for m in {SIMULATOR_MODULES!r} if m in sys.modules])"
    )
    result = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip().splitlines()[-1] == "[]"
