"""Evaluation: episodes are chosen before they run, the summary holds every paper figure's data, runs are
deterministic, the comparison table is written, and bad keys fail in seconds naming the key."""

import gzip
import itertools
import json
import subprocess
import sys
import time
from pathlib import Path

import pytest
import torch
from hydra import compose, initialize_config_dir

from tac_loco.env_tree import register_env_group
from tac_loco.eval import compare
from tac_loco.eval.evaluation import evaluate
from tac_loco.eval.metrics import DISTRIBUTION_KEYS, distribution, retention_curve
from tac_loco.eval.plots import PLOT_FILES
from tac_loco.eval.rollout import TRACKING_KEYS, PullProbe, TrackingProbe, round_sizes, run_episodes
from tac_loco.launch import make_task_env
from tac_loco.policies import PolicyError
from tac_loco.run_checks import RunConfigError

ROOT = Path(__file__).resolve().parents[1]
register_env_group(ROOT / "tasks" / "task")  # as evaluate.py does: the config's env tree takes env.<key> overrides
EPISODES, NUM_ENVS = 5, 3
"""Not a multiple: the last round counts only 2 of the 3 envs."""


def config(*overrides: str):
    with initialize_config_dir(config_dir=str(ROOT / "tasks"), version_base=None):
        return compose(config_name="config", overrides=["task=tac_loco", "sim.device=cpu", *overrides])


def short_episodes(cfg) -> None:
    """Trajectories of 0.1-0.2 s and a 0.4 s cap, so an episode is 5-20 control steps."""
    cfg.commands["ee_position"].params["duration_range"] = (0.1, 0.2)
    cfg.episode_length_s = 0.4


class ScriptedEnv:
    """Episodes of known length: even envs end every step, odd envs every 4 steps; every episode has an id."""

    def __init__(self, num_envs: int) -> None:
        self.num_envs, self.device, self.max_episode_length = num_envs, "cpu", 10
        self._next_id = 0
        self.episode_id = torch.zeros(num_envs, dtype=torch.long)
        self._elapsed = torch.zeros(num_envs, dtype=torch.long)
        self._length = torch.where(torch.arange(num_envs) % 2 == 0, 1, 4)
        self.started_at_reset: list[torch.Tensor] = []

    def _new_episodes(self, mask: torch.Tensor) -> None:
        count = int(mask.sum())
        self.episode_id[mask] = torch.arange(self._next_id, self._next_id + count)
        self._next_id += count
        self._elapsed[mask] = 0

    def reset(self):
        self._new_episodes(torch.ones(self.num_envs, dtype=torch.bool))
        self.started_at_reset.append(self.episode_id.clone())
        return None, {}

    def step(self, action):
        self._elapsed += 1
        dones = self._elapsed >= self._length
        self.ended_id = self.episode_id.clone()
        self._new_episodes(dones)
        return None, torch.zeros(self.num_envs), dones, {}


class EndedEpisodes:
    """Records the id of every counted episode when it ends."""

    def __init__(self, env: ScriptedEnv) -> None:
        self.env, self.rounds = env, []

    def start_round(self, round_index, counted):
        self.rounds.append([])

    def after_step(self, pending, dones):
        self.rounds[-1] += self.env.ended_id[pending & dones].tolist()

    def end_round(self, size):
        pass


def test_round_sizes_give_exactly_the_requested_episodes():
    assert round_sizes(5, 3) == [3, 2] and round_sizes(6, 3) == [3, 3] and round_sizes(2, 4) == [2]
    with pytest.raises(ValueError, match="episodes=0"):
        round_sizes(0, 3)


def test_only_the_first_episode_of_each_chosen_env_counts():
    env = ScriptedEnv(num_envs=3)
    probe = EndedEpisodes(env)
    run_episodes(env, lambda obs: None, episodes=5, probes=[probe], report=lambda line: None)
    assert [len(ids) for ids in probe.rounds] == [3, 2]
    for ids, started in zip(probe.rounds, env.started_at_reset, strict=True):
        # the short episodes of envs 0 and 2 end first and repeat; still only each env's first episode counts
        assert sorted(ids) == started[: len(ids)].tolist()


class LoggedTrackingErrors:
    """The command terms' own episode means (``extras["log"]``) of the step each counted episode ends in."""

    KEYS = (
        "Metrics/base_velocity/error_lin_vel_x",
        "Metrics/base_velocity/error_ang_vel_z",
        "Metrics/ee_position/error_ee_position",
    )

    def __init__(self, env) -> None:
        self.env, self.values = env, []

    def start_round(self, round_index, counted):
        pass

    def after_step(self, pending, dones):
        if bool((pending & dones).any()):
            self.values.append([float(self.env.extras["log"][key]) for key in self.KEYS])

    def end_round(self, size):
        pass


