"""Every figure draws from a complete log, and one without its channels is skipped, not fatal."""

import numpy as np
import pytest

from runtime.reports.plots import (
    FIGURES,
    ImageView,
    centring_views,
    image_view,
    plot_image,
    write_plots,
)


def synthetic_log(n=400):
    t = np.arange(n) * 0.005
    active = np.zeros((n, 3), bool)
    active[:, 0] = True
    active[200:, 2] = True
    return {
        "t": t,
        "task_names": np.array(["e_walk", "e_G", "e_3D"]),
        "active": active,
        "pixel/left/ball": np.c_[160 + 5 * np.sin(t), 120 + np.cos(t)],
        "pixel_estimate/left/ball": np.c_[160 + 5 * np.sin(t), 120 + np.cos(t)],
        "object/ball/in/right_gripper": np.c_[0.01 * t, -0.01 * t, 0.5 - t / 4],
        "qdot": np.random.default_rng(0).normal(size=(n, 4)),
        "controlled_joints": np.array(
            ["leg_left_1_joint", "torso_1_joint", "head_1_joint", "arm_right_1_joint"]
        ),
        "com": np.c_[t * 0.1, 0 * t, 0 * t + 0.87],
        "zmp_ref": np.c_[t * 0.1, 0.05 * np.sign(np.sin(4 * t)), 0 * t],
        "zmp": np.c_[t * 0.1, 0.05 * np.sin(4 * t), 0 * t],
    }


def test_all_figures_are_written(tmp_path):
    events = [{"t": 1.0, "action": "push", "task": "e_3D"}, {"t": 1.5, "action": "close"}]
    written, skipped = write_plots(synthetic_log(), events, tmp_path)
    assert skipped == {}
    assert sorted(p.name for p in written) == sorted(FIGURES)
    assert all(p.stat().st_size > 5000 for p in written)


def test_missing_channels_skip_with_a_reason(tmp_path):
    log = synthetic_log()
    del log["zmp"]
    del log["pixel/left/ball"]
    written, skipped = write_plots(log, [], tmp_path)
    assert "zmp_com.png" in skipped and "zmp" in skipped["zmp_com.png"]
    assert "the log has no pixel/* channel" in skipped["image.png"]
    assert len(written) == len(FIGURES) - 2


def test_without_a_plan_the_image_figure_takes_the_first_cameras_object():
    """A robot with no camera called left (G1's rgb): its first pixel channel is drawn."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    log = synthetic_log()
    log["pixel/rgb/ball"] = log.pop("pixel/left/ball")
    log["pixel_estimate/rgb/ball"] = log.pop("pixel_estimate/left/ball")
    fig = plt.figure()
    plot_image(log, [], fig, None)
    assert fig.axes[0].get_title() == "ball in the rgb image (paper Fig. 3)"
    plt.close(fig)


def test_the_joint_velocity_figure_draws_the_profiles_groups():
    """The groups the log says (the profile's ``figures.joint_velocities``), whatever the joints'
    names; a log from before the profile said keeps Talos's chest, head and right arm."""
    from runtime.reports.plots import figure_joints

    log = synthetic_log()
    assert figure_joints(log) == (
        [(1, "torso_1_joint"), (2, "head_1_joint"), (3, "arm_right_1_joint")],
        "Joint velocities: chest, head, right arm (paper Fig. 5)",
    )
    log["controlled_joints"] = np.array(["hip", "waist_yaw", "wrist", "elbow"])
    log["figure/joint_velocities"] = np.array(["waist", "arm"])
    log["group/waist"], log["group/arm"] = np.array([1]), np.array([3, 2])
    assert figure_joints(log) == (
        [(1, "waist_yaw"), (3, "elbow"), (2, "wrist")],
        "Joint velocities: waist, arm (paper Fig. 5)",
    )
    log["figure/joint_velocities"] = np.array(["legs"])  # a group the log does not have
    with pytest.raises(ValueError, match="no legs joints among the controlled joints"):
        figure_joints(log)


def _two_views_log(n=400):
    """The ball in the left image (the first channel), the cube in the right one; e_G
    (centring the cube) longer in the stack than e_L (centring the ball)."""
    log = synthetic_log(n)
    t = log["t"]
    log["task_names"] = np.array(["e_walk", "e_L", "e_G"])
    log["active"][:, 1] = t < 0.5
    log["active"][:, 2] = t >= 0.5
    log["pixel/right/cube"] = np.c_[40 + t, 200 - t]
    log["pixel_estimate/right/cube"] = np.c_[41 + t, 201 - t]
    return log


def _drawn(log, views):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig = plt.figure()
    try:
        plot_image(log, [], fig, views)
        top = fig.axes[0]
        return top.get_title(), [line.get_ydata() for line in top.get_lines()]
    finally:
        plt.close(fig)


def test_the_image_figure_follows_the_centring_task_longest_in_the_stack():
    log = _two_views_log()
    views = [ImageView("e_L", "left", "ball"), ImageView("e_G", "right", "cube")]
    assert image_view(log, views) == views[1]
    title, lines = _drawn(log, views)
    assert title == "cube in the right image (e_G) (paper Fig. 3)"
    assert np.array_equal(lines[0], log["pixel_estimate/right/cube"][:, 0])  # u, filtered
    assert np.array_equal(lines[1], log["pixel/right/cube"][:, 0])  # u, measured


def test_the_plan_gives_the_views_and_a_mission_without_centring_skips_the_figure(tmp_path):
    from runtime.engine import TaskPlan

    tasks = {
        "e_walk": TaskPlan("e_walk", "walk", {"plan": "p"}, 10.0),
        "e_G": TaskPlan("e_G", "center", {"object": "cube", "camera": "right"}, 4.0),
    }
    assert centring_views(tasks) == [ImageView("e_G", "right", "cube")]
    _, skipped = write_plots(_two_views_log(), [], tmp_path, views=[])
    assert skipped == {"image.png": "the mission has no centring task"}
