"""The recording of a run's stream (runtime/engine/recording.py) read back by the replay port
(runtime/engine/replay.py): every record the same to the bit, in the same order."""

from __future__ import annotations

import json

import numpy as np
import pytest

from runtime.engine.recording import (
    Recording,
    RecordingError,
    RecordingWriter,
    decode_image,
    encode_image,
    faults_from_json,
    faults_to_json,
)
from runtime.engine.replay import RecordedTruth, ReplayBackend, ReplayError, ReplayPort
from runtime.faults import Faults, PushFault
from runtime.port.records import (
    GripperReading,
    ImuReading,
    JointEncoders,
    RobotCommand,
    SensorReadings,
    WrenchReading,
)

SIDES = ("left", "right")
GRIPPERS = ("left_gripper", "right_gripper")


def readings(k: int, rng: np.random.Generator) -> SensorReadings:
    t = 0.005 * k
    feet = {s: WrenchReading(t, rng.normal(size=3), rng.normal(size=3)) for s in SIDES}
    if k % 2:  # a backend may give the feet in another order: the replay keeps it
        feet = dict(reversed(feet.items()))
    grippers = {
        "left_gripper": GripperReading(t, float(rng.normal()), float(rng.normal()), None),
        "right_gripper": GripperReading(
            t, float(rng.normal()), float(rng.normal()), rng.normal(size=3)
        ),
    }
    return SensorReadings(
        t,
        JointEncoders(t, rng.normal(size=5), rng.normal(size=5)),
        ImuReading(t - 0.001, rng.normal(size=4), rng.normal(size=3), rng.normal(size=3)),
        feet,
        grippers,
    )


def command(k: int, rng: np.random.Generator) -> RobotCommand:
    grippers = {"right_gripper": "close"} if k == 2 else {}
    return RobotCommand(
        0.005 * k, rng.normal(size=4), rng.normal(size=4), grippers, "double", "left"
    )


@pytest.fixture
def recorded(tmp_path):
    """A run directory with three ticks recorded (four reads), and what was recorded."""
    rng = np.random.default_rng(3)
    writer = RecordingWriter(tmp_path / "recording", SIDES, GRIPPERS)
    reads, commands = [], []
    for k in range(4):
        reads.append(readings(k, rng))
        writer.reading(reads[-1])
        if k == 1:
            writer.object_position("ball", np.array([1.0, 2.0, 3.0]))
            writer.camera_frame("left", np.eye(3), np.array([0.1, 0.2, 0.3]))
        if k >= 1:
            commands.append(command(k - 1, rng))
            writer.command(commands[-1])
    truth = {"xmat": rng.normal(size=(3, 2, 9)), "position": rng.normal(size=(3, 2, 3))}
    meta = {"control_dt": 0.005, "camera_ids": ["left", "right"], "robot": "talos"}
    writer.save(meta, truth)
    log = {
        "t": np.arange(3) * 0.005,
        "q": rng.normal(size=(3, 7)),
        "com": rng.normal(size=(3, 3)),
        "zmp": rng.normal(size=(3, 3)),
        "object/ball/world": rng.normal(size=(3, 3)),
        "grasp_truth/right_gripper/ball": np.array([False, True, True]),
    }
    np.savez(tmp_path / "log.npz", **log)
    (tmp_path / "summary.json").write_text(json.dumps({"fell": False}))
    return tmp_path, reads, commands, truth, log


def test_the_replay_port_reads_what_was_recorded_bit_for_bit(recorded):
    run_dir, reads, _, _, _ = recorded
    port = ReplayPort(Recording.load(run_dir))
    for expected in reads:
        got = port.read()
        assert got.t == expected.t and got.imu.t == expected.imu.t
        pairs = zip(
            got.encoders[1:] + got.imu[1:], expected.encoders[1:] + expected.imu[1:], strict=True
        )
        for a, b in pairs:
            assert np.array_equal(a, b)
        assert list(got.feet) == list(expected.feet)  # the order the backend gave
        for side in SIDES:
            assert np.array_equal(got.feet[side].force, expected.feet[side].force)
            assert np.array_equal(got.feet[side].torque, expected.feet[side].torque)
        for g in GRIPPERS:
            a, b = got.grippers[g], expected.grippers[g]
            assert (a.t, a.position, a.effort) == (b.t, b.position, b.effort)
            if b.wrist_force is None:
                assert a.wrist_force is None
            else:
                assert np.array_equal(a.wrist_force, b.wrist_force)
    with pytest.raises(ReplayError, match="4 sensor reads"):
        port.read()