def test_tracking_errors_match_the_command_terms_episode_means():
    env = make_task_env("TacLoco-Go2-WX250s-Tactile-v0", 1, "cpu", seed=0, cfg_transform=short_episodes)
    tracking, logged = TrackingProbe(env), LoggedTrackingErrors(env)

    def policy(obs):
        return torch.rand(1, env.num_actions) * 2.0 - 1.0

    run_episodes(env, policy, episodes=2, probes=[tracking, logged], report=lambda line: None)
    ours = tracking.collect()
    measured = torch.stack([ours[key] for key in TRACKING_KEYS], dim=1)
    assert measured.shape == (2, 3) and bool((measured > 0).all())
    torch.testing.assert_close(measured, torch.tensor(logged.values))


def test_pull_probe_records_each_episodes_peak_pull_and_its_snap():
    env = make_task_env("TacLoco-Go2-WX250s-Tactile-v0", 2, "cpu", seed=0)
    pull = env.event_manager.get_term("object_pull")
    pull.stiffness[:] = torch.tensor([0.0, 18.0])
    pull.damping[:] = 0.0
    pull.threshold[:] = torch.tensor([100.0, 0.5])  # the arm's move to its default pose stretches env 1's spring
    probe, pending = PullProbe(env, pull), torch.ones(2, dtype=torch.bool)
    for round_index in range(2):  # in the second round env 1's pull has snapped: no force in either env
        probe.start_round(round_index, pending)
        for _ in range(30):
            _, _, dones, _ = env.step(torch.zeros(2, env.num_actions))
            probe.after_step(pending, dones)
        probe.end_round(2)
    result = probe.collect()
    assert result["peak_pull_force_n"][0] == 0.0 and result["pull_released"][0] == 0.0
    assert result["peak_pull_force_n"][1] > 0.0 and result["pull_released"][1] == 1.0  # kept past the next round
    assert result["peak_pull_force_n"][2:].tolist() == [0.0, 0.0]


def test_retention_curve_ends_at_the_held_rate():
    curve = retention_curve(torch.tensor([0.25, 0.5, 1.0, 1.0]), torch.tensor([0.0, 0.0, 1.0, 0.0]), bins=4)
    assert curve["progress"] == [0.0, 0.25, 0.5, 0.75, 1.0]
    # lost at 0.25: still holding at 0.25; the failure at progress 1.0 (lost on the last step) is not holding at 1
    assert curve["fraction_holding"] == [1.0, 1.0, 0.75, 0.5, 0.25]


def test_distribution_counts_every_finite_value():
    stats = distribution(torch.tensor([1.0, 2.0, 3.0, float("nan")]), bins=2)
    assert stats["count"] == 3 and stats["nonfinite"] == 1 and stats["mean"] == pytest.approx(2.0)
    assert stats["histogram"]["counts"] == [1, 2] and stats["quantiles"]["p50"] == pytest.approx(2.0)


@pytest.fixture(scope="module")
def evaluation(tmp_path_factory):
    """The same seeded evaluation (sphere, extra pushes, random policy, the solver cap of 10) run twice into two
    folders."""
    runs = []
    for name in ("first", "second"):
        folder = tmp_path_factory.mktemp(name)
        cfg = config(
            f"env.num_envs={NUM_ENVS}",
            f"eval.episodes={EPISODES}",
            "eval.policy=random",
            "eval.object=sphere",
            "eval.disturbance_n=5.6",
            "env.scene.physics.iterations=10",
            f"eval.out={folder / 'summary.json'}",
            f"eval.plots_dir={folder}",
        )
        runs.append((evaluate(cfg, cfg_transform=short_episodes), folder))
    return runs


