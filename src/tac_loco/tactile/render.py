"""Render a pair of taxel maps as one RGB image, for logs, rerun and docs."""

from __future__ import annotations

import numpy as np
import torch
from PIL import Image, ImageDraw, ImageFont

from tac_loco.robots.go2_wx250s import TAXEL_GRID

_INFERNO = np.array([[0, 0, 4], [87, 16, 110], [188, 55, 84], [249, 142, 9], [252, 255, 164]], dtype=np.float32)
"""Five stops of matplotlib's inferno colormap, interpolated linearly (no matplotlib dependency)."""
_LABEL_HEIGHT = 18
_GAP = 8


def _colormap(values: np.ndarray) -> np.ndarray:
    stops = np.linspace(0.0, 1.0, len(_INFERNO))
    return np.stack([np.interp(values, stops, _INFERNO[:, c]) for c in range(3)], axis=-1).astype(np.uint8)


def render_tactile_pair(maps: np.ndarray | torch.Tensor, scale: int = 12, vmax: float | None = None) -> np.ndarray:
    """Left and right maps side by side, each ``scale`` px per taxel, colour-mapped on [0, vmax], labelled.

    Args:
        maps: anything with 2 * 12 * 32 values in (finger, row, col) order: raw (2, 12, 32) maps or a 768 observation.
        vmax: the value shown brightest; default the pair's peak (1 if both maps are zero).

    Returns:
        (H, W, 3) uint8 image; image rows follow taxel rows (sensor +y down), columns follow sensor +x.
    """
    values = maps.detach().cpu().numpy() if isinstance(maps, torch.Tensor) else np.asarray(maps)
    if values.size != 2 * TAXEL_GRID[0] * TAXEL_GRID[1]:
        raise ValueError(f"maps must hold 2 x {TAXEL_GRID[0]} x {TAXEL_GRID[1]} values, got shape {values.shape}")
    values = values.reshape(2, *TAXEL_GRID).astype(np.float32)
    top = float(values.max()) if vmax is None else vmax
    rgb = _colormap(np.clip(values / (top if top > 0 else 1.0), 0.0, 1.0))
    rgb = rgb.repeat(scale, axis=1).repeat(scale, axis=2)
    h, w = rgb.shape[1:3]
    canvas = Image.new("RGB", (2 * w + _GAP, h + _LABEL_HEIGHT), (255, 255, 255))
    draw = ImageDraw.Draw(canvas)
    font = ImageFont.load_default(size=_LABEL_HEIGHT - 4)
    for k, label in enumerate(("left", "right")):
        x0 = k * (w + _GAP)
        canvas.paste(Image.fromarray(rgb[k]), (x0, _LABEL_HEIGHT))
        draw.text((x0 + 2, 1), label, fill=(0, 0, 0), font=font)
    return np.asarray(canvas)
