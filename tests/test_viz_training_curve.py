"""The training-curve plot merges a resumed run's event files and names a missing scalar."""

import time

import pytest
from PIL import Image
from torch.utils.tensorboard import SummaryWriter

from tac_loco.viz.training_curve import (
    FORCE_TAG,
    HELD_TAG,
    PERF_TAGS,
    REWARD_TAG,
    SUCCESS_TAG,
    TERMINATION_PANELS,
    TRACKING_PREFIX,
    main,
    plot_training_curve,
    plot_training_curves,
    read_scalars,
    training_progress,
)


def write_segment(run_dir, iterations, success, tags=(SUCCESS_TAG, REWARD_TAG)):
    writer = SummaryWriter(log_dir=str(run_dir))
    for it in iterations:
        for tag in tags:
            writer.add_scalar(tag, success if tag == SUCCESS_TAG else 2.0 * it, it)
    writer.close()
    time.sleep(1.1)  # event files are named by the second they were created in


def test_resumed_segments_merge_with_the_later_file_winning(tmp_path):
    write_segment(tmp_path, range(5), success=0.2)
    write_segment(tmp_path, range(4, 8), success=0.6)  # resumed from iteration 4's checkpoint
    series, starts = read_scalars(tmp_path, (SUCCESS_TAG, REWARD_TAG))
    assert sorted(series[SUCCESS_TAG]) == list(range(8)) and starts == [4]
    assert series[SUCCESS_TAG][3] == pytest.approx(0.2) and series[SUCCESS_TAG][4] == pytest.approx(0.6)
    out = plot_training_curve(tmp_path, tmp_path / "curve.png")
    assert Image.open(out).size[0] > 400


def test_missing_event_files_are_reported(tmp_path):
    with pytest.raises(FileNotFoundError, match="no tensorboard event files"):
        read_scalars(tmp_path, (SUCCESS_TAG,))


def test_a_resumed_segment_without_finished_episodes_adds_nothing(tmp_path):
    write_segment(tmp_path, range(3), success=0.3)
    write_segment(tmp_path, range(3, 5), success=0.0, tags=("Loss/learning_rate",))  # no episode ended in it
    write_segment(tmp_path, range(5, 7), success=0.5)
    series, starts = read_scalars(tmp_path, (SUCCESS_TAG, REWARD_TAG))
    assert sorted(series[SUCCESS_TAG]) == [0, 1, 2, 5, 6] and starts == [5]
    assert Image.open(plot_training_curve(tmp_path, tmp_path / "curve.png")).size[0] > 400


def test_a_short_run_that_logged_no_episode_still_plots(tmp_path):
    write_segment(tmp_path, range(2), success=0.0, tags=("Loss/learning_rate",))
    series, _ = read_scalars(tmp_path, (SUCCESS_TAG, HELD_TAG, REWARD_TAG))
    assert series == {SUCCESS_TAG: {}, HELD_TAG: {}, REWARD_TAG: {}}
    plot_training_curve(tmp_path, tmp_path / "curve.png")
    assert Image.open(tmp_path / "curve.png").size[0] > 400


def test_the_held_rate_is_drawn_beside_success_where_the_run_logs_it(tmp_path):
    plain, with_held = tmp_path / "plain", tmp_path / "with_held"
    write_segment(plain, range(4), success=0.25)
    write_segment(with_held, range(4), success=0.25, tags=(SUCCESS_TAG, HELD_TAG, REWARD_TAG))
    series, _ = read_scalars(with_held, (SUCCESS_TAG, HELD_TAG))
    assert sorted(series[HELD_TAG]) == [0, 1, 2, 3]
    images = [Image.open(plot_training_curve(run, tmp_path / f"{run.name}.png", "run")) for run in (plain, with_held)]
    assert images[0].size == images[1].size and images[0].tobytes() != images[1].tobytes()


def test_a_velocity_task_without_success_draws_its_tracking_errors(tmp_path):
    reward_only, velocity = tmp_path / "reward_only", tmp_path / "velocity"
    tracking_tags = (f"{TRACKING_PREFIX}lin_vel_x", f"{TRACKING_PREFIX}ang_vel_z")
    write_segment(reward_only, range(4), success=0.0, tags=(REWARD_TAG,))
    write_segment(velocity, range(4), success=0.0, tags=(*tracking_tags, REWARD_TAG))
    series, _ = read_scalars(velocity, (REWARD_TAG,), (TRACKING_PREFIX,))
    assert sorted(series) == sorted((REWARD_TAG, *tracking_tags)) and sorted(series[tracking_tags[0]]) == [0, 1, 2, 3]
    assert read_scalars(velocity, (REWARD_TAG,))[0].keys() == {REWARD_TAG}  # no prefix, no extra tags
    plain, drawn = (
        Image.open(plot_training_curve(run, tmp_path / f"{run.name}.png", "run")) for run in (reward_only, velocity)
    )
    assert plain.size == drawn.size and plain.tobytes() != drawn.tobytes()


