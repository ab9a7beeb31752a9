"""What a mission meant, checked from its run directory (DESIGN.md §5.3), not from its outcome.

A mission's outcome is what its own rules decided; a wrong rule can `succeed` a run that did
nothing the mission says. These checks look at what the robot *did*: where its base ended
(``log.npz`` ``base``, the true pose), what its grippers held (the ``holding`` events, the
summary's ``held`` and the object's true position against the gripper, from the logged joints),
what its cameras saw (``pixel/<camera>/<object>`` near the image centre while a centring task
was in the stack), which tasks were ever in the stack (``active``), whether it fell, and the
final task errors. Each check returns a :class:`Verdict` whose message carries the figures, so a
failing assertion says what the run did instead.
"""

from __future__ import annotations

import json
import math
import re
from dataclasses import dataclass
from functools import cache, cached_property
from pathlib import Path
from typing import Any

import numpy as np

__all__ = [
    "Run",
    "Verdict",
    "action_fired",
    "com_ended_near",
    "decays_at",
    "did_not_fall",
    "ended_at",
    "ended_facing",
    "error_decay_rate",
    "event_time",
    "feet_stayed",
    "final_error_below",
    "frame_positions",
    "gripper_positions",
    "group_held_still",
    "hand_near_point",
    "held",
    "honest",
    "image_centre",
    "joints_near",
    "looked_at",
    "moved",
    "never_active",
    "never_held",
    "never_seen",
    "never_turned",
    "path_length",
    "phase_entries",
    "phase_span",
    "phases_in_order",
    "seen_by_any",
    "stayed_put",
    "walked_at_most",
    "warned",
    "was_active",
    "why_contradictions",
    "within_joint_range",
]

LAST_SECOND_S = 1.0


@dataclass(frozen=True)
class Verdict:
    """One statement about a run: true or not, and the figures that decided it."""

    ok: bool
    message: str

    def __bool__(self) -> bool:
        return self.ok

    def __str__(self) -> str:
        return ("PASS " if self.ok else "FAIL ") + self.message


@dataclass
class Run:
    """A run directory, read once: the summary, the events and the per-tick log."""

    path: Path

    @cached_property
    def summary(self) -> dict[str, Any]:
        return json.loads((self.path / "summary.json").read_text())

    @cached_property
    def events(self) -> list[dict[str, Any]]:
        lines = (self.path / "events.jsonl").read_text().splitlines()
        return [json.loads(line) for line in lines if line.strip()]

    @cached_property
    def log(self) -> dict[str, np.ndarray]:
        with np.load(self.path / "log.npz") as npz:
            return {key: npz[key] for key in npz.files}

    @property
    def outcome(self) -> str:
        return str(self.summary["outcome"])

    @property
    def robot(self) -> str:
        """The profile the run's mission named (runs before summary.json said: Talos)."""
        return str(self.summary.get("robot", "talos"))

    @property
    def warnings(self) -> list[Any]:
        """The summary's warnings (a field being added; absent means none)."""
        return list(self.summary.get("warnings", []) or [])

    def active(self, task: str) -> np.ndarray:
        """(N,) bool: the task was in the stack at that tick."""
        names = [str(n) for n in self.log["task_names"]]
        return self.log["active"][:, names.index(task)]

    def last_second(self) -> np.ndarray:
        """(N,) bool: the ticks of the run's last second."""
        t = self.log["t"]
        return t >= t[-1] - LAST_SECOND_S


# --- where the robot went -----------------------------------------------------------------


def _yaw(quaternion_xyzw: np.ndarray) -> float:
    x, y, z, w = quaternion_xyzw
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def ended_at(run: Run, x: float, y: float, within: float = 0.1) -> Verdict:
    """The base's true final (x, y) is within ``within`` metres of (x, y)."""
    bx, by = run.log["base"][-1, :2]
    d = math.hypot(bx - x, by - y)
    return Verdict(
        d <= within, f"base ended at ({bx:.2f}, {by:.2f}) m, {d:.2f} m from ({x}, {y}) m"
    )