def test_summary_holds_every_figure_with_exact_counts(evaluation):
    summary, folder = evaluation[0]
    assert summary["episodes"] == EPISODES and summary["num_envs"] == NUM_ENVS
    assert summary["scenario"] == {"object": "sphere", "disturbance_n": 5.6, "gripper_offset": None}
    assert summary["env_changes"] == {"env.scene.physics.iterations": 10}  # the env tree's override, not the 7
    assert all(len(values) == EPISODES for values in summary["per_episode"].values())
    for key in DISTRIBUTION_KEYS:
        stats = summary["distributions"][key]
        assert sum(stats["histogram"]["counts"]) == stats["count"] == EPISODES, key
        assert stats["mean"] == pytest.approx(sum(summary["per_episode"][key]) / EPISODES)
    assert summary["mean_grasp_force_n"] == summary["distributions"]["grasp_force_n"]["mean"]
    holding = summary["retention"]["fraction_holding"]
    assert holding[0] == 1.0 and all(b <= a for a, b in itertools.pairwise(holding))
    assert holding[-1] == pytest.approx(summary["held_rate"])
    per_episode = summary["per_episode"]
    assert all(s <= h for s, h in zip(per_episode["success"], per_episode["held"], strict=True))
    assert summary["pull_released_rate"] == pytest.approx(sum(per_episode["pull_released"]) / EPISODES)
    assert any(summary["terminations"][name] > 0 for name in ("trajectory_complete", "time_out", "object_lost"))
    for name, share in summary["terminations"].items():  # each episode's ending, by index
        episodes = summary["episodes_ended_by"][name]
        assert len(episodes) == round(share * EPISODES) and all(0 <= index < EPISODES for index in episodes), name
    assert {index for episodes in summary["episodes_ended_by"].values() for index in episodes} == set(range(EPISODES))
    assert [trace["env"] for trace in summary["traces"]] == [0, 1]
    for trace in summary["traces"]:
        assert len(trace["time_s"]) > 0
        assert {
            len(trace[key])
            for key in (
                "pull_force_n",
                "disturbance_force_n",
                "relative_speed_mps",
                "grasp_force_n",
                "gripper_width_mm",
            )
        } == {len(trace["time_s"])}
    for name in PLOT_FILES.values():
        assert (folder / name).stat().st_size > 1000, name
    assert json.loads((folder / "summary.json").read_text())["episodes"] == EPISODES


def test_the_same_seed_gives_the_same_json(evaluation):
    (_, first), (_, second) = evaluation
    assert (first / "summary.json").read_text() == (second / "summary.json").read_text()


def test_comparison_table_and_retention_plot(evaluation, tmp_path, capsys):
    summary = evaluation[0][0]
    nominal = {**summary, "task": "tac_loco", "scenario": {"object": None, "disturbance_n": None}}
    proprio = {**nominal, "task": "tac_loco_proprio", "held_rate": 0.5}
    paths = []
    for name, content in (("full.json", nominal), ("proprio.json.gz", proprio), ("sphere.json", summary)):
        paths.append(tmp_path / name)
        data = json.dumps(content).encode()
        paths[-1].write_bytes(gzip.compress(data) if name.endswith(".gz") else data)
    table_path, plot_path = tmp_path / "table.md", tmp_path / "retention.png"
    assert compare.main([*map(str, paths), "--markdown", str(table_path), "--plot", str(plot_path)]) == 0
    rows = table_path.read_text().splitlines()
    assert rows[0].startswith("| variant | episodes | success, ours | success, paper |") and len(rows) == 5
    cells = [row.split(" | ") for row in rows]
    held_paper = cells[0].index("held to the end, paper")
    assert cells[2][held_paper] == "99.9 %" and "| 13.11 |" in rows[2] and "| 24.65 |" in rows[2]
    assert cells[2][cells[0].index("success, paper")] == "-"
    assert "| 50.0 % | 46.4 % |" in rows[3]
    assert "tac_loco (object sphere, pushes <= 5.6 N)" in rows[4] and "99.9" not in rows[4]
    assert plot_path.stat().st_size > 1000 and capsys.readouterr().out == table_path.read_text()


def test_comparison_labels_tell_apart_two_policies_of_one_task_by_their_run():
    from tac_loco.eval.plots import distinct_labels

    def summary(policy: str, task: str = "tac_loco") -> dict:
        return {"task": task, "scenario": {}, "policy": policy}

    summaries = [
        summary("/s/logs/tac_loco/continued_s0/exported/policy.pt"), summary("runs/short_s0/exported/policy.pt"),
        summary("policies/tac_loco/policy.pt", "tac_loco_proprio"), summary("a/policy.pt"), summary("b/policy.pt"),
        summary("policies/x/policy.pt", "go2_flat"), summary("policies/x/policy.pt", "go2_flat"),
    ]
    assert distinct_labels(summaries[:3]) == ["tac_loco, continued_s0", "tac_loco, short_s0", "tac_loco_proprio"]
    assert distinct_labels(summaries[3:5]) == ["tac_loco, a", "tac_loco, b"]
    assert distinct_labels(summaries[5:]) == ["go2_flat, x, policies/x/policy.pt"] * 2


@pytest.mark.parametrize(("rate", "text"), [(0.999875, "99.99 %"), (1.0, "100.0 %"), (0.972, "97.2 %"),
                                            (0.0001, "0.01 %"), (0.0, "0.0 %")])
def test_comparison_rates_never_round_to_all_or_none_when_they_are_not(rate: float, text: str):
    assert compare.percent(rate) == text