def test_replayed_arrays_cannot_be_written(recorded):
    """The records' arrays belong to the record: a replay's are the recording's, read-only."""
    port = ReplayPort(Recording.load(recorded[0]))
    with pytest.raises(ValueError, match="read-only"):
        port.read().encoders.position[0] = 0.0


def test_the_same_commands_compare_identical_and_another_is_found(recorded):
    run_dir, _, commands, _, _ = recorded
    port = ReplayPort(Recording.load(run_dir))
    for c in commands:
        port.send(c)
    assert port.first_difference is None and port.compared == 3
    port = ReplayPort(Recording.load(run_dir))
    port.send(commands[0])
    joints = commands[1].joints.copy()
    joints[2] = np.nextafter(joints[2], np.inf)  # one bit off
    port.send(commands[1]._replace(joints=joints))
    port.send(commands[2]._replace(grippers={}))
    diff = port.first_difference
    assert diff is not None
    assert (diff["tick"], diff["field"], diff["joint"]) == (1, "joints", "joint 2")
    assert diff["replayed"] != diff["recorded"]
    assert port.ticks_differing == 2  # every tick is compared, not only up to the first
    largest = port.largest_difference
    assert largest is not None and (largest["tick"], largest["joint"]) == (1, "joint 2")
    assert largest["difference"] == abs(joints[2] - commands[1].joints[2])


def test_a_gripper_command_that_differs_is_found(recorded):
    run_dir, _, commands, _, _ = recorded
    port = ReplayPort(Recording.load(run_dir))
    assert port.recorded_command(2).grippers == {"right_gripper": "close"}
    for c in commands[:2]:
        port.send(c)
    port.send(commands[2]._replace(grippers={}))
    assert port.first_difference is not None
    assert port.first_difference["field"] == "grippers"


def test_the_backend_answers_the_truth_read_at_that_read(recorded):
    run_dir, _, _, _, _ = recorded
    recording = Recording.load(run_dir)
    port = ReplayPort(recording)
    backend = ReplayBackend(recording, port)
    port.read()
    port.read()  # read 1: the camera tick recorded
    assert backend.object_position("ball").tolist() == [1.0, 2.0, 3.0]
    R, c = backend.camera_frame("left")
    assert np.array_equal(R, np.eye(3)) and c.tolist() == [0.1, 0.2, 0.3]
    assert np.isnan(backend.object_position("cube")).all()  # not in the recorded world
    port.read()
    with pytest.raises(ReplayError, match="no true position of object 'ball'"):
        backend.object_position("ball")
    assert not backend.fell()


def test_the_recorded_truth_is_the_log_at_each_tick(recorded):
    run_dir, _, _, truth, log = recorded
    recorded_truth = RecordedTruth(Recording.load(run_dir), ["ball", "cube"])
    sample = recorded_truth.sample(1)
    assert np.array_equal(sample.q, log["q"][1]) and np.array_equal(sample.zmp, log["zmp"][1])
    assert np.array_equal(sample.objects[0], log["object/ball/world"][1])
    assert np.isnan(sample.objects[1]).all()
    assert sample.holding("right_gripper", "ball") and not sample.holding("left_gripper", "ball")
    assert np.array_equal(sample.cameras[0], truth["xmat"][1])
    assert recorded_truth.camera_index == {"left": 0, "right": 1}


def test_faults_round_trip_through_json():
    faults = Faults(
        drop_rate=0.1,
        pixel_noise=1.5,
        latency=0.02,
        occlusions=((5.0, 5.5),),
        pushes=(PushFault(6.0, (0.0, 0.3, 0.0), 0.1),),
        imu_noise=1.0,
    )
    assert faults_from_json(json.loads(json.dumps(faults_to_json(faults)))) == faults


def test_a_directory_without_a_recording_says_what_to_do(tmp_path):
    with pytest.raises(RecordingError, match="not a run's directory"):
        Recording.load(tmp_path)
    (tmp_path / "summary.json").write_text("{}")
    with pytest.raises(RecordingError, match="without --no-record"):
        Recording.load(tmp_path)
    with pytest.raises(RecordingError, match="not a directory"):
        Recording.load(tmp_path / "nothing")


def test_an_image_round_trips_to_the_bit():
    image = np.random.default_rng(0).integers(0, 256, (24, 32, 3), dtype=np.uint8)
    back = decode_image(encode_image(image))
    assert back.shape == (24, 32, 3) and back.dtype == np.uint8 and np.array_equal(back, image)
    with pytest.raises(RecordingError, match=r"\(h, w, 3\) uint8"):
        encode_image(image[:, :, 0])
