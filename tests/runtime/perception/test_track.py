"""A track: late and out-of-order measurements, gating, re-initialisation, priors."""

import numpy as np
import pytest
from stereo_pair import stereo_pair

from runtime.perception.errors import PerceptionError
from runtime.perception.stereo import triangulation_covariance
from runtime.perception.track import Measurement, ObjectTrack, TrackerConfig

R = np.eye(3) * 1e-4  # 1 cm per axis
V = np.array([0.3, -0.1, 0.05])  # m/s


def _measurements(n=60, rate=30.0, seed=0):
    rng = np.random.default_rng(seed)
    p0 = np.array([1.5, -0.3, 1.0])
    return [Measurement(k / rate, p0 + V * k / rate + rng.normal(0, 0.01, 3), R) for k in range(n)]


def _in_time(ms):
    track = ObjectTrack(TrackerConfig(accel_density=0.05))
    for m in ms:
        track.deliver(m, m.t)
    return track


def test_late_measurements_give_the_filter_that_had_them_in_time():
    """With 0.1 s of latency, once everything has arrived, the estimate is the in-time one."""
    ms = _measurements()
    late = ObjectTrack(TrackerConfig(accel_density=0.05))
    for m in ms:
        late.deliver(m, m.t + 0.1)
    t = ms[-1].t + 0.1
    a, b = late.at(t), _in_time(ms).at(t)
    assert a.x == pytest.approx(b.x, abs=1e-12)
    assert pytest.approx(b.P, abs=1e-12) == a.P


def test_latency_handling_removes_the_lag():
    """A late measurement applied at its arrival lags by v·latency; at its capture, it does not."""
    ms = _measurements(90)
    cv = TrackerConfig(accel_density=0.05, velocity_time_constant=None)  # a constant-velocity truth
    proper, naive = ObjectTrack(cv), ObjectTrack(cv)
    latency, errors_proper, errors_naive = 0.1, [], []
    for m in ms:
        now = m.t + latency
        proper.deliver(m, now)
        naive.deliver(Measurement(now, m.z, m.R), now)  # pretends it was captured on arrival
        truth = np.array([1.5, -0.3, 1.0]) + V * now
        if m.t > 1.0:
            along = V / np.linalg.norm(V)  # signed error along the motion
            errors_proper.append(along @ (proper.at(now).position - truth))
            errors_naive.append(along @ (naive.at(now).position - truth))
    lag = np.linalg.norm(V) * latency  # 3.2 cm
    assert np.mean(errors_naive) < -0.7 * lag
    assert abs(np.mean(errors_proper)) < 0.2 * lag


def test_out_of_order_delivery_equals_in_order():
    ms = _measurements(40)
    rng = np.random.default_rng(4)
    shuffled = ObjectTrack(TrackerConfig(accel_density=0.05, history=1.0))
    order = list(range(len(ms)))
    for i in range(0, len(order), 5):  # shuffle within blocks of 5 frames (0.17 s)
        block = order[i : i + 5]
        rng.shuffle(block)
        order[i : i + 5] = block
    now = 0.0
    for i in order:
        now = max(now, ms[i].t)
        shuffled.deliver(ms[i], now + 0.2)
    t = ms[-1].t + 0.2
    assert shuffled.at(t).x == pytest.approx(_in_time(ms).at(t).x, abs=1e-12)
    assert shuffled.counts()["accepted"] == len(ms) - 1


def test_a_measurement_older_than_the_history_is_too_late():
    ms = _measurements(40)
    track = ObjectTrack(TrackerConfig(history=0.2))
    for m in ms[1:]:
        track.deliver(m, m.t)
    before = track.at(ms[-1].t)
    assert track.deliver(ms[0], ms[-1].t) == "too_late"
    assert track.at(ms[-1].t).x == pytest.approx(before.x)
    assert track.counts()["too_late"] == 1


def test_outliers_are_gated_then_a_persistent_jump_restarts_the_track():
    ms = _measurements(30)
    track = _in_time(ms)
    t = ms[-1].t
    p = track.at(t).position.copy()
    jump = np.array([0.0, 0.5, 0.0])
    outcomes = []
    for k in range(1, 4):
        tk = t + k / 30
        outcomes.append(track.deliver(Measurement(tk, track.at(tk).position + jump, R), tk))
        if k == 1:
            assert track.at(tk).position == pytest.approx(p + V / 30, abs=0.02)  # ignored
    assert outcomes == ["gated", "gated", "reinit"]
    assert track.at(t + 0.1).position == pytest.approx(p + jump + 0.1 * V, abs=0.03)
    assert track.at(t + 0.1).velocity == pytest.approx(np.zeros(3))  # restarted at rest


