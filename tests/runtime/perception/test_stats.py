"""The summary's frame counts: captured, dropped, and per object on delivery."""

import numpy as np

from runtime.perception.detection import Detection
from runtime.perception.stats import FrameCounts
from runtime.perception.stereo import StereoPoint

SEEN = Detection("ok", np.array([160.0, 120.0]))
MISSED = Detection.missing()


def _point(status):
    return StereoPoint(status, np.zeros(3), np.eye(3), np.ones(2), 0.0, 1.0)


def test_frames_and_their_outcomes_are_counted_per_object():
    c = FrameCounts(["ball", "cup"])
    for dropped in (False, True, False):
        c.captured(dropped)
    c.delivered("ball", (SEEN, SEEN), _point("ok"))
    c.delivered("ball", (SEEN, SEEN), _point("epipolar"))
    c.delivered("ball", (SEEN, MISSED), None)
    c.delivered("ball", (MISSED, MISSED), None)
    c.delivered("cup", (), None)  # a dropped frame: nothing detected, nothing counted
    c.held("ball", "monocular")
    objects = c.objects({"ball": {"init": 1}, "cup": {}})
    assert (c.frames, c.dropped) == (3, 1)
    assert objects["ball"]["stereo"] == {"both": 2, "one": 1, "none": 1}
    assert objects["ball"]["rejected"] == {"epipolar": 1}
    assert objects["ball"]["track"] == {"init": 1}
    assert objects["ball"]["held"]["monocular"] == 1
    assert objects["cup"]["stereo"] == {"both": 0, "one": 0, "none": 0}
