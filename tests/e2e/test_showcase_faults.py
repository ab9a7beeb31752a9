"""The showcase survives camera faults (issue 7): 20 % of the frames dropped, 2 px of pixel
noise, or the ball occluded for 0.5 s while walking — and the pelvis IMU's datasheet noise
(issue 16: the base estimator lives with it) — dynamic physics, camera perception."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import sotlang
from runtime.engine import RunOptions

SHOWCASE = Path(__file__).resolve().parents[2] / "missions" / "grasp_while_walking.sot"


@pytest.mark.slow
@pytest.mark.parametrize(
    "fault",
    ["drop_frames=0.2", "pixel_noise=2", "occlusion=3 s..3.5 s", "imu_noise=1"],
    ids=["drop-20pc", "noise-2px", "occlusion-0.5s", "imu-datasheet"],
)
def test_the_showcase_still_succeeds(fault, tmp_path):
    name, value = fault.split("=")
    summary = sotlang.run(SHOWCASE, out=tmp_path, video=False, progress=False, faults={name: value})
    assert summary["outcome"] == "success", summary["reason"]
    assert summary["fell"] is False and summary["held"] == ["ball"]
    assert summary["faults"] is not None
    stats = summary["perception_stats"]
    if name == "drop_frames":
        assert 0.12 < stats["dropped"] / stats["frames"] < 0.28
    if name == "imu_noise":  # the datasheet's 0.2 deg RMS of tilt, seen by the estimate
        estimation = summary["estimation"]
        assert 0.02 < estimation["tilt_error_deg"]["max"] < 1.0
        assert estimation["base_position_error_m"]["max"] < 0.02
    if name == "occlusion":
        log = np.load(tmp_path / "log.npz")
        t = log["t"]
        late = RunOptions.vision_latency  # pixels are logged when they reach the filter
        window = (t >= 3.0 + late) & (t < 3.5 + late)
        assert not np.isfinite(log["pixel/left/ball"][window, 0]).any()
        err = np.linalg.norm(log["object/ball/estimate"] - log["object/ball/world"], axis=1)
        assert err[window].max() < 0.05  # the filter bridges the gap
