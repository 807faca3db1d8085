"""tac-loco: tactile-informed whole-body loco-manipulation on NVIDIA Newton."""

from pathlib import Path

__version__ = "0.1.0"

ASSETS_DIR = Path(__file__).parent / "assets"
"""The robot MJCF files, shipped inside the package: in a checkout a link to the top-level ``robots/`` folder, in an
installed package a copy of its MJCF files."""