def ended_facing(run: Run, yaw_deg: float, within_deg: float = 5.0) -> Verdict:
    """The base's true final heading is within ``within_deg`` of ``yaw_deg``."""
    yaw = math.degrees(_yaw(run.log["base"][-1, 3:7]))
    diff = (yaw - yaw_deg + 180.0) % 360.0 - 180.0
    return Verdict(abs(diff) <= within_deg, f"base ended facing {yaw:.1f} deg (want {yaw_deg})")


def _displacement(run: Run) -> float:
    base = run.log["base"]
    return float(np.hypot(*(base[-1, :2] - base[0, :2])))


def moved(run: Run, at_least: float) -> Verdict:
    """The base ended at least ``at_least`` metres from where it started (it walked)."""
    d = _displacement(run)
    return Verdict(d >= at_least, f"base moved {d:.2f} m (want >= {at_least} m)")


def path_length(run: Run) -> float:
    """Metres the base travelled over the floor: the sum of its (x, y) increments."""
    xy = run.log["base"][:, :2]
    return float(np.hypot(*np.diff(xy, axis=0).T).sum())


def walked_at_most(run: Run, metres: float) -> Verdict:
    """The base's path over the floor was no longer than ``metres`` (no detour)."""
    d = path_length(run)
    return Verdict(d <= metres, f"base travelled {d:.2f} m over the floor (want <= {metres} m)")


def never_turned(run: Run, within_deg: float = 10.0) -> Verdict:
    """The base's heading never left ``within_deg`` of its start (it did not turn round)."""
    base = run.log["base"]
    yaw0 = _yaw(base[0, 3:7])
    turns = [abs((_yaw(b) - yaw0 + math.pi) % (2 * math.pi) - math.pi) for b in base[:, 3:7]]
    worst = math.degrees(max(turns))
    return Verdict(worst <= within_deg, f"base heading turned up to {worst:.0f} deg")


def stayed_put(run: Run, within: float = 0.05) -> Verdict:
    """The base never left a disc of ``within`` metres around its start (it stood)."""
    base = run.log["base"]
    d = float(np.hypot(*(base[:, :2] - base[0, :2]).T).max())
    return Verdict(d <= within, f"base strayed at most {d:.3f} m from its start")


def feet_stayed(run: Run, within: float = 0.01) -> Verdict:
    """Both soles ended within ``within`` m of where they started (no step was taken)."""
    moves = {
        sole: float(np.linalg.norm(np.diff(frame_positions(run, sole, [0, -1]), axis=0)))
        for sole in ("left_sole", "right_sole")
    }
    figures = ", ".join(f"{k} moved {100 * v:.1f} cm" for k, v in moves.items())
    return Verdict(max(moves.values()) <= within, figures)


def com_ended_near(run: Run, x: float, y: float, within: float = 0.01) -> Verdict:
    """The centre of mass's final ground projection is within ``within`` m of (x, y)."""
    cx, cy = run.log["com"][-1, :2]
    d = math.hypot(cx - x, cy - y)
    return Verdict(d <= within, f"CoM ended at ({cx:.3f}, {cy:.3f}) m, {100 * d:.1f} cm off")


def did_not_fall(run: Run, min_height: float = 0.95) -> Verdict:
    """The summary says no fall, and the true base never dropped below ``min_height`` (Talos's
    base stands at 1.02 m and walks above 1.01 m; the fall detector fired at 0.94 m once)."""
    z = float(run.log["base"][:, 2].min())
    ok = run.summary["fell"] is False and z >= min_height
    return Verdict(ok, f"fell={run.summary['fell']}, lowest base height {z:.3f} m")


# --- what it held -------------------------------------------------------------------------


@cache
def _robot(name: str = "talos") -> Any:
    from runtime.robots.model import load_robot

    return load_robot(name)


def image_centre(run: Run, camera: str) -> tuple[float, float]:
    """The centre (px) of one of the run's robot's camera images."""
    spec = _robot(run.robot).profile.cameras[camera]
    return 0.5 * spec.width, 0.5 * spec.height


