"""The slim copy of a checkpoint: everything but the env state, loadable by the safe loader."""

import numpy as np
import torch

from tac_loco.rl.checkpoint import load_checkpoint
from tac_loco.rl.slim import main, slim_checkpoint


def test_slim_copy_drops_only_the_env_state(tmp_path):
    source, target = tmp_path / "model_7.pt", tmp_path / "runs" / "model_7.pt"
    weights = {"layer.weight": torch.arange(6.0).reshape(2, 3)}
    infos = {"config": {"task": {"id": "TacLoco-X-v0"}}, "learning_rate": 1e-3, "env_state": {"q": np.zeros(10**6)}}
    torch.save({"actor_state_dict": weights, "iter": 7, "infos": infos}, source)
    assert slim_checkpoint(source, target)
    slim = load_checkpoint(target)
    assert "env_state" not in slim["infos"] and slim["iter"] == 7 and slim["infos"]["learning_rate"] == 1e-3
    assert torch.equal(slim["actor_state_dict"]["layer.weight"], weights["layer.weight"])
    assert target.stat().st_size < source.stat().st_size / 100
    assert not slim_checkpoint(target, tmp_path / "again.pt")


def test_cli_says_what_it_dropped(tmp_path, capsys):
    source = tmp_path / "model_0.pt"
    torch.save({"actor_state_dict": {}, "iter": 0, "infos": {"env_state": {"q": np.ones(3)}}}, source)
    main([str(source), str(tmp_path / "slim.pt")])
    assert "env state dropped" in capsys.readouterr().out
