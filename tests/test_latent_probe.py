"""The latent probe: held-out R^2 of a ridge read-out, and the CLI on an untrained checkpoint of the tactile task."""

from __future__ import annotations

import json
import math
import subprocess
import sys

import pytest
import torch
from test_rl_export import _saved_fresh_runner

from tac_loco.eval import latent_probe


def test_held_out_r2_is_near_one_for_a_linear_target_and_near_zero_for_an_unrelated_one() -> None:
    generator = torch.Generator().manual_seed(0)
    features = torch.randn(2000, 8, generator=generator)
    linear = features @ torch.randn(8, 1, generator=generator) + 0.01 * torch.randn(2000, 1, generator=generator)
    unrelated = torch.randn(2000, 1, generator=generator)
    fit_rows = torch.arange(2000) < 1000
    r2 = latent_probe.held_out_r2(features, torch.cat([linear, unrelated], dim=1), fit_rows)
    assert r2[0] > 0.999 and abs(r2[1]) < 0.02, r2


def test_a_term_whose_held_out_rows_are_constant_has_no_r2() -> None:
    features = torch.randn(100, 3)
    target = torch.cat([torch.randn(50, 1), torch.ones(50, 1)])
    fit_rows = torch.arange(100) < 50
    column_r2 = latent_probe.held_out_r2(features, target, fit_rows)
    assert math.isnan(column_r2[0])
    assert math.isnan(latent_probe.term_r2(column_r2, latent_probe.held_out_sst(target, fit_rows), slice(0, 1)))


def test_a_terms_r2_weighs_its_columns_by_what_each_leaves_to_explain() -> None:
    column_r2, column_sst = torch.tensor([1.0, 0.0, 0.5]), torch.tensor([3.0, 1.0, 0.0], dtype=torch.float64)
    assert latent_probe.term_r2(column_r2, column_sst, slice(0, 3)) == pytest.approx(0.75)  # the constant one left out


def test_a_window_holds_the_proprioception_of_its_steps_oldest_first() -> None:
    proprio = torch.arange(5 * 2 * 3, dtype=torch.float32).reshape(5, 2, 3)  # (steps, envs, dims)
    rows = (torch.tensor([2, 4]), torch.tensor([1, 0]))
    windows = latent_probe.windows_at(proprio, rows, 3)
    torch.testing.assert_close(windows[0], proprio[0:3, 1].flatten())
    torch.testing.assert_close(windows[1], proprio[2:5, 0].flatten())


def test_the_probe_reads_every_privileged_term_from_both_latents(tmp_path) -> None:
    """The command as a user runs it: one JSON line on stdout (the env build's prints go to stderr) and the table."""
    env, _, checkpoint = _saved_fresh_runner(tmp_path, num_envs=1)
    privileged_terms = list(env.observation_manager.term_shapes["privileged"])
    command = [sys.executable, "-m", "tac_loco.eval.latent_probe", str(checkpoint), "--num-envs", "4", "--steps", "6",
               "--windows", "1", "3", "--markdown", str(tmp_path / "probe.md")]
    done = subprocess.run(command, capture_output=True, text=True, check=True, timeout=300)
    (line,) = done.stdout.splitlines()
    result = json.loads(line)
    assert list(result["terms"]) == privileged_terms
    assert result["latent_distance"] > 0  # two untrained encoders disagree
    sources = {"dims", "r2_teacher", "r2_student", "r2_window_1", "r2_window_3"}
    assert all(set(row) == sources for row in result["terms"].values())
    assert result["scored_rows"] == 2 * 4  # two envs scored at steps 2-5, the ones 2 steps into the episode
    assert sum(row["dims"] for row in result["terms"].values()) == env.observation_manager.group_dims["privileged"][0]
    assert len((tmp_path / "probe.md").read_text().splitlines()) == 2 + len(privileged_terms)


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--num-envs", "1"], "--num-envs must be >= 2"),
        (["--steps", "0"], "--steps must be >= 1"),
        (["--steps", "5", "--windows", "10"], "--windows must each lie in 1..--steps (5)"),
    ],
)
def test_bad_arguments_are_refused_naming_them(tmp_path, capsys, argv: list[str], message: str) -> None:
    with pytest.raises(SystemExit):
        latent_probe.main([str(tmp_path / "model_0.pt"), *argv])
    assert message in capsys.readouterr().err


def test_a_missing_checkpoint_is_refused_naming_it(tmp_path, capsys) -> None:
    missing = tmp_path / "model_9.pt"
    with pytest.raises(SystemExit):
        latent_probe.main([str(missing)])
    assert "model_9.pt" in capsys.readouterr().err
