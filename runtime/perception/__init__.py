"""Perception: where the objects are, from the stereo cameras, at the control rate.

``camera`` (the default) segments each object by colour in the rendered images, triangulates the
stereo pair and filters the result with a constant-velocity Kalman filter in the world frame;
``oracle`` projects the true positions instead of rendering, and says so in every estimate.
Both are made by name with :func:`make_perception` and used the same way::

    perception = make_perception("camera", [ObjectSpec("ball", "red", 0.04)])
    perception.observe(t, {"left": view_l, "right": view_r})   # camera ticks (30 Hz)
    perception.predict(t)                                      # control ticks (200 Hz)
    est = perception.estimate("ball")                          # world position, velocity, ...
"""

from runtime.perception.base import Perception
from runtime.perception.camera import CameraPerception
from runtime.perception.detection import Detection
from runtime.perception.errors import PerceptionError
from runtime.perception.estimate import ObjectEstimate, ObjectSpec
from runtime.perception.kalman import ConstantVelocityModel, GaussianState
from runtime.perception.noise import PerceptionNoise
from runtime.perception.oracle import OraclePerception
from runtime.perception.pinhole import CameraView
from runtime.perception.registry import PERCEPTIONS, available_perceptions, make_perception
from runtime.perception.segmentation import SegmentationConfig, segment, to_hsv
from runtime.perception.stereo import StereoConfig, StereoPoint, triangulate
from runtime.perception.track import Measurement, ObjectTrack, TrackerConfig

__all__ = [
    "PERCEPTIONS",
    "CameraPerception",
    "CameraView",
    "ConstantVelocityModel",
    "Detection",
    "GaussianState",
    "Measurement",
    "ObjectEstimate",
    "ObjectSpec",
    "ObjectTrack",
    "OraclePerception",
    "Perception",
    "PerceptionError",
    "PerceptionNoise",
    "SegmentationConfig",
    "StereoConfig",
    "StereoPoint",
    "TrackerConfig",
    "available_perceptions",
    "make_perception",
    "segment",
    "to_hsv",
    "triangulate",
]
