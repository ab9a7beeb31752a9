"""Preview control: the gain table of DESIGN.md §6, tracking, and the preview alignment."""

from __future__ import annotations

import numpy as np
import pytest

from runtime.walking import PlanError, preview_com, preview_gains
from runtime.walking.preview import cart_table, preview_states

DT = 0.005


def _smoothed_step(duration: float = 9.0, at: float = 3.0, ramp: float = 0.1) -> np.ndarray:
    """A 1 m ZMP step at ``at`` s with a linear ``ramp`` (s), on both axes: (T, 2)."""
    t = np.arange(0.0, duration, DT)
    s = np.clip((t - at) / ramp, 0.0, 1.0)
    return np.column_stack((s, 0.5 * s))


def _rms(a: np.ndarray) -> float:
    return float(np.sqrt(np.mean(a**2)))


def test_gain_table_matches_design_reference() -> None:
    Gi, Gx, Gd = preview_gains(dt=0.005, com_height=0.814, horizon=1.6, qe=1.0, r=1e-6)
    assert Gd.shape == (320,)
    np.testing.assert_allclose(Gi, 618.70, rtol=1e-4)
    np.testing.assert_allclose(Gx, [72719.4, 21549.6, 177.01], rtol=1e-4)
    np.testing.assert_allclose(Gd[:4], [-618.70, -777.51, -952.26, -1082.3], rtol=1e-4)
    np.testing.assert_allclose(Gd[-1], -5.028, rtol=1e-4)
    assert Gd[0] == pytest.approx(-Gi, rel=1e-12)  # Kajita's sign: Gd(1) = −Gi


def test_standard_gravity_would_not_reproduce_the_table(monkeypatch: pytest.MonkeyPatch) -> None:
    """g = 9.81 reproduces §6; 9.80665 misses Gd(320) by more than 1e-4 (it is 8.5e-4 off)."""
    import runtime.walking.preview as preview

    monkeypatch.setattr(preview, "GRAVITY", 9.80665)
    Gd_std = preview_gains(0.005, 0.814, 1.6).Gd
    assert abs(Gd_std[-1] / -5.028 - 1.0) > 5e-4


def test_step_tracking_error_is_about_1_4_mm_and_grows_as_the_horizon_shrinks() -> None:
    ref = _smoothed_step()
    rms = {}
    for horizon in (0.4, 0.8, 1.2, 1.6):
        com, zmp = preview_com(ref, dt=DT, com_height=0.814, horizon=horizon)
        rms[horizon] = _rms(zmp[:, 0] - ref[:, 0])
        # the CoM ends over the final ZMP
        assert np.all(np.abs(com[-1] - ref[-1]) < 2e-3)
        assert np.all(np.abs(zmp[-1] - ref[-1]) < 2e-3)
    assert 1.2e-3 < rms[1.6] < 1.6e-3  # DESIGN.md §6: about 1.4 mm (1.40 mm measured)
    assert 12e-3 < rms[0.8] < 20e-3  # ≈ 16 mm (15.5 mm measured)
    assert rms[0.4] > rms[0.8] > rms[1.2] > rms[1.6]
    assert rms[0.8] > 5.0 * rms[1.6]


def test_gd1_multiplies_the_reference_one_step_ahead() -> None:
    """Pairing Gd(1) with p_ref(k) instead of p_ref(k+1) lags the ZMP by one sample: on a slow
    sinusoid the error grows from 0.33 mm to 1.25 mm rms, on the step from 1.40 to 9.6 mm."""
    t = np.arange(0.0, 10.0, DT)
    ref = 0.1 * np.sin(2 * np.pi * 0.5 * t)[:, None]
    _, zmp = preview_com(ref, dt=DT, com_height=0.814, horizon=1.6)
    err = (zmp - ref)[t > 3.0]
    assert _rms(err) < 0.5e-3
    # and the error has no one-sample lag: shifting the output does not reduce it
    lagged = (zmp[1:] - ref[:-1])[t[1:] > 3.0]
    assert _rms(err) < 0.5 * _rms(lagged)


def test_preview_anticipates_the_reference() -> None:
    """The CoM starts moving before the reference does (it sees 1.6 s ahead), and is at rest
    far before it."""
    ref = _smoothed_step(duration=6.0, at=3.0)
    x, _ = preview_states(ref, dt=DT, com_height=0.814, horizon=1.6)
    t = np.arange(ref.shape[0]) * DT
    assert np.all(np.abs(x[t < 1.0, 0, 0]) < 1e-4)
    assert abs(x[np.searchsorted(t, 2.95), 0, 0]) > 0.05


def test_reference_is_padded_with_its_last_value() -> None:
    ref = _smoothed_step(duration=3.2, at=3.0)  # ends 0.1 s after the ramp
    com, zmp = preview_com(ref, dt=DT, com_height=0.814, horizon=1.6)
    longer = np.vstack((ref, np.repeat(ref[-1:], 400, axis=0)))
    com_l, zmp_l = preview_com(longer, dt=DT, com_height=0.814, horizon=1.6)
    np.testing.assert_allclose(com, com_l[: ref.shape[0]], atol=1e-12)
    np.testing.assert_allclose(zmp, zmp_l[: ref.shape[0]], atol=1e-12)


def test_model_zmp_is_the_cart_table_output() -> None:
    ref = _smoothed_step(duration=5.0)
    x, zmp = preview_states(ref, dt=DT, com_height=0.9, horizon=1.6)
    _, _, C = cart_table(DT, 0.9)
    np.testing.assert_allclose(zmp, np.einsum("i,tid->td", C, x), atol=1e-12)
    # integrating the jerk-driven states: ċ is the derivative of c
    np.testing.assert_allclose(
        np.diff(x[:, 0, 0]) / DT,
        x[:-1, 1, 0] + x[:-1, 2, 0] * DT / 2 + np.diff(x[:, 2, 0]) * DT / 6,
        atol=1e-9,
    )


@pytest.mark.parametrize(
    ("kwargs", "word"),
    [({"dt": 0.0}, "dt"), ({"com_height": -1.0}, "com_height"), ({"horizon": 0.001}, "horizon")],
)
def test_bad_parameters_raise_plan_errors(kwargs: dict[str, float], word: str) -> None:
    with pytest.raises(PlanError, match=word):
        preview_gains(**kwargs)


def test_bad_reference_shape_raises() -> None:
    with pytest.raises(PlanError, match="shape"):
        preview_com(np.zeros((0, 2)))
