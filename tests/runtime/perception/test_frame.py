"""frame: the objects only one camera saw, with that view and the image point there."""

import numpy as np
from stereo_pair import stereo_pair

from runtime.perception.detection import Detection
from runtime.perception.frame import Frame, monocular_points


def test_only_objects_seen_by_exactly_one_camera_are_monocular():
    views = stereo_pair()
    left, right = views["left"], views["right"]
    seen = Detection("ok", np.array([10.0, 20.0]), 3.0, 1.0)
    missing = Detection.missing("absent")
    found = {
        "both": (seen, seen),
        "left_only": (seen, missing),
        "right_only": (missing, Detection("ok", np.array([5.0, 6.0]), 3.0, 1.0)),
        "none": (missing, missing),
    }
    out = monocular_points([left, right], found)
    assert sorted(out) == ["left_only", "right_only"]
    assert out["left_only"][0] is left and np.array_equal(out["left_only"][1], [10.0, 20.0])
    assert out["right_only"][0] is right and np.array_equal(out["right_only"][1], [5.0, 6.0])


def test_a_dropped_frame_carries_nothing():
    frame = Frame(0.5, True)
    assert frame.dropped and not frame.detections and not frame.points and not frame.monocular