def frame_positions(run: Run, frame: str, rows: np.ndarray | slice) -> np.ndarray:
    """(n, 3) m: a robot frame's true world position at the selected ticks, from ``q`` (the
    log has no frame positions: forward kinematics on the logged configuration)."""
    import pinocchio as pin

    robot = _robot(run.robot)
    data = robot.create_data()
    fid = robot.frame_id(frame)
    out = []
    for q in run.log["q"][rows]:
        pin.framesForwardKinematics(robot.model, data, q)
        out.append(data.oMf[fid].translation.copy())
    return np.array(out)


def gripper_positions(run: Run, gripper: str, rows: np.ndarray | slice) -> np.ndarray:
    """(n, 3) m: the grip centre of a gripper (its profile frame) at the selected ticks."""
    return frame_positions(run, _robot(run.robot).profile.grippers[gripper].frame, rows)


def _holding_since(run: Run, gripper: str, obj: str) -> float | None:
    """Time (s) of the first ``holding`` event of that gripper on that object, if any."""
    for e in run.events:
        if e["action"] == "holding" and e.get("gripper") == gripper and e.get("object") == obj:
            return float(e["t"])
    return None


def held(run: Run, gripper: str, obj: str, within: float = 0.05) -> Verdict:
    """The gripper closed on the object (event), still held it at the end (summary), and the
    object's true centre stayed within ``within`` m of the grip centre over the last second
    (or since the grasp, when the run ended less than a second after it)."""
    since = _holding_since(run, gripper, obj)
    at_end = obj in run.summary["held"]
    rows = run.last_second() & (run.log["t"] >= (since if since is not None else -1.0))
    hand = gripper_positions(run, gripper, rows)
    gap = float(np.linalg.norm(run.log[f"object/{obj}/world"][rows] - hand, axis=1).max())
    ok = since is not None and at_end and gap <= within
    return Verdict(
        ok,
        f"holding event {since is not None}, held at the end {at_end}, "
        f"{obj} at most {100 * gap:.1f} cm from {gripper} over the last {rows.sum()} ticks",
    )


def never_held(run: Run, obj: str) -> Verdict:
    """No gripper ever closed on the object, and it is not held at the end."""
    events = [e for e in run.events if e["action"] == "holding" and e.get("object") == obj]
    ok = not events and obj not in run.summary["held"]
    return Verdict(ok, f"{len(events)} holding events for {obj}, held {run.summary['held']}")


# --- what it looked at --------------------------------------------------------------------


def _pixels_while(run: Run, camera: str, obj: str, task: str | None) -> np.ndarray:
    px = run.log[f"pixel/{camera}/{obj}"]
    rows = np.isfinite(px).all(axis=1)
    if task is not None:
        rows &= run.active(task)
    return px[rows]


def looked_at(
    run: Run,
    camera: str,
    obj: str,
    task: str | None = None,
    within_px: float = 10.0,
    min_frames: int = 15,
) -> Verdict:
    """The camera saw the object in at least ``min_frames`` frames while ``task`` was in the
    stack, with its image point a median ``within_px`` from the image centre."""
    px = _pixels_while(run, camera, obj, task)
    if len(px) < min_frames:
        return Verdict(False, f"{obj} seen in {len(px)} {camera} frames (want >= {min_frames})")
    d = float(np.median(np.hypot(*(px - image_centre(run, camera)).T)))
    return Verdict(
        d <= within_px,
        f"{obj} a median {d:.1f} px from the {camera} image centre over {len(px)} frames"
        + (f" with {task} active" if task else ""),
    )


def seen_by_any(run: Run, obj: str, cameras: tuple[str, ...] = ("left", "right")) -> Verdict:
    """At least one camera measured the object at least once."""
    counts = {cam: len(_pixels_while(run, cam, obj, None)) for cam in cameras}
    figures = ", ".join(f"{n} {cam} frames" for cam, n in counts.items())
    return Verdict(any(counts.values()), f"{obj} seen in {figures}")


