"""Noise and bias of the simulated sensors: faults, off by default (``--fault imu_noise=K``,
``--fault encoder_noise=σ``).

The IMU's noise is ``K`` times the profile's datasheet figures (:class:`ImuNoiseSpec`), in the
discrete form of the usual continuous model (Kalibr's "IMU noise model", J. Rehder et al.,
ICRA 2016): a white noise of density σ_c sampled every Δt has the standard deviation
σ_c/√Δt (Δt: the physics step, the sensor's sample period), and a bias is a constant drawn once
per run (the datasheet's in-run stability as its standard deviation):

    ω̃ = ω + b_g + (σ_g/√Δt)·n,   ã = a + b_a + (σ_a/√Δt)·n,   n ~ N(0, I₃).

The attitude output is a filter's (an AHRS fusing its own gyros and accelerometers): its error
is slow, not white. It is a rotation ε (3,) about the world axes (x, y: tilt, z: heading),
each a first-order Gauss-Markov process of RMS σ and correlation time τ, advanced at each read
(period T): ε ← e^(−T/τ)·ε + σ·√(1 − e^(−2T/τ))·n, and R̃ = exp([ε]×)·R.

Encoders (``σ`` rad per reading) add white noise to the position and, to the velocity, the
noise of a difference of two such readings one control period T apart: σ·√2/T.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from runtime.robots.profile import ImuNoiseSpec

__all__ = ["SensorNoise"]


@dataclass(frozen=True)
class _Scaled:
    tilt: float  # rad RMS
    heading: float  # rad RMS
    correlation: float  # s
    gyro: float  # rad/s per sample
    gyro_bias: float  # rad/s
    accel: float  # m/s² per sample
    accel_bias: float  # m/s²


class SensorNoise:
    """The noise of one run's sensors, seeded (see the module docstring)."""

    def __init__(
        self,
        imu: ImuNoiseSpec,
        imu_scale: float,
        encoder_sigma: float,
        sample_dt: float,
        read_dt: float,
        seed: int,
    ) -> None:
        k = float(imu_scale)
        root = 1.0 / math.sqrt(sample_dt)
        self.imu = _Scaled(
            k * imu.tilt_rms,
            k * imu.heading_rms,
            imu.attitude_correlation,
            k * imu.gyro_density * root,
            k * imu.gyro_bias,
            k * imu.accel_density * root,
            k * imu.accel_bias,
        )
        self.encoder_sigma = float(encoder_sigma)
        self.rate_sigma = self.encoder_sigma * math.sqrt(2.0) / read_dt
        self.imu_on = k > 0.0
        self.read_dt = read_dt
        self._rng = np.random.default_rng([seed, 0x5E5])
        rng = self._rng
        s = self.imu
        self.gyro_bias = rng.normal(0.0, 1.0, 3) * s.gyro_bias  # (3,) rad/s
        self.accel_bias = rng.normal(0.0, 1.0, 3) * s.accel_bias  # (3,) m/s²
        sigma = np.array([s.tilt, s.tilt, s.heading])
        self._sigma = sigma
        self.attitude_error = rng.normal(0.0, 1.0, 3) * sigma  # (3,) rad, stationary start
        a = math.exp(-read_dt / s.correlation) if s.correlation > 0.0 else 0.0
        self._decay, self._drive = a, math.sqrt(max(0.0, 1.0 - a * a))

    @property
    def any(self) -> bool:
        return self.imu_on or self.encoder_sigma > 0.0

    def imu_reading(
        self, quaternion: np.ndarray, gyro: np.ndarray, accel: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The noisy (quaternion (4,) x, y, z, w; gyro (3,); accelerometer (3,)) of a read."""
        if not self.imu_on:
            return quaternion, gyro, accel
        rng = self._rng
        e = self.attitude_error = (
            self._decay * self.attitude_error + self._drive * self._sigma * rng.normal(0.0, 1.0, 3)
        )
        R = pin.exp3(e) @ pin.Quaternion(quaternion).toRotationMatrix()
        q = pin.Quaternion(R).coeffs()  # x, y, z, w
        gyro = gyro + self.gyro_bias + self.imu.gyro * rng.normal(0.0, 1.0, 3)
        accel = accel + self.accel_bias + self.imu.accel * rng.normal(0.0, 1.0, 3)
        return np.asarray(q), gyro, accel

    def encoders(self, position: np.ndarray, velocity: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Noisy encoder readings (nj,) rad and (nj,) rad/s."""
        if self.encoder_sigma <= 0.0:
            return position, velocity
        n = position.size
        position = position + self.encoder_sigma * self._rng.normal(0.0, 1.0, n)
        velocity = velocity + self.rate_sigma * self._rng.normal(0.0, 1.0, n)
        return position, velocity
