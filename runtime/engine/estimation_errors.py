"""How far the controller's estimates were from the truth, for ``summary.json``'s ``estimation``.

The log keeps both (DESIGN.md §5.3): the truth (``base``, ``com``, ``zmp``, each read once the
tick's step is done) and what the controller believed during the tick (``base/estimate``,
``com/estimate``, ``zmp/estimate``, from the sensors read at its start). So each estimate of
row k is compared with the truth of row k − 1: the state at the start of tick k, when the
controller used it (a dynamic run's sensors are a physics step older still: that latency is
part of the error).

- ``base_position_error_m``: ‖p̂ − p‖ of the base (median, p99, max);
- ``tilt_error_deg``: the angle between the vertical in the estimated and the true base axes
  (:func:`runtime.estimation.attitude.tilt_error`), ``heading_error_deg`` the yaw's difference;
- ``com_error_m`` and ``zmp_error_m`` (horizontal, where both are finite: a kinematic run's
  truth ZMP is the one its motion needs, the estimate the static one of its sensors);
- ``grasp_detection``: each time a gripper came to hold an object by the simulation's contacts
  (``grasp_truth/<g>/<o>``, the truth) or by its own sensors (``grasp/<g>/<o>``, what the rules
  read), paired: ``contact_t`` and ``detected_t`` (s) and ``latency_s`` = detected − contact
  (None where one has no partner within a second).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np
import pinocchio as pin

from runtime.engine.logrow import BASE_ESTIMATE, COM_ESTIMATE, ZMP_ESTIMATE
from runtime.estimation.attitude import heading, tilt_error

__all__ = ["estimation_errors"]

_PAIR_WINDOW = 1.0  # s: a detection further than this from a contact edge is not its partner


def _stats(x: np.ndarray, scale: float = 1.0) -> dict[str, float] | None:
    x = x[np.isfinite(x)]
    if x.size == 0:
        return None
    return {
        "median": float(np.median(x)) * scale,
        "p99": float(np.percentile(x, 99)) * scale,
        "max": float(np.max(x)) * scale,
    }


def _rotations(base: np.ndarray) -> list[np.ndarray]:
    return [pin.Quaternion(np.asarray(b[3:7], dtype=float)).toRotationMatrix() for b in base]


def _edges(t: np.ndarray, on: np.ndarray, shift: float) -> list[float]:
    """Times (s) at which ``on`` (ticks,) turns true, each tick's time plus ``shift``."""
    on = np.asarray(on, dtype=bool)
    rising = np.flatnonzero(on[1:] & ~on[:-1]) + 1
    out = [float(t[k]) + shift for k in rising]
    if on.size and on[0]:
        out.insert(0, float(t[0]) + shift)
    return out


def _grasps(log: Mapping[str, np.ndarray], t: np.ndarray, dt: float) -> list[dict[str, Any]]:
    out: list[dict[str, Any]] = []
    for name in sorted(log):
        if not name.startswith("grasp_truth/"):
            continue
        _, gripper, obj = name.split("/", 2)
        detected = log.get(f"grasp/{gripper}/{obj}")
        if detected is None:
            continue
        contacts = _edges(t, log[name], dt)  # the truth of row k: after its step
        detections = _edges(t, detected, 0.0)  # the detector's: at the tick's reading
        used: set[int] = set()
        for c in contacts:
            near = [
                (abs(d - c), i)
                for i, d in enumerate(detections)
                if i not in used and abs(d - c) <= _PAIR_WINDOW
            ]
            row: dict[str, Any] = {"gripper": gripper, "object": obj, "contact_t": c}
            if near:
                _, i = min(near)
                used.add(i)
                row["detected_t"] = detections[i]
                row["latency_s"] = detections[i] - c
            else:
                row["detected_t"] = row["latency_s"] = None
            out.append(row)
        for i, d in enumerate(detections):
            if i not in used:
                out.append(
                    {
                        "gripper": gripper,
                        "object": obj,
                        "contact_t": None,
                        "detected_t": d,
                        "latency_s": None,
                    }
                )
    return out


def estimation_errors(log: Mapping[str, np.ndarray], dt: float) -> dict[str, Any] | None:
    """The ``estimation`` block of a run's summary from its log (module docstring); ``dt``: the
    control period (s). None for a log without estimates."""
    if BASE_ESTIMATE not in log or "base" not in log or len(log["t"]) < 2:
        return None
    t = np.asarray(log["t"], dtype=float)
    truth = np.asarray(log["base"], dtype=float)[:-1]  # the state at the start of the next row
    estimate = np.asarray(log[BASE_ESTIMATE], dtype=float)[1:]
    position = np.linalg.norm(estimate[:, :3] - truth[:, :3], axis=1)
    R_true, R_est = _rotations(truth), _rotations(estimate)
    tilt = np.array([tilt_error(a, b) for a, b in zip(R_true, R_est, strict=True)])
    yaw = np.array(
        [
            abs(math.remainder(heading(b) - heading(a), 2.0 * math.pi))
            for a, b in zip(R_true, R_est, strict=True)
        ]
    )
    out: dict[str, Any] = {
        "compared_with": "the truth at the start of each estimate's tick",
        "base_position_error_m": _stats(position),
        "tilt_error_deg": _stats(tilt, math.degrees(1.0)),
        "heading_error_deg": _stats(yaw, math.degrees(1.0)),
    }
    if COM_ESTIMATE in log and "com" in log:
        com = np.asarray(log[COM_ESTIMATE], float)[1:] - np.asarray(log["com"], float)[:-1]
        out["com_error_m"] = _stats(np.linalg.norm(com, axis=1))
    if ZMP_ESTIMATE in log and "zmp" in log:
        zmp = np.asarray(log[ZMP_ESTIMATE], float)[1:, :2] - np.asarray(log["zmp"], float)[:-1, :2]
        out["zmp_error_m"] = _stats(np.linalg.norm(zmp, axis=1))
    out["grasp_detection"] = _grasps(log, t, dt)
    return out
