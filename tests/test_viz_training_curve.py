"""The training-curve plot merges a resumed run's event files and names a missing scalar."""

import time

import pytest
from PIL import Image
from torch.utils.tensorboard import SummaryWriter

from tac_loco.viz.training_curve import REWARD_TAG, SUCCESS_TAG, plot_training_curve, read_scalars


def write_segment(run_dir, iterations, success, tags=(SUCCESS_TAG, REWARD_TAG)):
    writer = SummaryWriter(log_dir=str(run_dir))
    for it in iterations:
        for tag in tags:
            writer.add_scalar(tag, success if tag == SUCCESS_TAG else 2.0 * it, it)
    writer.close()
    time.sleep(1.1)  # event files are named by the second they were created in


def test_resumed_segments_merge_with_the_later_file_winning(tmp_path):
    write_segment(tmp_path, range(0, 5), success=0.2)
    write_segment(tmp_path, range(4, 8), success=0.6)  # resumed from iteration 4's checkpoint
    series, starts = read_scalars(tmp_path, (SUCCESS_TAG, REWARD_TAG))
    assert sorted(series[SUCCESS_TAG]) == list(range(8)) and starts == [4]
    assert series[SUCCESS_TAG][3] == pytest.approx(0.2) and series[SUCCESS_TAG][4] == pytest.approx(0.6)
    out = plot_training_curve(tmp_path, tmp_path / "curve.png")
    assert Image.open(out).size[0] > 400


def test_missing_scalar_and_missing_files_are_reported(tmp_path):
    with pytest.raises(FileNotFoundError, match="no tensorboard event files"):
        read_scalars(tmp_path, (SUCCESS_TAG,))
    write_segment(tmp_path, range(2), success=0.1, tags=(REWARD_TAG,))
    with pytest.raises(KeyError, match="Metrics/object_lost/success"):
        read_scalars(tmp_path, (SUCCESS_TAG, REWARD_TAG))
