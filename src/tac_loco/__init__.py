"""tac-loco: tactile-informed whole-body loco-manipulation on NVIDIA Newton."""

from pathlib import Path

__version__ = "0.1.0"

REPO_ROOT = Path(__file__).resolve().parents[2]
"""The checkout root; robot assets live under ``REPO_ROOT / "robots"``."""
