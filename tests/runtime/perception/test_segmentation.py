"""Colour segmentation on MuJoCo renders and on synthetic images."""

import cv2
import numpy as np
import pytest
from perception_scene import Ball, StereoScene, look_rotation

from runtime.colors import NAMED_COLORS
from runtime.perception.camera import CameraPerception
from runtime.perception.errors import PerceptionError
from runtime.perception.segmentation import SegmentationConfig, color_mask, segment, to_hsv

CFG = SegmentationConfig()
RED = 0.0
FAR = (0.0, 6.0, -3.0)  # parked under the floor, out of every view


@pytest.fixture(scope="module")
def scene():
    s = StereoScene(
        [
            Ball("ball", "red", 0.04, FAR),
            Ball("green", "green", 0.04, FAR),
            Ball("orange", "orange", 0.04, FAR),
        ]
    )
    s.set_head(np.array([0.0, 0.0, 1.35]), look_rotation(np.array([1.0, 0.0, -0.3])))
    yield s
    s.close()


def _point_at(view, uv, distance):
    """World point at ``distance`` (m) along the ray of pixel ``uv`` of ``view``."""
    xy = view.normalized_of_pixel(np.asarray(uv, dtype=float))
    ray = view.rotation @ np.array([xy[0], xy[1], 1.0])
    return view.position + distance * ray / np.linalg.norm(ray)


def _park(scene, *names):
    for n in names:
        scene.set_ball(n, np.array(FAR))


def test_ball_on_the_optical_axis_lands_on_the_principal_point(scene):
    """MuJoCo's renderer and our pinhole agree, half-pixel convention included."""
    _park(scene, "green", "orange")
    left = scene.render()["left"]
    scene.set_ball("ball", left.position + 1.5 * left.rotation[:, 2])
    det = segment(to_hsv(scene.render()["left"].image), RED, CFG)
    assert det.ok
    assert det.pixel == pytest.approx([160.0, 120.0], abs=0.15)


def test_centroid_matches_the_pinhole_projection(scene):
    """48 placements at 1–2 m over the image: every centroid within 0.5 px of the projection of
    the sphere, rms per axis within the detector's declared sigma."""
    _park(scene, "green", "orange")
    rng = np.random.default_rng(3)
    left = scene.render()["left"]
    errors = []
    for _ in range(48):
        p = _point_at(left, rng.uniform([30, 30], [290, 210]), rng.uniform(1.0, 2.0))
        scene.set_ball("ball", p)
        for view in scene.render().values():
            det = segment(to_hsv(view.image), RED, CFG)
            if view.visibility(p, 0.04) == "visible":
                assert det.ok, det
                errors.append(det.pixel - view.project(p, 0.04))
                assert det.radius_px == pytest.approx(
                    view.focal_px * 0.04 / np.linalg.norm(view.to_camera(p)), rel=0.25
                )
    errors = np.array(errors)
    assert len(errors) >= 80
    assert np.abs(errors).max() < 0.5
    rms = np.sqrt(np.mean(errors**2, axis=0))
    assert np.all(rms < CameraPerception.detector_sigma_px), rms


def test_grey_floor_is_rejected_for_every_colour(scene):
    _park(scene, "ball", "green", "orange")
    hsv = to_hsv(scene.render()["left"].image)
    for color in NAMED_COLORS.values():
        if color.segmentable:
            assert segment(hsv, color.hue_deg, CFG).status == "absent", color.name
            assert not color_mask(hsv, color.hue_deg, CFG).any()


def test_a_differently_coloured_ball_is_not_taken_for_the_red_one(scene):
    left = scene.render()["left"]
    p_green = _point_at(left, (120, 130), 1.4)
    p_orange = _point_at(left, (200, 110), 1.4)
    scene.set_ball("ball", np.array(FAR))
    scene.set_ball("green", p_green)
    scene.set_ball("orange", p_orange)
    hsv = to_hsv(scene.render()["left"].image)
    assert segment(hsv, RED, CFG).status == "absent"  # orange is 27° of hue away from red
    p_red = _point_at(left, (160, 150), 1.4)
    scene.set_ball("ball", p_red)
    view = scene.render()["left"]
    hsv = to_hsv(view.image)
    for name, p in (("red", p_red), ("green", p_green), ("orange", p_orange)):
        det = segment(hsv, NAMED_COLORS[name].hue_deg, CFG)
        assert det.ok and det.pixel == pytest.approx(view.project(p, 0.04), abs=0.5), name
    _park(scene, "green", "orange")