def test_comparison_names_a_file_that_is_not_a_summary(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text('{"task": "tac_loco"}')
    with pytest.raises(ValueError, match=r"bad\.json.*lacks the evaluation keys"):
        compare.main([str(bad)])
    cut = tmp_path / "cut.json.gz"
    cut.write_bytes(gzip.compress(b'{"task": "tac_loco"}')[:12])
    with pytest.raises(ValueError, match=r"cut\.json\.gz.*not a complete gzip file"):
        compare.main([str(cut)])


@pytest.mark.parametrize(
    ("override", "error", "message"),
    [
        ("eval.policy=/no/such/model.pt", PolicyError, r"eval\.policy='/no/such/model\.pt' is neither"),
        ("eval.policy=null", PolicyError, r"eval\.policy is not set"),
        ("eval.out=/no/such/folder/summary.json", RunConfigError, r"eval\.out=.*does not exist"),
        ("eval.plot=/no/such/folder/retention.png", RunConfigError, r"eval\.plot=.*does not exist"),
        ("eval.plots_dir=/no/such/folder", RunConfigError, r"eval\.plots_dir=.*not an existing folder"),
        ("eval.episodes=0", RunConfigError, r"eval\.episodes=0 must be >= 1"),
        ("eval.traces=0", RunConfigError, r"eval\.traces=0 must be >= 1"),
        ("eval.object=banana", RunConfigError, r"eval\.object='banana'.*allowed"),
        ("eval.disturbance_n=-1", RunConfigError, r"eval\.disturbance_n=-1"),
        ("eval.gripper_offset=3", RunConfigError, r"eval\.gripper_offset=3 must be a number in \[-2, 2\]"),
        ("eval.gripper_offset=true", RunConfigError, r"eval\.gripper_offset=True must be a number"),
        ("eval.latent=teacher", RunConfigError, r"eval\.latent='teacher' is not one of \['history', 'privileged'\]"),
        ("eval.latent=privileged", RunConfigError, r"eval\.latent=privileged needs a training checkpoint as eval"),
    ],
)
def test_bad_keys_fail_in_seconds_naming_the_key(override, error, message):
    start = time.monotonic()
    with pytest.raises(error, match=message):
        evaluate(config("env.num_envs=2", "eval.episodes=4", override))
    assert time.monotonic() - start < 5.0, "the check must come before the env build"


def one_second_trajectories(cfg) -> None:
    """A 1 s trajectory in a 1.5 s episode: long enough for a dropped object to fall out of reach."""
    cfg.commands["ee_position"].params["duration_range"] = (1.0, 1.0)
    cfg.episode_length_s = 1.5


def test_a_gripper_offset_that_opens_the_gripper_drops_the_object():
    base = ("env.num_envs=2", "eval.episodes=2", "eval.traces=1")
    held = evaluate(config(*base), cfg_transform=one_second_trajectories)
    opened = evaluate(config(*base, "eval.gripper_offset=2"), cfg_transform=one_second_trajectories)
    assert held["held_rate"] == 1.0 and opened["held_rate"] == 0.0
    assert opened["scenario"]["gripper_offset"] == 2.0 and held["scenario"]["gripper_offset"] is None
    assert opened["mean_grasp_force_n"] < held["mean_grasp_force_n"]
    assert opened["mean_slip_fraction"] > held["mean_slip_fraction"]


def test_evaluate_script_reports_the_policy_key():
    result = subprocess.run(
        [sys.executable, "evaluate.py", "eval.policy=/no/such/model.pt", "sim.device=cpu"],
        capture_output=True,
        text=True,
        cwd=ROOT,
        check=False,
    )
    assert result.returncode != 0 and "eval.policy='/no/such/model.pt'" in result.stderr


def test_existing_outputs_survive_a_policy_that_fails_to_load(tmp_path):
    summary = tmp_path / "summary.json"
    summary.write_text("an earlier summary")
    broken = tmp_path / "broken.pt"
    broken.write_bytes(b"not a checkpoint")
    with pytest.raises(PolicyError, match=r"eval\.policy=.*broken\.pt.*could not be loaded"):
        evaluate(config("env.num_envs=1", "eval.episodes=1", f"eval.policy={broken}", f"eval.out={summary}"))
    assert summary.read_text() == "an earlier summary"
    assert sorted(path.name for path in tmp_path.iterdir()) == ["broken.pt", "summary.json"]


def test_a_task_without_the_grasp_monitor_is_rejected():
    with initialize_config_dir(config_dir=str(ROOT / "tasks"), version_base=None):
        cfg = compose(config_name="config", overrides=["task=stand", "sim.device=cpu", "env.num_envs=1"])
    with pytest.raises(ValueError, match="task 'TacLoco-Go2-WX250s-Stand-v0' cannot be evaluated: it has no command"):
        evaluate(cfg)
