"""``oracle`` perception: geometry instead of pixels, labelled as such."""

import numpy as np
import pytest
from perception_scene import simulate
from stereo_pair import stereo_pair

from runtime.perception import ObjectEstimate, ObjectSpec, OraclePerception, PerceptionError

BALL = [ObjectSpec("ball", "red", 0.04)]


def test_is_exact_on_the_walking_scenario_and_says_it_is_the_oracle(red_scene):
    perception = OraclePerception(BALL)
    trace = simulate(red_scene, perception, 2.0, np.array([1.9, -0.35, 0.95]))
    assert np.max(trace.error()[1:]) < 1e-3
    est = perception.estimate("ball")
    assert isinstance(est, ObjectEstimate) and est.kind == "oracle"
    assert perception.summary()["kind"] == "oracle"
    assert not OraclePerception.needs_images


def test_pixels_are_the_sphere_image_centres_and_visibility_is_shared():
    views = stereo_pair()
    left, right = views["left"], views["right"]
    p = left.position + left.rotation @ np.array([0.1, -0.05, 1.5])
    perception = OraclePerception(BALL)
    perception.observe(0.0, views, {"ball": p})
    est = perception.estimate("ball")
    assert est.pixels["left"] == pytest.approx(left.project(p, 0.04))
    assert est.pixels["right"] == pytest.approx(right.project(p, 0.04))
    assert est.seen and est.status == "tracking"
    edge = left.position + left.rotation @ np.array([1.5 * 159.5 / left.focal_px, 0.0, 1.5])
    perception.observe(1 / 30, views, {"ball": edge})  # cut by the left image's border
    est = perception.estimate("ball")
    assert not est.detected("left") and not est.seen and est.status == "coasting"
    behind = left.position - left.rotation[:, 2]
    perception.observe(2 / 30, views, {"ball": behind})
    assert not perception.estimate("ball").detected("right")


def test_needs_the_truth():
    with pytest.raises(PerceptionError, match=r"oracle perception needs the true position of"):
        OraclePerception(BALL).observe(0.0, stereo_pair(), None)


def test_accepts_colours_segmentation_could_not_find():
    perception = OraclePerception([ObjectSpec("cup", "white", 0.05)])
    views = stereo_pair()
    p = views["left"].position + views["left"].rotation @ np.array([0.0, 0.0, 1.0])
    perception.observe(0.0, views, {"cup": p})
    assert perception.estimate("cup").position == pytest.approx(p, abs=1e-6)
