"""Faults a run injects to test robustness (issue 7): what goes wrong, and how it is applied.

- **Camera faults** — ``drop_rate`` (fraction of stereo frames lost), ``pixel_noise`` (px, the
  standard deviation added to each centroid), ``latency`` (s, each frame reaches the filter that
  late): the perception's own noise model (:class:`runtime.perception.PerceptionNoise`), seeded.
- **Occlusion** — during each window [start, end) (s) every object is hidden from the cameras:
  with ``camera`` perception, a grey disc is painted over each object's image in both rendered
  images (so segmentation, triangulation and the filter see what a hand passing in front would
  leave), with ``oracle`` the objects are marked hidden; the Kalman filter has to bridge the gap.
- **Actuator noise** — ``actuator_noise`` (a fraction): a torque disturbance on every
  controlled joint, redrawn each control tick, Gaussian with a standard deviation of that
  fraction of the joint's effort limit (torque ripple and friction the servos must reject;
  dynamic mode only), seeded.
- **Sensor noise** — ``imu_noise`` (a multiple of the profile's IMU datasheet noise: its
  attitude error, gyro and accelerometer white noise and biases) and ``encoder_noise`` (rad,
  the standard deviation of each joint encoder's reading): what the robot's own sensors get
  wrong (:mod:`runtime.sim.sensor_noise`), seeded; the base estimator has to live with it.
- **Push** — at time ``t`` (s) the base receives a velocity change Δv (m/s, world), applied as a
  force m·Δv/``duration`` on the base body for ``duration`` s (dynamic mode only: a kinematic
  world has no forces).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from runtime.errors import RuntimeFault

__all__ = ["Faults", "PushFault"]


@dataclass(frozen=True)
class PushFault:
    """A push on the base: velocity change Δv (3,) m/s in the world, at ``t`` for ``duration``."""

    t: float
    velocity: tuple[float, float, float]
    duration: float = 0.1

    def __post_init__(self) -> None:
        if not (self.t >= 0.0 and self.duration > 0.0 and len(self.velocity) == 3):
            raise RuntimeFault(
                f"push: need t ≥ 0 s, duration > 0 s and a 3-vector velocity, got {self!r}"
            )


@dataclass(frozen=True)
class Faults:
    """Every fault of one run; the default injects nothing."""

    drop_rate: float = 0.0  # fraction of camera frames lost, in [0, 1)
    pixel_noise: float = 0.0  # px, standard deviation per centroid coordinate
    latency: float = 0.0  # s
    occlusions: tuple[tuple[float, float], ...] = ()  # (start, end) windows, s
    actuator_noise: float = 0.0  # fraction of each joint's effort limit (torque noise std)
    pushes: tuple[PushFault, ...] = ()
    imu_noise: float = 0.0  # multiple of the profile's IMU datasheet noise (1: the datasheet)
    encoder_noise: float = 0.0  # rad, standard deviation of each encoder reading

    def __post_init__(self) -> None:
        bad = []
        if not 0.0 <= self.drop_rate < 1.0:
            bad.append(f"drop_rate={self.drop_rate!r} (expected in [0, 1))")
        for name in ("pixel_noise", "latency", "actuator_noise", "imu_noise", "encoder_noise"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0.0):
                bad.append(f"{name}={value!r} (expected ≥ 0)")
        for start, end in self.occlusions:
            if not 0.0 <= start < end:
                bad.append(f"occlusion ({start!r}, {end!r}) (expected 0 ≤ start < end, s)")
        if bad:
            raise RuntimeFault(f"faults: invalid {', '.join(bad)}")

    def occluded(self, t: float) -> bool:
        """Whether the objects are hidden from the cameras at time t (s)."""
        return any(start <= t < end for start, end in self.occlusions)

    @property
    def any(self) -> bool:
        return self != Faults()

    def describe(self) -> dict[str, object]:
        """The faults of the run, for ``summary.json``."""
        return {
            "drop_rate": self.drop_rate,
            "pixel_noise_px": self.pixel_noise,
            "latency_s": self.latency,
            "occlusions_s": [list(w) for w in self.occlusions],
            "actuator_noise_of_effort": self.actuator_noise,
            "imu_noise_of_datasheet": self.imu_noise,
            "encoder_noise_rad": self.encoder_noise,
            "pushes": [
                {"t": p.t, "velocity_m_s": list(p.velocity), "duration_s": p.duration}
                for p in self.pushes
            ],
        }
