"""summary.json's ``estimation``: each estimate against the truth at its tick's start."""

import numpy as np
import pytest

from runtime.engine.estimation_errors import estimation_errors

DT = 0.005


def log(n=100):
    t = np.arange(n) * DT
    base = np.zeros((n, 7))
    base[:, 0] = 0.1 * t  # walking forward at 0.1 m/s
    base[:, 6] = 1.0
    return {"t": t, "base": base, "base/estimate": base.copy()}


def test_an_estimate_is_compared_with_the_row_befores_truth():
    """The truth is read after each tick's step, the estimate before it: an estimate equal to
    the row before's truth is exact, and the one equal to its own row's is a tick late."""
    exact = log()
    exact["base/estimate"][1:] = exact["base"][:-1]
    assert estimation_errors(exact, DT)["base_position_error_m"]["max"] == pytest.approx(0.0)
    late = log()
    assert estimation_errors(late, DT)["base_position_error_m"]["max"] == pytest.approx(0.1 * DT)


def test_a_tilted_estimate_is_a_tilt_error_and_a_turned_one_a_heading_error():
    tilted = log()
    tilted["base/estimate"][:, 3:7] = [np.sin(0.005), 0.0, 0.0, np.cos(0.005)]  # 0.01 rad roll
    errors = estimation_errors(tilted, DT)
    assert errors["tilt_error_deg"]["max"] == pytest.approx(np.degrees(0.01))
    turned = log()
    turned["base/estimate"][:, 3:7] = [0.0, 0.0, np.sin(0.05), np.cos(0.05)]  # 0.1 rad yaw
    errors = estimation_errors(turned, DT)
    assert errors["tilt_error_deg"]["max"] < 1e-6
    assert errors["heading_error_deg"]["max"] == pytest.approx(np.degrees(0.1))


def test_grasps_are_paired_within_a_second_and_the_rest_listed_alone():
    data = log(600)
    truth, detected = np.zeros(600, bool), np.zeros(600, bool)
    truth[100:300] = True  # the contacts hold from row 100 (after its step: t = 101·dt)
    detected[95:300] = True  # the stall seen at row 95's reading
    detected[500:] = True  # a stall on nothing the contacts know
    data["grasp_truth/g/ball"], data["grasp/g/ball"] = truth, detected
    first, second = estimation_errors(data, DT)["grasp_detection"]
    assert first["contact_t"] == pytest.approx(101 * DT)
    assert first["latency_s"] == pytest.approx(-6 * DT)
    assert second["contact_t"] is None and second["detected_t"] == pytest.approx(500 * DT)
    assert estimation_errors({"t": data["t"]}, DT) is None
