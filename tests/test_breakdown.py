"""``tac_loco.eval.breakdown``: success and held rates of an evaluation's episodes grouped by per-episode quantities."""

import gzip
import json
import math

import pytest
import torch

from tac_loco.eval.breakdown import breakdown, group_masks, is_yes_no, main
from tac_loco.eval.plots import distinct_labels


def summary_with_failures_under_a_lasting_pull() -> dict:
    """Eight episodes: the pull snapped in the first four; of the four where it did not, the two with the largest
    peak pull failed (held, but the EE ended 60 mm off)."""
    return {
        "task": "tac_loco", "episodes": 8, "success_rate": 0.75, "mean_grasp_force_n": 10.0,
        "mean_gripper_width_mm": 24.0, "retention": {},
        "scenario": {"object": None, "disturbance_n": None, "gripper_offset": None},
        "per_episode": {
            "success": [1, 1, 1, 1, 1, 1, 0, 0],
            "held": [1, 1, 1, 1, 1, 1, 1, 1],
            "final_ee_error_m": [0.01, 0.01, 0.02, 0.02, 0.01, 0.02, 0.06, 0.06],
            "pull_released": [1, 1, 1, 1, 0, 0, 0, 0],
            "peak_pull_force_n": [1.0, 2.0, 8.0, 9.0, 1.0, 2.0, 8.0, 9.0],
        },
    }


def test_the_failures_show_up_in_the_group_of_the_lasting_strong_pulls():
    rows = breakdown(summary_with_failures_under_a_lasting_pull(), by="peak_pull_force_n", within="pull_released",
                     bins=2)
    assert [(row.within, row.by_range, row.episodes, row.success_rate) for row in rows] == [
        ("pull_released: no", "peak_pull_force_n: 1 to 5", 2, 1.0),
        ("pull_released: no", "peak_pull_force_n: 5 to 9", 2, 0.0),
        ("pull_released: yes", "peak_pull_force_n: 1 to 5", 2, 1.0),
        ("pull_released: yes", "peak_pull_force_n: 5 to 9", 2, 1.0),
    ]
    assert rows[1].median_final_ee_error_m == pytest.approx(0.06) and all(row.held_rate == 1.0 for row in rows)


def test_without_within_every_episode_is_one_group_and_a_yes_no_quantity_splits_in_two():
    rows = breakdown(summary_with_failures_under_a_lasting_pull(), by="pull_released")
    assert [(row.within, row.by_range, row.episodes, row.success_rate) for row in rows] == [
        ("all", "pull_released: no", 4, 0.5), ("all", "pull_released: yes", 4, 1.0)]


def test_an_episode_with_a_null_value_is_left_out_of_the_groups_by_it():
    summary = summary_with_failures_under_a_lasting_pull()
    summary["per_episode"]["peak_pull_force_n"][7] = None  # evaluate.py writes a non-finite value as null
    summary["per_episode"]["final_ee_error_m"][6] = None
    rows = breakdown(summary, by="peak_pull_force_n", within="pull_released", bins=2)
    assert [row.episodes for row in rows] == [2, 1, 2, 2]
    assert rows[1].success_rate == 0.0 and math.isnan(rows[1].median_final_ee_error_m)  # its one EE error is null


def test_quantile_bins_cover_every_episode_once():
    values = torch.tensor([0.5, 3.0, 3.0, 3.0, 7.0, 1.0, 2.0, 9.5], dtype=torch.float64)
    masks = group_masks(values, bins=3)
    assert len(masks) == 3
    assert torch.stack([mask for _, mask in masks]).sum(dim=0).tolist() == [1] * 8
    assert is_yes_no(torch.tensor([0.0, 1.0, 1.0])) and not is_yes_no(values)


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"by": "grasp_force"}, r"per-episode key 'grasp_force' is not in this summary; allowed: \['final_ee_error_m'"),
    ({"by": "pull_released", "within": "peak_pull_force_n"}, r"--within 'peak_pull_force_n' must be a yes/no"),
    ({"by": "peak_pull_force_n", "bins": 0}, r"--bins must be at least 1, got 0"),
])
def test_a_bad_key_or_bin_count_is_refused_by_name(kwargs: dict, message: str):
    with pytest.raises(ValueError, match=message):
        breakdown(summary_with_failures_under_a_lasting_pull(), **kwargs)


def test_the_command_reads_a_gzipped_summary_and_writes_the_table(tmp_path, capsys):
    path = tmp_path / "summary.json.gz"
    path.write_bytes(gzip.compress(json.dumps(summary_with_failures_under_a_lasting_pull()).encode()))
    out = tmp_path / "breakdown.md"
    assert main([str(path), "--by", "peak_pull_force_n", "--within", "pull_released", "--bins", "2",
                 "--markdown", str(out)]) == 0
    table = out.read_text()
    assert table == capsys.readouterr().out
    assert "| tac_loco | pull_released: no | peak_pull_force_n: 5 to 9 | 2 | 0.0 % | 100.00 % | 60.0 |" in table
    assert len(table.splitlines()) == 2 + 4


def test_summaries_of_one_policy_under_other_env_settings_are_named_by_their_files():
    summary = summary_with_failures_under_a_lasting_pull()
    assert distinct_labels([summary, summary], ["a.json", "b.json"]) == ["tac_loco, a.json", "tac_loco, b.json"]
    assert distinct_labels([summary], ["a.json"]) == ["tac_loco"]
