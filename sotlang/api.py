"""The Python API (DESIGN.md §5.2).

>>> import sotlang
>>> diags = sotlang.lint_text(text, path="<string>")  # any str: diagnostics, never raises
>>> mission = sotlang.load("missions/grasp_while_walking.sot", overrides={"d_max": "0.7 m"})
>>> summary = sotlang.run(mission, out="runs/x", mode="dynamic", perception="camera")

``load`` raises :class:`~sotlang.errors.MissionError` (with ``.diagnostics``) when the mission
has errors; warnings do not stop it.
"""

from __future__ import annotations

import dataclasses
import os
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

from sotlang import codes
from sotlang.checked import CheckedMission
from sotlang.checker import CheckResult, check
from sotlang.diagnostic_limit import limit
from sotlang.diagnostics import Diagnostic, attach_source, has_errors, sort_diagnostics
from sotlang.errors import MissionError
from sotlang.lint import LintContext, ModelContext, run_rules
from sotlang.parser import ParseResult, parse
from sotlang.source import decode, text_problem
from sotlang.spans import SourceSpan

__all__ = [
    "Analysis",
    "analyse_text",
    "check_text",
    "format_text",
    "lint_file",
    "lint_text",
    "load",
    "loads",
    "parse_text",
    "replay",
    "run",
]

Overrides = Mapping[str, str] | None
PathLike = str | os.PathLike[str]


def parse_text(text: str, path: str = "<string>") -> ParseResult:
    """The syntax tree and the syntax errors."""
    return parse(text, path)


def check_text(text: str, path: str = "<string>", overrides: Overrides = None) -> CheckResult:
    """Parse and check (names, units, types): the checked mission and its diagnostics."""
    return check(parse(text, path), overrides)


def _model(model: bool | ModelContext) -> ModelContext | None:
    if model is True:
        from sotlang.lint.model import default_model_context

        return default_model_context
    return model or None


@dataclass(frozen=True)
class Analysis:
    """What lint finds in a text, with the syntax tree and the checked mission it found it in.

    For tools that need both at once (the language server: diagnostics, and names to hover,
    complete and find), so that they never parse or check a second way. ``parsed`` and
    ``checked`` are None when the text is not a mission at all (not UTF-8, NUL bytes) or
    sotlang failed on it (E000)."""

    diagnostics: list[Diagnostic]
    parsed: ParseResult | None = None
    checked: CheckResult | None = None


def _lint(text: str, path: str, overrides: Overrides, model: bool | ModelContext) -> Analysis:
    problem = text_problem(text, path)
    if problem is not None:
        return Analysis([problem])
    parsed = parse(text, path)
    result = check(parsed, overrides)
    ctx = LintContext.of(
        parsed.module, result.mission, parsed.diagnostics, result.diagnostics, _model(model)
    )
    found = limit(sort_diagnostics([*result.diagnostics, *run_rules(ctx)]), path)
    return Analysis(attach_source(found, text, path), parsed, result)


def analyse_text(
    text: str | bytes,
    path: str = "<string>",
    *,
    overrides: Overrides = None,
    model: bool | ModelContext = False,
) -> Analysis:
    """:func:`lint_text`'s diagnostics (the same list) with the tree and the checked mission.

    Never raises, whatever the text."""
    try:
        if isinstance(text, bytes):
            decoded, problem = decode(text, path)
            if decoded is None:
                return Analysis([problem] if problem else [])
            text = decoded
        return _lint(text, path, overrides, model)
    except Exception as exc:  # includes RecursionError and MemoryError: lint never raises
        return Analysis(
            [
                codes.INTERNAL(
                    SourceSpan.point(path),
                    f"sotlang failed on this file: {type(exc).__name__}: {exc}",
                    help="this is a bug in sotlang; please report it with the file",
                )
            ]
        )


def lint_text(
    text: str | bytes,
    path: str = "<string>",
    *,
    overrides: Overrides = None,
    model: bool | ModelContext = False,
) -> list[Diagnostic]:
    """Every diagnostic of a mission text. Never raises, whatever the text.

    ``overrides`` replace constants (``{"d_max": "0.7 m"}``); ``model`` runs the model-aware
    checks (True: the runtime's analysis; or a :data:`~sotlang.lint.base.ModelContext`).
    """
    return analyse_text(text, path, overrides=overrides, model=model).diagnostics


def lint_file(
    path: PathLike, *, overrides: Overrides = None, model: bool | ModelContext = False
) -> list[Diagnostic]:
    """Every diagnostic of a mission file; raises OSError only if it cannot be read."""
    data = Path(path).read_bytes()
    return lint_text(data, str(path), overrides=overrides, model=model)