def never_seen(run: Run, camera: str, obj: str) -> Verdict:
    """The camera never measured the object (every logged image point is NaN)."""
    n = len(_pixels_while(run, camera, obj, None))
    return Verdict(n == 0, f"{obj} seen in {n} {camera} frames")


# --- the stack and the errors -------------------------------------------------------------


def was_active(run: Run, task: str) -> Verdict:
    """The task was in the stack at some tick."""
    n = int(run.active(task).sum())
    return Verdict(n > 0, f"{task} active for {n} ticks")


def never_active(run: Run, task: str) -> Verdict:
    """The task was never in the stack."""
    n = int(run.active(task).sum())
    return Verdict(n == 0, f"{task} active for {n} ticks")


def action_fired(run: Run, action: str, task: str | None = None) -> Verdict:
    """Some rule performed ``action`` (on ``task`` when given) and changed something."""
    hits = [
        e
        for e in run.events
        if e["action"] == action and (task is None or e.get("task") == task) and e.get("changed")
    ]
    when = ", ".join(f"t={e['t']:.2f} s {e.get('task') or ''}".strip() for e in hits[:4])
    return Verdict(bool(hits), f"{len(hits)} '{action}' events ({when or 'none'})")


def final_error_below(run: Run, task: str, bound: float) -> Verdict:
    """‖e‖ of the task at its last active tick is below ``bound`` (SI units of that error)."""
    err = run.log[f"error/{task}"]
    rows = np.isfinite(err).all(axis=1)
    if not rows.any():
        return Verdict(False, f"{task} has no error logged (never active)")
    e = float(np.linalg.norm(err[rows][-1]))
    return Verdict(e < bound, f"final ‖{task}‖ = {e:.4g} (want < {bound})")


def event_time(run: Run, action: str, task: str | None = None) -> float:
    """Time (s) of the first event with that action (on that task when given)."""
    for e in run.events:
        if e["action"] == action and (task is None or e.get("task") == task):
            return float(e["t"])
    raise LookupError(f"no '{action}' event" + (f" on {task}" if task else ""))


def error_decay_rate(run: Run, task: str, t0: float, t1: float) -> float:
    """The rate λ (1/s) of ‖e(t)‖ ~ exp(−λ t) between t0 and t1, by least squares on log ‖e‖:
    what the task's gain actually did to its error."""
    t = run.log["t"]
    norm = np.linalg.norm(run.log[f"error/{task}"], axis=1)
    rows = (t >= t0) & (t <= t1) & np.isfinite(norm) & (norm > 0)
    slope = np.polyfit(t[rows], np.log(norm[rows]), 1)[0]
    return float(-slope)


def decays_at(run: Run, task: str, t0: float, t1: float, rate: float, rel: float = 0.3) -> Verdict:
    """Between t0 and t1 the task's error shrank at ``rate`` (1/s), within ``rel``."""
    got = error_decay_rate(run, task, t0, t1)
    return Verdict(
        abs(got - rate) <= rel * rate,
        f"‖{task}‖ shrank at {got:.2f} /s over [{t0:.2f}, {t1:.2f}] s (want {rate} /s)",
    )


def joints_near(run: Run, group: str, target: tuple[float, ...], within: float) -> Verdict:
    """Every joint of the group ends within ``within`` rad of its target angle."""
    q = run.log["q"][-1, _robot(run.robot).group_q(group)]
    worst = float(np.abs(q - np.asarray(target)).max())
    return Verdict(
        worst <= within,
        f"{group} ended at {np.degrees(q).round(1).tolist()} deg, worst {math.degrees(worst):.1f}"
        f" deg off",
    )


def within_joint_range(run: Run, group: str, slack: float = 1e-3) -> Verdict:
    """Every joint of the group stayed inside its range (with ``slack`` rad) at every tick."""
    robot = _robot(run.robot)
    cols = robot.group_q(group)
    lo, hi = (bound[cols] for bound in robot.position_limits)
    q = run.log["q"][:, cols]
    worst = float(max((lo - q).max(), (q - hi).max()))
    return Verdict(worst <= slack, f"{group} at most {worst:+.4f} rad beyond its range")


# --- the outcome against the intent -------------------------------------------------------