def test_ball_cut_by_the_image_border_is_partial(scene):
    _park(scene, "green", "orange")
    left = scene.render()["left"]
    p = _point_at(left, (318.5, 120), 1.5)
    scene.set_ball("ball", p)
    view = scene.render()["left"]
    assert view.visibility(p, 0.04) == "partial"
    det = segment(to_hsv(view.image), RED, CFG)
    assert det.status == "partial" and np.all(np.isnan(det.pixel))


def _canvas():
    return np.full((240, 320, 3), 128, np.uint8)


def test_subpixel_centroid_of_an_antialiased_disc():
    """cv2.circle puts pixel centres at integers, our convention at +0.5. Binary moments of an
    anti-aliased 6 px disc are unbiased and within 0.2 px (they beat coverage-weighted moments
    on shaded renders, whose dim limb pulls the weights toward the light)."""
    rng = np.random.default_rng(0)
    errors = []
    for cx, cy in rng.uniform([20, 20], [300, 220], size=(30, 2)):
        img = _canvas()
        s = 16  # shift=4: coordinates in 1/16 px
        cv2.circle(img, (round(cx * s), round(cy * s)), 6 * s, (220, 20, 20), -1, cv2.LINE_AA, 4)
        det = segment(to_hsv(img), RED, CFG)
        assert det.ok
        errors.append(det.pixel - (np.round(np.array([cx, cy]) * s) / s + 0.5))
    errors = np.array(errors)
    assert np.abs(errors).max() < 0.2
    assert np.abs(errors.mean(axis=0)).max() < 0.03


def test_hue_band_wraps_around_zero():
    img = _canvas()
    cv2.circle(img, (105, 105), 6, (217, 20, 51), thickness=-1)  # hue ≈ 352°: within 12° of red
    assert segment(to_hsv(img), RED, CFG).ok
    cv2.circle(img, (105, 105), 6, (217, 20, 110), thickness=-1)  # hue ≈ 333°: outside
    assert segment(to_hsv(img), RED, CFG).status == "absent"


def test_small_and_irregular_blobs_are_flagged():
    img = _canvas()
    img[100:103, 100:103] = (220, 20, 20)
    assert segment(to_hsv(img), RED, SegmentationConfig(open_px=1)).status == "small"
    img = _canvas()
    img[100:106, 60:100] = (220, 20, 20)  # a 40×6 bar is no sphere
    assert segment(to_hsv(img), RED, CFG).status == "irregular"
    img = _canvas()
    img[150, 150] = (220, 20, 20)  # an isolated pixel is opened away
    assert segment(to_hsv(img), RED, CFG).status == "absent"


def test_specular_hole_is_filled():
    img = _canvas()
    cv2.circle(img, (160, 120), 8, (220, 20, 20), -1)
    cv2.circle(img, (158, 118), 2, (250, 250, 250), -1)  # a highlight, off-centre
    det = segment(to_hsv(img), RED, CFG)
    assert det.ok and det.pixel == pytest.approx([160.5, 120.5], abs=0.05)


def test_config_is_checked():
    with pytest.raises(PerceptionError, match=r"hue_tolerance_deg=0\.0"):
        SegmentationConfig(hue_tolerance_deg=0.0)


def test_a_blob_bitten_by_an_occluder_is_rejected_before_its_centroid_drifts(red_scene):
    """A grey plate slides in front of the ball: every blob accepted as "ok" has its centroid
    within 1.5 px of the sphere's projection; once the bite biases it more, it is "occluded"
    (and later irregular or absent), never "ok"."""
    red_scene.set_head(np.array([0.0, 0.0, 1.3]), np.eye(3))
    ball = np.array([1.0, 0.0, 1.3])
    red_scene.set_ball("ball", ball)
    statuses = []
    for edge in np.arange(0.07, 0.0, -0.002):  # the plate's edge, m beside the line of sight
        red_scene.set_occluder(np.array([0.5, edge + 0.15, 1.3]))
        view = red_scene.render()["left"]
        det = segment(to_hsv(view.image), RED, CFG)
        statuses.append(det.status)
        if det.ok:
            assert np.abs(det.pixel - view.project(ball, 0.04)).max() < 1.5, edge
    red_scene.set_occluder(None)
    assert statuses[0] == "ok" and "occluded" in statuses
    assert statuses[-1] != "ok"
    first_bad = next(i for i, s in enumerate(statuses) if s != "ok")
    assert "ok" not in statuses[first_bad:]