def loads(text: str, path: str = "<string>", overrides: Overrides = None) -> CheckedMission:
    """The checked mission of a text; raises MissionError if it has errors."""
    found = _lint(text, path, overrides, False)
    if found.checked is None or has_errors(found.diagnostics):
        raise MissionError(path, found.diagnostics)
    return found.checked.mission


def load(path: PathLike, overrides: Overrides = None) -> CheckedMission:
    """The checked mission of a file.

    Raises MissionError if it has errors, OSError if it cannot be read.
    """
    name = str(path)
    data = Path(path).read_bytes()
    text, problem = decode(data, name)
    if text is None:
        raise MissionError(name, [problem] if problem else [])
    return loads(text, name, overrides)


def format_text(text: str, path: str = "<string>") -> str:
    """The canonical layout of a mission; raises MissionError if it has syntax errors."""
    from sotlang.fmt import format_module

    problem = text_problem(text, path)
    parsed = parse(text, path)
    if problem is not None or parsed.diagnostics:
        diags = [problem] if problem else list(parsed.diagnostics)
        raise MissionError(path, attach_source(diags, text, path))
    return format_module(parsed.module)


def run(
    mission: CheckedMission | PathLike,
    *,
    out: PathLike | None = None,
    mode: str = "dynamic",
    perception: str = "camera",
    seed: int | None = None,
    overrides: Overrides = None,
    video: bool = True,
    view: bool = False,
    solver: str = "nullspace",
    progress: bool | None = None,
    faults: Mapping[str, str] | None = None,
    report: bool = True,
    record: bool = True,
) -> Mapping[str, object]:
    """Run a mission (checked, or a path to load) and return its summary (DESIGN.md §5.3).

    ``out`` is the run directory (default: a new one under ``runs/``): new, empty, or a previous
    run's (whose files alone are replaced); anything else, or one another run is writing,
    raises :class:`runtime.io.RunDirectoryError` before anything runs (docs/run-directory.md).
    ``progress`` shows a live line on stderr (default: when stderr is a terminal); ``faults``
    are ``--fault NAME=VALUE`` pairs (:mod:`sotlang.faults`; a bad one raises
    :class:`sotlang.faults.FaultError`); ``report`` writes ``report.html``, the run's page,
    last (a failure of it is noted in the summary's ``report_skipped``); ``record`` keeps the
    sensor stream in ``recording/``, which :func:`replay` runs the controller on again
    (``overrides`` are recorded as the ones a checked ``mission`` was loaded with). The summary's
    ``outcome`` is ``success``, ``failure``, ``error`` or ``interrupted`` (Ctrl-C or SIGTERM,
    ``signal`` naming it)."""
    from runtime.run_options import RunOptions
    from sotlang.execution import execute
    from sotlang.faults import parse_faults

    options = RunOptions(  # refuses a bad mode, perception, solver or seed (a ValueError)
        out=Path(out) if out is not None else None,
        mode=mode,
        perception=perception,
        seed=seed,
        video=video,
        view=view,
        solver=solver,
        report=report,
        record=record,
    )
    options = dataclasses.replace(options, faults=parse_faults(faults or {}, mode))
    if not isinstance(mission, CheckedMission):
        mission = load(mission, overrides)
    return execute(mission, options, progress=progress, overrides=overrides)


def replay(
    run_dir: PathLike,
    *,
    mission: CheckedMission | PathLike | None = None,
    out: PathLike | None = None,
    solver: str | None = None,
    progress: bool | None = None,
    report: bool = True,
    overrides: Overrides = None,
) -> Mapping[str, object]:
    """Run the controller on a recorded run's sensor stream (``sotlang replay``) and return the
    replay's summary (a run directory like :func:`run`'s, with ``backend: "replay"`` and a
    ``replay`` entry comparing its commands with the recorded ones).

    ``mission`` is the run's own (recorded with it) unless given: another mission on the same
    robot at the same control and camera rates shows what it would have commanded. ``solver``
    replaces the recorded one. ``overrides`` (``--set``) replace constants: of ``mission``
    (a path loaded here, or a checked one loaded with them), or, without one, of the run's own
    on top of those it was run with. Raises :class:`runtime.engine.recording.RecordingError` for a
    directory without a recording, :class:`MissionError` for a mission that is invalid or
    cannot be replayed on this recording."""
    from sotlang.replaying import replay_run

    return replay_run(Path(run_dir), mission, out, solver, progress, report, dict(overrides or {}))
