"""One object's track: the Kalman filter plus gating, re-initialisation and late measurements.

A measurement is the triangulated world position of the object at the frame's **capture** time
t_c; it reaches the filter later, at t_c + latency. The track keeps the last ``history`` seconds
of measurements with the filter state after each, so that a late (or out-of-order) measurement is
inserted at its capture time and the filter re-run from the state just before it over every later
measurement ("re-filtering", the exact solution for out-of-sequence measurements; Bar-Shalom,
*Update with out-of-sequence measurements in tracking: exact solution*, IEEE TAES 2002, discusses
it and its cheaper approximations). With a constant latency the measurements come in order and the
re-run is one prediction and one update; the estimate at the control time t is then the prediction
from the last capture time to t, so latency widens the covariance instead of biasing the mean by
v·latency.

Each measurement is, against the prediction at its capture time:

- **init** — the first one (or the first after the object has been lost for more than
  ``lost_after`` seconds): the state restarts at z with covariance R and velocity 0 ± σ_v;
- **gated** — d² = νᵀS⁻¹ν above ``gate_d2`` (χ²₃; 16.27 is the 99.9 % quantile): an outlier,
  ignored;
- **reinit** — the ``max_rejections``-th gated one in a row: the object really moved (a hand, a
  grasp), restart on it;
- **accepted** — a Kalman update.

The default acceleration density q = 0.01 m²/s³ fits a ball a hand moves at a few cm/s and turns
within a second or so (q ≈ a²·τ with a ≈ 5 cm/s², τ ≈ 1 s, with margin for grasp motions and
camera-pose errors). On the rendered walking test (2 cm/s drift, 1.3–1.9 m) the median error was
1.3 / 1.6 / 2.1 mm for q = 0.002 / 0.01 / 0.05, and 4.7 / 5.5 / 5.5 cm with 2 px of pixel noise.
"""

from __future__ import annotations

import bisect
from dataclasses import dataclass, field

import numpy as np

from runtime.perception.errors import PerceptionError
from runtime.perception.kalman import ConstantVelocityModel, GaussianState
from runtime.perception.kalman_kernel import track_delivery

__all__ = ["OUTCOMES", "Measurement", "ObjectTrack", "TrackerConfig"]

OUTCOMES = ("init", "accepted", "gated", "reinit", "too_late")


@dataclass(frozen=True)
class TrackerConfig:
    """Parameters of the filter and of the track's bookkeeping (SI units)."""

    accel_density: float = 0.01  # q, m²/s³ (see the module docstring)
    gate_d2: float = 16.27  # χ²₃ 99.9 %
    max_rejections: int = 3
    lost_after: float = 0.5  # s without an accepted measurement
    history: float = 1.0  # s of measurements kept for late arrivals (≥ the latency)
    velocity_sigma: float = 0.3  # m/s, initial velocity standard deviation
    # τ of the velocity (kalman.py): a coasting track settles instead of extrapolating; None:
    # constant velocity. 0.3 s: a stationary speed √(qτ/2) ≈ 4 cm/s per axis at q = 0.01.
    velocity_time_constant: float | None = 0.3
    prior_sigma: float = 0.2  # m, standard deviation of a prior position

    def __post_init__(self) -> None:
        checks = {
            "accel_density": self.accel_density > 0.0,
            "gate_d2": self.gate_d2 > 0.0,
            "max_rejections": self.max_rejections >= 1,
            "lost_after": self.lost_after > 0.0,
            "history": self.history >= 0.0,
            "velocity_sigma": self.velocity_sigma > 0.0,
            "prior_sigma": self.prior_sigma > 0.0,
        }
        bad = [f"{k}={getattr(self, k)!r}" for k, ok in checks.items() if not ok]
        if bad:
            raise PerceptionError(
                f"tracker: invalid {', '.join(bad)}; expected positive values "
                "(history ≥ 0, max_rejections ≥ 1)"
            )


@dataclass(frozen=True)
class Measurement:
    """Object position z (3,) (world, m) with covariance R (3, 3), captured at ``t`` (s).

    ``views``, when given, are the views z was triangulated from, packed (15n,)
    (:attr:`runtime.perception.pinhole.CameraView.packed`), with the object's ``radius`` (m)
    and the pixel ``sigma_px``: the track then evaluates the triangulation covariance at its
    prediction instead (see :func:`runtime.perception.stereo.triangulation_covariance`), R
    being kept for a (re)start and for a prediction where the views do not constrain it.
    """

    t: float
    z: np.ndarray
    R: np.ndarray
    views: np.ndarray | None = None
    radius: float = 0.0
    sigma_px: float = 0.0


_NO_VIEWS = np.empty(0)  # a measurement's views when it has none (the kernel's signature)


@dataclass(frozen=True)
class _State:
    """What the replay needs to restart from."""

    filter: GaussianState | None
    measured: bool = False  # started from a measurement (not only a prior)
    last_seen: float = -np.inf  # capture time of the last accepted measurement
    rejections: int = 0


@dataclass(frozen=True)
class _Entry:
    m: Measurement
    after: _State
    outcome: str


