"""render_tactile_pair: image size, colour scale and left/right placement."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from tac_loco.tactile import render_tactile_pair


def test_render_places_left_and_right_maps():
    maps = np.zeros((2, 12, 32), np.float32)
    maps[1, 3, 7] = 2.0
    image = render_tactile_pair(maps, scale=10)
    assert image.dtype == np.uint8 and image.shape == (18 + 120, 2 * 320 + 8, 3)
    left, right = image[18:, :320], image[18:, 328:]
    assert (left == [0, 0, 4]).all()  # zero maps to the colormap's dark end
    assert (right[35, 75] == [252, 255, 164]).all()  # the peak taxel (3, 7) is brightest
    assert (image[:18] != 255).any()  # labels drawn


def test_render_accepts_a_flat_observation_and_rejects_other_sizes():
    obs = torch.rand(768)
    assert render_tactile_pair(obs, vmax=1.0).shape[2] == 3
    with pytest.raises(ValueError, match="maps must hold 2 x 12 x 32 values"):
        render_tactile_pair(np.zeros((12, 32)))
