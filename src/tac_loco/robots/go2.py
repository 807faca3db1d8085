"""The Unitree Go2 alone (no arm): its MJCF and the names its tasks use.

The numbers (joint names, leg gains and limits, default leg pose, trunk height) are the Go2 + WidowX 250s robot's,
taken from ``tac_loco.robots.go2_wx250s``, their one source; ``robots/go2/go2.xml`` is the Go2 part of that robot's
MJCF. The scene config is built by ``tac_loco.robots.entities.go2_scene_cfg``.
"""

from __future__ import annotations

from tac_loco import ASSETS_DIR
from tac_loco.robots.go2_wx250s import FEET_BODIES, FOOT_GEOMS, LEG_JOINTS, NOMINAL_TRUNK_HEIGHT, TRUNK_BODY

MJCF_PATH = ASSETS_DIR / "go2" / "go2.xml"

__all__ = ["FEET_BODIES", "FOOT_GEOMS", "LEG_JOINTS", "MJCF_PATH", "NOMINAL_TRUNK_HEIGHT", "TRUNK_BODY"]