@dataclass
class ObjectTrack:
    """A track; feed it with :meth:`deliver` and read it at the control time with :meth:`at`."""

    config: TrackerConfig = field(default_factory=TrackerConfig)
    prior: np.ndarray | None = None  # (3,) m, world; used until the first measurement
    t0: float = 0.0

    def __post_init__(self) -> None:
        self.model = ConstantVelocityModel(
            self.config.accel_density, self.config.velocity_time_constant
        )
        start = None
        if self.prior is not None:
            P = np.diag([self.config.prior_sigma**2] * 3 + [self.config.velocity_sigma**2] * 3)
            x = np.concatenate([np.asarray(self.prior, dtype=float), np.zeros(3)])
            start = GaussianState(self.t0, x, P)
        self._base = _State(start)
        self._base_t = self.t0
        self._entries: list[_Entry] = []
        self._finalised = dict.fromkeys(OUTCOMES, 0)

    # --- reading -------------------------------------------------------------------------
    @property
    def _last(self) -> _State:
        return self._entries[-1].after if self._entries else self._base

    def at(self, t: float) -> GaussianState | None:
        """The estimate predicted to time ``t`` (s) (None before any measurement or prior)."""
        s = (self._entries[-1].after if self._entries else self._base).filter
        if s is None:
            return None
        return self.model.predict(s, max(t, s.t) - s.t)

    def reading(self, t: float) -> tuple[GaussianState | None, bool, bool, float, bool]:
        """(:meth:`at` t, whether that state is the filter's own (not a new prediction: copy
        before handing it out), :attr:`measured`, :attr:`last_seen`, :meth:`lost` at t): what
        an estimate reads, in one call."""
        last = self._entries[-1].after if self._entries else self._base
        s = last.filter
        state = None if s is None else self.model.predict(s, max(t, s.t) - s.t)
        seen = last.last_seen
        lost = t - seen > self.config.lost_after
        return state, state is s, last.measured, seen, lost

    @property
    def measured(self) -> bool:
        return self._last.measured

    @property
    def last_seen(self) -> float:
        return self._last.last_seen

    def lost(self, t: float) -> bool:
        return t - self._last.last_seen > self.config.lost_after

    def counts(self) -> dict[str, int]:
        """How many measurements ended in each outcome (see :data:`OUTCOMES`)."""
        out = dict(self._finalised)
        for e in self._entries:
            out[e.outcome] += 1
        return out

    # --- feeding -------------------------------------------------------------------------
    def deliver(self, m: Measurement, now: float) -> str:
        """Insert measurement ``m`` (captured at m.t ≤ now) and re-run the filter after it."""
        self._prune(now)
        if m.t < self._base_t:
            self._finalised["too_late"] += 1
            return "too_late"
        entries = self._entries
        if not entries or m.t >= entries[-1].m.t:  # in order (a constant latency): at the end
            i = len(entries)
        else:
            i = bisect.bisect_right([e.m.t for e in entries], m.t)
        state = self._entries[i - 1].after if i > 0 else self._base
        tail = [m] + [e.m for e in self._entries[i:]]
        del self._entries[i:]
        for mm in tail:
            entry = self._apply(state, mm)
            self._entries.append(entry)
            state = entry.after
        return self._entries[i].outcome

    def _apply(self, s: _State, m: Measurement) -> _Entry:
        c = self.config
        if s.filter is None or not s.measured or m.t - s.last_seen > c.lost_after:
            return self._restart(m, "init")
        f = s.filter
        dt = m.t - f.t
        if dt < 0.0:
            raise PerceptionError(f"Kalman filter: cannot predict backwards (dt = {dt!r} s)")
        # the prediction to m.t, R at it and the gated update in one compiled call
        out = track_delivery(
            f.x,
            f.P,
            self.model.matrices(dt)[2],
            _NO_VIEWS if m.views is None else m.views,
            np.ascontiguousarray(m.z, dtype=float),
            np.ascontiguousarray(m.R, dtype=float),
            m.radius,
            m.sigma_px,
            c.gate_d2,
        )
        if out[0] > c.gate_d2:  # d² above the gate
            if s.rejections + 1 >= c.max_rejections:
                return self._restart(m, "reinit")
            pred = GaussianState(m.t, out[1:7], out[7:43].reshape(6, 6))
            return _Entry(m, _State(pred, True, s.last_seen, s.rejections + 1), "gated")
        post = GaussianState(m.t, out[43:49], out[49:].reshape(6, 6))
        return _Entry(m, _State(post, True, m.t, 0), "accepted")

    def _restart(self, m: Measurement, outcome: str) -> _Entry:
        s = self.model.initial(m.t, m.z, m.R, self.config.velocity_sigma)
        return _Entry(m, _State(s, True, m.t, 0), outcome)

    def restart(self, state: GaussianState, last_seen: float) -> None:
        """Start again from ``state`` (a held object released): what came before is final."""
        for e in self._entries:
            self._finalised[e.outcome] += 1
        self._entries.clear()
        self._base, self._base_t = _State(state, True, last_seen), state.t

    def _prune(self, now: float) -> None:
        """Fold entries older than now − history into the base state."""
        cutoff = now - self.config.history
        k = 0
        while k < len(self._entries) - 1 and self._entries[k].m.t < cutoff:
            k += 1
        for e in self._entries[:k]:
            self._finalised[e.outcome] += 1
            self._base, self._base_t = e.after, e.m.t
        del self._entries[:k]
