"""The tick log grows without losing rows and saves channels with slashes in their names."""

import numpy as np
import pytest

from runtime.io import TickLog


def test_rows_survive_growth_and_save(tmp_path):
    log = TickLog(tmp_path / "log.npz")
    log.set_static("task_names", ["e_walk", "e_3D"])
    for k in range(3000):
        log.append(
            {"t": k * 0.005, "q": np.full(3, k), "error/e_3D": [k, np.nan], "active": [1, 0]}
        )
    log.save()
    data = np.load(tmp_path / "log.npz")
    assert data["t"].shape == (3000,)
    assert data["q"][2999].tolist() == [2999, 2999, 2999]
    assert data["error/e_3D"].shape == (3000, 2)
    assert np.isnan(data["error/e_3D"][:, 1]).all()
    assert data["active"].dtype == np.int64
    assert data["task_names"].tolist() == ["e_walk", "e_3D"]


def test_changing_channels_is_an_error(tmp_path):
    log = TickLog(tmp_path / "log.npz")
    log.append({"t": 0.0})
    with pytest.raises(ValueError, match="changes its channels: q"):
        log.append({"t": 0.0, "q": 1.0})


def test_checkpoint_saves_only_after_its_period(tmp_path):
    log = TickLog(tmp_path / "log.npz", checkpoint_s=3600.0)
    log.append({"t": 0.0})
    assert not log.checkpoint()
    assert not (tmp_path / "log.npz").exists()
    log.checkpoint_s = 0.0
    assert log.checkpoint()
    assert np.load(tmp_path / "log.npz")["t"].tolist() == [0.0]