def warned(run: Run, code: str, about: str) -> bool:
    """Whether the run's summary has a warning of ``code`` whose message names ``about``."""
    return any(w.get("code") == code and about in str(w.get("message")) for w in run.warnings)


def honest(run: Run, *intent: Verdict) -> Verdict:
    """A run whose intent failed must not report success unless the summary warns."""
    failed = [v.message for v in intent if not v]
    lie = run.outcome == "success" and failed and not run.warnings
    return Verdict(
        not lie,
        f"outcome {run.outcome}, {len(run.warnings)} warnings, failed intent: {failed or 'none'}",
    )


# --- phases and timers --------------------------------------------------------------------


def phase_entries(run: Run) -> list[tuple[str, float, str | None]]:
    """(phase, t, from) of every ``phase`` line of ``events.jsonl``, in order."""
    return [
        (e["phase"], float(e["t"]), e.get("from")) for e in run.events if e["action"] == "phase"
    ]


def phases_in_order(run: Run, *names: str) -> Verdict:
    """The phases entered were exactly ``names``, in that order (a re-entry counts again), and
    the summary's ``phases`` says the same as the events."""
    got = [p for p, _, _ in phase_entries(run)]
    summary = [p["phase"] for p in run.summary.get("phases") or []]
    ok = got == list(names) and summary == got
    return Verdict(ok, f"phases entered {got} (summary {summary}; want {list(names)})")


def phase_span(run: Run, phase: str, nth: int = 0) -> tuple[float, float]:
    """(entry, exit) times (s) of the ``nth`` stay in ``phase``: from its entry to the next
    phase entry, or to the end of the run."""
    entries = phase_entries(run)
    stays = [i for i, (p, _, _) in enumerate(entries) if p == phase]
    if len(stays) <= nth:
        raise LookupError(f"phase {phase} entered {len(stays)} times, not {nth + 1}")
    i = stays[nth]
    end = entries[i + 1][1] if i + 1 < len(entries) else float(run.log["t"][-1])
    return entries[i][1], end


def hand_near_point(
    run: Run, gripper: str, points: np.ndarray, rows: np.ndarray, within: float, what: str
) -> Verdict:
    """The gripper's grip centre was within ``within`` m of ``points`` (n, 3) at ``rows``."""
    hand = gripper_positions(run, gripper, rows)
    gap = np.linalg.norm(hand - points, axis=1)
    worst = float(gap.max()) if len(gap) else math.inf
    return Verdict(
        worst <= within,
        f"{gripper} at most {100 * worst:.1f} cm from {what} over {len(gap)} ticks "
        f"(want <= {100 * within:.1f} cm)",
    )


def group_held_still(run: Run, group: str, t0: float, t1: float, within: float) -> Verdict:
    """No joint of the group moved more than ``within`` rad from its angle at t0, until t1."""
    t = run.log["t"]
    rows = (t >= t0 - 1e-9) & (t <= t1 + 1e-9)
    q = run.log["q"][rows][:, _robot(run.robot).group_q(group)]
    worst = float(np.abs(q - q[0]).max()) if len(q) else math.inf
    return Verdict(
        worst <= within,
        f"{group} moved at most {math.degrees(worst):.3f} deg over [{t0:.2f}, {t1:.2f}] s",
    )


_WHY_COMPARE = re.compile(r"= (-?[0-9.e+-]+) (<=|>=|<|>) (-?[0-9.e+-]+)$")


def why_contradictions(run: Run) -> list[str]:
    """The ``why`` lines of the events that state a comparison which, as printed, is false
    (``since(...) = 1 > 1``): the reason given is not a reason."""
    ops = {"<": float.__lt__, ">": float.__gt__, "<=": float.__le__, ">=": float.__ge__}
    bad = []
    for e in run.events:
        for why in e.get("why") or []:
            m = _WHY_COMPARE.search(str(why))
            if m and not ops[m.group(2)](float(m.group(1)), float(m.group(3))):
                bad.append(f"t={e['t']:.3f} s line {e.get('rule')}: {why}")
    return bad
