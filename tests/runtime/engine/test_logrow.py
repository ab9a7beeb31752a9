"""The log row: written in place into a recorder's log, or a dict for any other listener; the two
give the same channels and values, the derived ones equal to the per-tick computation."""

from __future__ import annotations

import dataclasses

import numpy as np
import pinocchio as pin
import pytest
from engine_plans import look_plan

from runtime.engine import MotionPlan, RunOptions, TaskPlan
from runtime.engine.engine import Engine
from runtime.engine.logrow import NAN2
from runtime.engine.recorder import Recorder
from runtime.reports import channels as ch

TICKS = 30
TIMINGS = ("solve_ms", "tick_ms")


def _plan():
    """The look plan with a right-hand reach declared (not stacked): the log shows the ball in
    the right gripper's frame; the ball drifts (its logged position changes every tick)."""
    plan = look_plan()
    reach = TaskPlan("e_3D", "position", {"frame": "right_gripper", "target": "ball"}, 1.0)
    drift = MotionPlan("drift", speed=0.05, within=0.05)
    return dataclasses.replace(plan, tasks={**plan.tasks, "e_3D": reach}, motions={"ball": drift})


def _engine(out):
    options = RunOptions(
        out=out, mode="kinematic", perception="oracle", video=False, frames=False, plots=False
    )
    return Engine.build(_plan(), options)


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """The same ticks three times: into a recorder in place, to a dict listener that checks
    each row against the simulation now, and to a listener handing the dicts to a recorder."""
    in_place = Recorder(tmp_path_factory.mktemp("a"), None, False)
    engine = _engine(in_place.out)
    engine.log = in_place.log
    for _ in range(TICKS):
        engine.tick()

    rows, checked = [], []
    via_dicts = Recorder(tmp_path_factory.mktemp("b"), None, False)
    engine = _engine(via_dicts.out)

    def listener(row):
        rows.append(row)
        via_dicts.tick(row)
        checked.append(_per_tick(engine, row))

    engine.on_tick = listener
    for _ in range(TICKS):
        engine.tick()
    return in_place, via_dicts, rows, checked


def _per_tick(engine: Engine, row: dict) -> bool:
    """The derived channels of a row as the tick computed them: ``base`` from the base pose,
    ``zmp`` the one the simulation's kinematic mode needs now, the estimate projected in the left
    camera (the listener runs before anything moves) and in the right gripper's frame of the
    tick's kinematic state (the engine's Pinocchio data)."""
    p = row["object/ball/estimate"]
    frame = engine.robot.profile.grippers["right_gripper"].frame
    M = engine._data.oMf[engine.robot.frame_id(frame)]
    in_gripper = M.rotation.T.dot(p - M.translation)
    rotation, position = engine.sim.world.base_frame()
    base = np.array([*position, *pin.Quaternion(rotation).coeffs()])
    R, c = engine.sim.camera_frame("left")
    X, Y, Z = R.T.dot(p - c).tolist()
    spec = engine.robot.profile.cameras["left"]
    u = 0.5 * spec.width + spec.focal_px * X / Z
    v = 0.5 * spec.height + spec.focal_px * Y / Z
    pixels = [ch.pixel(cam, "ball") for cam in ("left", "right")]  # written at a frame's tick
    return (
        all(np.array_equal(row[c], engine.pixels.get(c, NAN2), equal_nan=True) for c in pixels)
        and np.array_equal(row["base"], base)
        and row["zmp"].tobytes() == engine.sim.zmp().tobytes()
        and row["pixel_estimate/left/ball"].tolist() == [u, v]
        and np.array_equal(row["object/ball/in/right_gripper"], in_gripper)
    )


def test_a_recorder_gets_the_values_in_place_not_dicts(runs):
    in_place, _, _, _ = runs
    assert in_place.log.rows == TICKS
    assert "private/cameras/xmat" in in_place.log.channels  # declared by the log row
    assert not any(name.startswith("private/") for name in in_place.log.arrays())


def test_dict_rows_have_the_contract_channels(runs):
    _, _, rows, checked = runs
    assert len(rows) == TICKS and all(checked)
    names = list(rows[0])
    assert names[:8] == ["t", "q", "q_ref", "qdot", "com", "zmp", "zmp_ref", "base"]
    assert {"object/ball/in/right_gripper", "pixel_estimate/right/ball", "error/e_3D"} <= set(names)
    assert not any(name.startswith("private/") for name in names)
    assert rows[0]["base"].shape == (7,) and rows[0]["pixel_estimate/left/ball"].shape == (2,)
    seen = [np.isfinite(row[ch.pixel("left", "ball")]).all() for row in rows]
    assert any(seen) and not all(seen)  # a frame's pixels at its tick, NaN at the others


def test_in_place_and_dict_logs_are_the_same_bit_for_bit(runs, tmp_path):
    in_place, via_dicts, rows, _ = runs
    a, b = in_place.log.arrays(), via_dicts.log.arrays()
    assert list(a) == list(b) == list(rows[0])  # the same channels in the same order
    for name in a:
        if name not in TIMINGS:
            assert a[name].dtype == b[name].dtype, name
            assert np.array_equal(a[name], b[name], equal_nan=True), name
    for name in a:  # the row dicts kept hold their own arrays: still the values of their tick
        if name not in TIMINGS and name in rows[0]:
            kept = np.array([row[name] for row in rows])
            assert np.array_equal(kept, b[name], equal_nan=True), name
    assert len(np.unique(a["object/ball/world"], axis=0)) == TICKS  # the ball moved every tick
    in_place.finish()
    saved = np.load(in_place.out / "log.npz")
    assert set(saved.files) == set(a)
    assert np.array_equal(saved["object/ball/in/right_gripper"], b["object/ball/in/right_gripper"])


def test_a_log_with_other_channels_is_refused(tmp_path):
    """An engine's log that already holds other channels is not appended to by position."""
    recorder = Recorder(tmp_path, None, False)
    recorder.log.append({"t": 0.0, "something": np.zeros(2)})
    engine = _engine(tmp_path)
    engine.log = recorder.log
    with pytest.raises(ValueError, match="other channels"):
        engine.tick()
