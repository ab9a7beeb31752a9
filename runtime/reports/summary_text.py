"""The paragraph ``sotlang run`` prints at the end: what happened, in words, and where to look."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from runtime.reports.printable import printable

__all__ = ["describe"]


def describe(s: Mapping[str, Any]) -> str:
    """One paragraph from a run summary (``summary.json``), then the run directory. Every
    string from the mission (a ``fail`` reason) is printed with its control characters
    escaped (:func:`sotlang.printable.printable`)."""
    outcome = str(s.get("outcome", "?"))
    parts = [
        printable(f"{s.get('mission')}: {outcome.upper()} — {_reason(s)}."),
        f"{_times(s)}; mode {s.get('mode_label', s.get('mode'))}; "
        f"perception {s.get('perception_label', s.get('perception'))}; seed {s.get('seed')}.",
    ]
    held = s.get("held") or []
    parts.append(f"Held at the end: {', '.join(held)}." if held else "Nothing held at the end.")
    if s.get("fell"):
        parts.append("The robot fell.")
    for g in s.get("grasps") or []:
        if g.get("push_to_hold_s") is not None:
            parts.append(
                f"{g['object']} grasped by {g['gripper']} at t = {_f(g['t'])} s, "
                f"{_f(g['push_to_hold_s'])} s after {g['task']} was pushed."
            )
    for task, c in (s.get("centering_px") or {}).items():
        if c:
            parts.append(
                f"{task}: the object stayed {_f(c['median'])} px (median; p95 {_f(c['p95'])} px) "
                "from the image centre."
            )
    replay = s.get("replay")
    if replay:
        parts.append(_replay(replay))
    ticks = s.get("tick_ms") or {}
    parts.append(
        f"{s.get('ticks')} ticks, {_f(ticks.get('median'))} ms median per tick; "
        f"{s.get('events')} events."
    )
    out = s.get("out")
    text = " ".join(parts)
    warnings = s.get("warnings") or []  # runtime.analysis.run_warnings (docs/run-warnings.md)
    if warnings:
        noun = "warning" if len(warnings) == 1 else "warnings"
        lines = [f"{len(warnings)} {noun} (docs/run-warnings.md):"]
        lines += [f"  {w.get('code')}: {printable(str(w.get('message')))}" for w in warnings]
        text += "\n" + "\n".join(lines)
    return text + (f"\nRun directory: {printable(out)}" if out else "")


def _reason(s: Mapping[str, Any]) -> str:
    """The reason, the time limit named when it ended the run (it is no rule of the file)."""
    if not s.get("ended_by_time_limit"):
        return str(s.get("reason"))
    limit = f"the time limit of {_f(s.get('time_limit_s'))} s"
    source = s.get("time_limit_source", "default" if s.get("time_limit_default", True) else "run")
    if source == "default":
        return (
            f"no rule ended the mission within {limit} (the default; 'limit 60 s' in the file "
            "sets another, and a rule such as 'when time > 30 s: fail \"...\"' ends it sooner "
            "and says why)"
        )
    if source == "mission":
        return f"no rule ended the mission within {limit} (the mission's 'limit')"
    if source == "recording":
        return (
            f"no rule ended the mission within the {_f(s.get('time_limit_s'))} s of the "
            "recording it replays"
        )
    return f"no rule ended the mission within {limit} (set for this run)"


def _replay(r: Mapping[str, Any]) -> str:
    """A replay's sentence: the run replayed, and how its commands compare with the run's."""
    head = f"Replay of {printable(str(r.get('of')))}:"
    diff = r.get("first_difference")
    compared = r.get("commands_compared")
    if not compared:
        return f"{head} no command to compare: the replay ended before its first tick's."
    if diff is None:
        return (
            f"{head} the commands are the recorded run's to the bit at every one of the "
            f"{compared} ticks compared."
        )
    where = f"at tick {diff.get('tick')} (t = {_f(diff.get('t'))} s)"
    what = str(diff.get("field"))
    if "joint" in diff:
        what = f"{'the reference' if what == 'joints' else 'the rate'} of {diff['joint']}"
    text = (
        f"{head} the commands first differ from the recorded run's {where}: {what} "
        f"{diff.get('replayed')!r} against {diff.get('recorded')!r} recorded; "
        f"{r.get('ticks_differing')} of the {compared} ticks compared differ"
    )
    largest = r.get("largest_difference")
    if largest:
        text += (
            f", the joint references by up to {largest['difference']:.3g} rad "
            f"({largest['joint']}, t = {_f(largest['t'])} s)"
        )
    return text + (
        ". The robot followed the recorded run's commands, not these: the outcome and the "
        "metrics are the recorded robot's, judged by this mission's rules."
    )


def _times(s: Mapping[str, Any]) -> str:
    """Simulated time and the wall time, split so that the factor is seen to be the loop's."""
    wall, setup, loop = s.get("wall_time_s"), s.get("setup_s"), s.get("loop_s")
    record = s.get("record_s")
    if record is None and all(isinstance(x, (int, float)) for x in (wall, setup, loop)):
        record = max(0.0, wall - setup - loop)  # type: ignore[operator]
    text = f"{_f(s.get('sim_time_s'))} s simulated in {_f(wall)} s of wall time"
    if setup is None or loop is None:  # a summary from before the split
        return f"{text} (×{_f(s.get('real_time_factor'))} real time)"
    return (
        f"{text}: {_f(setup)} s setting up, {_f(loop)} s in the control loop "
        f"(×{_f(s.get('real_time_factor'))} real time), {_f(record)} s writing the run directory"
    )


def _f(x: Any) -> str:
    if isinstance(x, (int, float)):
        return f"{x:.3g}" if abs(x) < 100 else f"{x:.0f}"
    return "?"
