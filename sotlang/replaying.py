"""``sotlang replay RUN_DIR [--mission FILE] [--out DIR]``: the controller on a recorded run.

A run records its sensor stream (:mod:`runtime.engine.recording`); a replay compiles a mission
(the run's own, from the text the recording keeps, or another file), and runs it with the
recorded run as its robot (:mod:`runtime.engine.replay`): the same readings, the same images,
no simulation. With the run's own mission the commands are the run's to the bit; with another,
the replay's log shows what that mission's controller would have believed and commanded on the
very same stream, beside the recorded robot's truth, and its summary says from which tick its
commands differ. The replay writes a run directory like ``run``'s (no video or key frames: no
scene to render).
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

from sotlang import ast
from sotlang.checked import CheckedMission
from sotlang.codes import REPLAY_MISMATCH
from sotlang.diagnostics import Diagnostic, attach_source
from sotlang.errors import MissionError
from sotlang.parser import parse
from sotlang.spans import SourceSpan

__all__ = ["default_replay_dir", "replay_problems", "replay_run"]


def default_replay_dir(mission: str, root: Path = Path("runs")) -> Path:
    """``runs/<mission>-replay-<date>-<time>``, with a numeric suffix if it already exists."""
    from sotlang.execution import default_run_dir

    return default_run_dir(f"{mission}-replay", root)


def recorded_mission(
    meta: Mapping[str, Any], run_dir: Path, overrides: Mapping[str, str]
) -> tuple[CheckedMission, dict[str, str]]:
    """The run's own mission, checked from the text its recording keeps with its ``--set``
    and ``overrides`` on top; and those overrides, merged."""
    from sotlang.api import loads

    source = meta.get("mission") or {}
    text = source.get("text")
    if text is None:
        from runtime.engine.recording import RecordingError

        raise RecordingError(
            f"{run_dir}: the recording does not hold its mission's text (a run started from "
            "Python with a mission plan); give the mission with --mission FILE"
        )
    merged = {**(source.get("overrides") or {}), **overrides}
    return loads(text, str(source.get("path", "<recorded>")), merged or None), merged


def replay_problems(
    mission: CheckedMission, plan: Any, meta: Mapping[str, Any]
) -> list[Diagnostic]:
    """What the recording cannot give ``mission`` (E706), each at its statement."""
    module = parse(mission.source, mission.path).module

    def span(kind: type) -> SourceSpan:
        stmt = next((s for s in module.statements if isinstance(s, kind)), None)
        return stmt.span if stmt is not None else SourceSpan.point(mission.path)

    problems = []
    if plan.robot != meta["robot"]:
        problems.append(
            REPLAY_MISMATCH(
                span(ast.RobotStmt),
                f"the recorded run is of robot '{meta['robot']}', this mission's is '{plan.robot}'",
                help=f"replay it with a mission of 'robot {meta['robot']}'",
            )
        )
    if abs(plan.control_hz - float(meta["control_hz"])) > 1e-9 * plan.control_hz:
        problems.append(
            REPLAY_MISMATCH(
                span(ast.ControlStmt),
                f"the recording was read at {float(meta['control_hz']):g} Hz, this mission "
                f"controls at {plan.control_hz:g} Hz",
                help=f"write 'control {float(meta['control_hz']):g} Hz'",
            )
        )
    recorded = list(meta["cameras"])
    missing = [c for c in plan.cameras if c not in recorded]
    rate = float(meta["camera_hz"])
    if missing or abs(plan.camera_hz - rate) > 1e-9 * rate:
        problems.append(
            REPLAY_MISMATCH(
                span(ast.CameraStmt),
                f"the recorded run's cameras are {', '.join(recorded)} at {rate:g} Hz; this "
                f"mission asks for {', '.join(plan.cameras)} at {plan.camera_hz:g} Hz",
                help=f"write 'camera {', '.join(recorded)} at {rate:g} Hz'",
            )
        )
    if meta["perception"] == "oracle":
        objects = set(meta["objects"])
        for obj in plan.objects:
            if obj.name not in objects:
                stmt = next(
                    (
                        s
                        for s in module.statements
                        if isinstance(s, ast.ObjectStmt) and s.name.text == obj.name
                    ),
                    None,
                )
                problems.append(
                    REPLAY_MISMATCH(
                        stmt.span if stmt is not None else SourceSpan.point(mission.path),
                        f"the recorded run had no object '{obj.name}', and its oracle "
                        "perception knows only the objects it had: "
                        f"{', '.join(sorted(objects)) or 'none'}",
                        help="replay a run with camera perception, or use its objects' names",
                    )
                )
    return problems


def replay_run(
    run_dir: Path,
    mission: CheckedMission | Any | None,
    out: Any,
    solver: str | None,
    progress: bool | None,
    report: bool,
    overrides: Mapping[str, str],
) -> Mapping[str, object]:
    """:func:`sotlang.api.replay`'s work (see there)."""
    from runtime.engine.recorder import claim_run_directory
    from runtime.engine.recording import (
        RECORDING_DIR,
        Recording,
        RecordingError,
        faults_from_json,
    )
    from runtime.run_options import RunOptions
    from sotlang.api import load
    from sotlang.compiler import compile_mission
    from sotlang.execution import mission_source, run_with_progress

    recording = Recording.load(run_dir)
    meta = recording.meta
    if mission is None:
        checked, overrides = recorded_mission(meta, run_dir, overrides)
    else:
        checked = mission if isinstance(mission, CheckedMission) else load(mission, overrides)
    plan = compile_mission(checked)
    problems = replay_problems(checked, plan, meta)
    if problems:
        raise MissionError(checked.path, attach_source(problems, checked.source, checked.path))
    where = Path(out) if out is not None else default_replay_dir(checked.name)
    if (where / RECORDING_DIR / "recording.json").exists():
        same = where.resolve() == run_dir.resolve()
        raise RecordingError(
            f"--out {where}: "
            + ("the run being replayed" if same else "a recorded run's directory")
            + "; a replay would replace its files and its recording: choose another --out"
        )
    with claim_run_directory(where):
        options = RunOptions(
            out=where,
            mode=meta["mode"],
            perception=meta["perception"],
            solver=solver or meta["solver"],
            qp_solver=meta["qp_solver"],
            seed=int(meta["seed"]),
            video=False,
            frames=False,
            report=report,
            physics_dt=float(meta["physics_dt"]),
            vision_latency=float(meta["vision_latency"]),
            faults=faults_from_json(meta["faults"]),
            replay=recording,
            mission_source=mission_source(checked, overrides),
        )
        return run_with_progress(plan, options, progress, checked.name)