def test_a_lost_object_restarts_on_its_next_measurement():
    ms = _measurements(30)
    track = _in_time(ms)
    t = ms[-1].t
    assert not track.lost(t + 0.4) and track.lost(t + 0.6)
    far = Measurement(t + 1.0, np.array([0.0, 2.0, 1.0]), R)
    assert track.deliver(far, t + 1.0) == "init"
    assert track.at(t + 1.0).position == pytest.approx(far.z)


def test_prior_until_the_first_measurement():
    track = ObjectTrack(TrackerConfig(prior_sigma=0.2), prior=np.array([1.4, -0.35, 1.0]))
    assert not track.measured
    assert track.at(0.5).position == pytest.approx([1.4, -0.35, 1.0])
    assert track.at(0.0).P[0, 0] == pytest.approx(0.04)
    assert track.at(0.5).P[0, 0] > 0.04  # and grows with the velocity uncertainty
    assert ObjectTrack().at(0.5) is None
    z = np.array([1.5, -0.3, 1.05])
    assert track.deliver(Measurement(0.6, z, R), 0.6) == "init"  # the prior is not averaged in
    assert track.measured and track.at(0.6).position == pytest.approx(z)


def test_covariance_is_evaluated_at_the_prediction():
    """Measurements that carry their views use R at the predicted position: the posterior is
    the update with the triangulation covariance there, not with the measurement's own R."""
    views = list(stereo_pair().values())
    packed = np.concatenate([v.packed for v in views])
    ms = _measurements(5)
    track, plain = ObjectTrack(), ObjectTrack()
    track.deliver(ms[0], 0.0)
    plain.deliver(ms[0], 0.0)
    m = Measurement(ms[1].t, ms[1].z, R, packed, 0.04, 0.5)
    assert track.deliver(m, m.t) == "accepted"
    pred = track.model.predict_to(_in_time(ms[:1]).at(0.0), m.t)
    R_pred = triangulation_covariance(views, pred.x[:3], 0.04, 0.5)
    assert not np.allclose(R_pred, R)
    expected = track.model.update(pred, m.z, R_pred)
    assert np.allclose(track.at(m.t).x, expected.x, rtol=1e-12, atol=1e-15)
    assert np.allclose(track.at(m.t).P, expected.P, rtol=1e-10, atol=1e-15)
    # parallel views (the same camera twice) do not constrain the prediction: R itself is used
    twice = np.concatenate([views[0].packed, views[0].packed])
    plain.deliver(Measurement(m.t, m.z, R, twice, 0.04, 0.5), m.t)
    expected = plain.model.update(pred, m.z, R)
    assert np.allclose(plain.at(m.t).x, expected.x, rtol=1e-12, atol=1e-15)


def test_config_is_checked():
    with pytest.raises(PerceptionError, match=r"lost_after=0\.0"):
        TrackerConfig(lost_after=0.0)


def test_reading_is_at_measured_last_seen_and_lost_in_one_call():
    track = ObjectTrack(TrackerConfig(accel_density=0.05), prior=np.array([1.0, 0.0, 1.0]))
    state, own, measured, seen, lost = track.reading(0.0)
    assert own and state is track.at(0.0) and not measured and seen == -np.inf and lost
    for m in _measurements(10):
        track.deliver(m, m.t)
    for t in (9 / 30, 9 / 30 + 0.2, 9 / 30 + 0.6):
        state, own, measured, seen, lost = track.reading(t)
        expected = track.at(t)
        assert state.x.tobytes() == expected.x.tobytes()
        assert state.P.tobytes() == expected.P.tobytes()
        assert own == (t == 9 / 30)  # no prediction at the last capture time: the filter's own
        assert (measured, seen, lost) == (track.measured, track.last_seen, track.lost(t))
    assert ObjectTrack().reading(1.0) == (None, True, False, -np.inf, True)


def test_a_measurement_of_the_same_capture_time_goes_after_the_one_there():
    """Insertion is bisect_right's: a second measurement at the last capture time is filtered
    after the first (the in-order fast path and the search agree)."""
    ms = _measurements(5)
    twin = Measurement(ms[2].t, ms[2].z + 0.001, R)
    appended, inserted = _in_time(ms[:3]), _in_time(ms[:3])
    appended.deliver(twin, ms[2].t)  # at the end: the fast path
    for m in ms[3:]:
        appended.deliver(m, m.t)
    for m in ms[3:]:
        inserted.deliver(m, m.t)
    inserted.deliver(twin, ms[-1].t)  # in the middle: the search, after ms[2]
    assert [e.m for e in appended._entries] == [e.m for e in inserted._entries]
    assert appended.at(1.0).x.tobytes() == inserted.at(1.0).x.tobytes()
