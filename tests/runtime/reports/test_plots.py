"""Every figure draws from a complete log, and one without its channels is skipped, not fatal."""

import numpy as np

from runtime.reports.plots import FIGURES, write_plots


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
    assert "pixel/left/" in skipped["image.png"]
    assert len(written) == len(FIGURES) - 2
