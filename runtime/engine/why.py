"""The facts behind a signal's value, for the *why* of a rule that fires (``events.jsonl``).

A comparison shows its value and threshold (``distance(right_shoulder, ball) = 0.497 < 0.52``);
a predicate alone would show only ``approaching_limit(neck, 0.2) is true``, which says nothing
a reader can check. So each signal has an explainer here (a registry, by signal name), called
only when a rule fires (never on an ordinary tick), that reads the same tick's state the value
was computed from and says what made it so: the joint, its position, the prediction q + q̇·T
and the threshold it crosses; the object's distance from the gripper; the camera's pixel; the
plan's length; the stack. Joint positions are shown in degrees (the joint limits are angles,
:class:`runtime.limits.joint_limits.JointLimits`), lengths in m.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from runtime.engine.world import EngineWorld

__all__ = ["EXPLAINERS", "explain"]

Explainer = Callable[["EngineWorld", tuple, object], str | None]


def _deg(rad: float) -> str:
    return f"{math.degrees(rad):.2f} deg"


def _limit(w: EngineWorld, args: tuple, value: object) -> str | None:
    group, within = str(args[0]), float(args[1])
    margin = float(args[2]) if len(args) > 2 else None
    limits = w.limits if margin is None else w.limits.with_margin(margin)
    columns = w.group_columns(group)
    watch = limits.watch(w.q_controlled, w.qdot, columns)
    names = [limits.names[c] for c in np.asarray(columns).tolist()]
    rho = limits.rho
    hits = watch.hits(within)
    if hits:
        parts = []
        for i, predicted, threshold in hits:
            side = "upper" if threshold == watch.high[i] else "lower"
            now = watch.now[i]
            parts.append(
                f"{names[i]} at {_deg(now)}, q + q̇·T = {_deg(predicted)} at T = {within:g} s, "
                f"beyond its {side} threshold {_deg(threshold)} (margin {rho:g})"
            )
        return "; ".join(parts)
    if not names:
        return None
    room = [
        (min(now - low, high - now, pred - low, high - pred), i, pred)
        for i, (now, rate, low, high) in enumerate(
            zip(watch.now, watch.rates, watch.low, watch.high, strict=True)
        )
        for pred in (now + within * rate,)
    ]
    _, i, pred = min(room)
    return (
        f"every joint stays inside its thresholds at margin {rho:g}; the nearest, {names[i]}, "
        f"at {_deg(watch.now[i])}, q + q̇·T = {_deg(pred)} at T = {within:g} s, within "
        f"[{_deg(watch.low[i])}, {_deg(watch.high[i])}]"
    )


def _holding(w: EngineWorld, args: tuple, value: object) -> str | None:
    gripper, obj = str(args[0]), str(args[1])
    try:
        d = w.distance(gripper, obj)
    except Exception:  # a gripper with no frame of that name: nothing more to say
        return None
    held = "closed on" if value else "not closed on"
    return f"{gripper} is {held} {obj}, whose estimate is {d:.3f} m from the gripper's frame"


def _visible(w: EngineWorld, args: tuple, value: object) -> str | None:
    obj, camera = str(args[0]), str(args[1])
    est = w.estimates.get(obj)
    if est is None:
        return None
    when = f"the frame captured at t = {est.frame_t:.3f} s" if math.isfinite(est.frame_t) else None
    if when is None:
        return f"camera {camera} has delivered no frame yet"
    px = est.pixels.get(camera)
    if value and px is not None:
        return f"{obj} at pixel ({px[0]:.0f}, {px[1]:.0f}) of camera {camera} in {when}"
    last = f"; last seen at t = {est.last_seen:.3f} s" if math.isfinite(est.last_seen) else ""
    return f"{obj} is not in {when} of camera {camera}{last}"


def _finished(w: EngineWorld, args: tuple, value: object) -> str | None:
    duration = w.gait.duration(str(args[0])) if w.gait is not None else None
    if duration is None:
        return None
    return f"the plan lasts {float(duration):.3f} s from its push (last step done, at rest)"


def _active(w: EngineWorld, args: tuple, value: object) -> str | None:
    stack = " > ".join(w.stack) or "empty"
    return f"the stack is {stack}"


def _norm(w: EngineWorld, args: tuple, value: object) -> str | None:
    e = w.error(str(args[0]))
    shown = ", ".join(f"{x:.4g}" for x in np.asarray(e).tolist())
    return f"e = ({shown})"


#: Signal name -> what made its value, in words (a signal not listed says nothing more).
EXPLAINERS: Mapping[str, Explainer] = {
    "approaching_limit": _limit,
    "holding": _holding,
    "visible": _visible,
    "finished": _finished,
    "active": _active,
    "norm": _norm,
}


def explain(w: EngineWorld, name: str, args: tuple, value: object) -> str | None:
    """The facts behind ``name(*args) = value`` on this tick, or None."""
    explainer = EXPLAINERS.get(name)
    return explainer(w, args, value) if explainer is not None else None