def test_a_run_that_logs_its_grasp_force_gets_a_force_panel(tmp_path):
    plain, with_force = tmp_path / "plain", tmp_path / "with_force"
    write_segment(plain, range(4), success=0.25)
    write_segment(with_force, range(4), success=0.25, tags=(SUCCESS_TAG, FORCE_TAG, REWARD_TAG))
    assert sorted(read_scalars(with_force, (FORCE_TAG,))[0][FORCE_TAG]) == [0, 1, 2, 3]
    images = [Image.open(plot_training_curve(run, tmp_path / f"{run.name}.png", "run")) for run in (plain, with_force)]
    assert images[1].size[1] > images[0].size[1], "the force panel makes the figure taller"


def test_several_runs_share_one_figure_one_line_each(tmp_path):
    tactile, proprio = tmp_path / "tac_loco" / "short_s0", tmp_path / "tac_loco_proprio" / "short_s0"
    write_segment(tactile, range(5), success=0.8, tags=(SUCCESS_TAG, HELD_TAG, FORCE_TAG, REWARD_TAG))
    write_segment(proprio, range(3), success=0.1)  # no held or force scalars: no line in those panels
    one = Image.open(plot_training_curves([tactile], tmp_path / "one.png"))
    both = Image.open(plot_training_curves([tactile, proprio], tmp_path / "both.png"))
    assert one.size == both.size and one.tobytes() != both.tobytes()
    main([str(tactile), str(proprio), "--out", str(tmp_path / "cli.png")])
    assert Image.open(tmp_path / "cli.png").size == both.size


def test_runs_of_the_same_name_are_refused(tmp_path):
    first, second = tmp_path / "a" / "tac_loco" / "s0", tmp_path / "b" / "tac_loco" / "s0"
    write_segment(first, range(2), success=0.5)
    write_segment(second, range(2), success=0.5)
    with pytest.raises(ValueError, match="must differ in <task>/<run>"):
        plot_training_curves([first, second], tmp_path / "x.png")


def test_terminations_draw_how_the_episodes_of_each_run_ended(tmp_path):
    full, ablation = tmp_path / "tac_loco" / "short_s0", tmp_path / "tac_loco_no_slip_retention" / "short_s0"
    tags = tuple(tag for tag, _, _ in TERMINATION_PANELS.panels)
    write_segment(full, range(5), success=0.8, tags=tags)
    write_segment(ablation, range(3), success=0.8, tags=tags)
    lone = Image.open(plot_training_curves([full], tmp_path / "lone.png", panels=TERMINATION_PANELS))
    main([str(full), str(ablation), "--terminations", "--out", str(tmp_path / "both.png")])
    both = Image.open(tmp_path / "both.png")
    assert lone.size == both.size and lone.tobytes() != both.tobytes()  # a second line in each panel
    curves = Image.open(plot_training_curves([full], tmp_path / "curves.png"))
    assert curves.size[1] > both.size[1]  # four panels against three
    silent = tmp_path / "go2_flat" / "short_s0"
    write_segment(silent, range(3), success=0.8)  # no termination share logged: each panel says so
    main([str(silent), "--terminations", "--out", str(tmp_path / "none.png")])
    assert Image.open(tmp_path / "none.png").tobytes() != lone.tobytes()



def test_training_progress_sums_each_iterations_steps_and_time():
    fps, collect, learn = PERF_TAGS
    series = {fps: {0: 1000.0, 1: 2000.0, 2: 500.0}, collect: {0: 0.5, 1: 0.4, 2: 1.0}, learn: {0: 0.5, 1: 0.1, 2: 1.0}}
    assert training_progress(series) == {0: (1000.0, 1.0), 1: (2000.0, 1.5), 2: (3000.0, 3.5)}
    del series[learn][1]  # an iteration a tag lacks is left out, the sums go on
    assert training_progress(series) == {0: (1000.0, 1.0), 2: (2000.0, 3.0)}


def test_scaling_draws_success_against_steps_and_time_for_each_run(tmp_path, capsys):
    runs = [tmp_path / "tac_loco" / "scale_k1", tmp_path / "tac_loco" / "scale_k2"]
    for rate, run in zip((1000.0, 1900.0), runs, strict=True):
        writer = SummaryWriter(log_dir=str(run))
        for it in range(5):
            for tag, value in zip((SUCCESS_TAG, *PERF_TAGS), (0.2 * it, rate, 0.8, 0.2), strict=True):
                writer.add_scalar(tag, value, it)
        writer.close()
    out = tmp_path / "scaling.png"
    main([str(run) for run in runs] + ["--scaling", "--out", str(out)])
    assert capsys.readouterr().out.strip() == str(out) and Image.open(out).size[0] > 400
    with pytest.raises(SystemExit):  # one figure kind at a time
        main([str(runs[0]), "--scaling", "--terminations", "--out", str(out)])
