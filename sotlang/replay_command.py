"""``sotlang replay``: the command line of :func:`sotlang.api.replay` (:mod:`sotlang.replaying`)."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from pathlib import Path

from runtime.choices import SOLVERS
from sotlang.diagnostics import has_errors, render_text

__all__ = ["add_replay_parser"]

Adder = Callable[[argparse.ArgumentParser], None]


def add_replay_parser(sub: argparse._SubParsersAction, common: Adder, sets: Adder) -> None:
    """Add ``replay`` to the subcommands of ``sotlang`` (``common``: --color; ``sets``: --set,
    --robots)."""
    replay = sub.add_parser(
        "replay",
        help="run the controller again on a recorded run's sensor stream",
        description="Feed a recorded run's sensors and images back through the robot port and "
        "run the controller on them offline: with the run's own mission it commands the same "
        "references bit for bit; with --mission, what another mission would have commanded. "
        "Writes a run directory like 'run' (no video: no scene to render).",
    )
    replay.add_argument("run_dir", metavar="RUN_DIR", help="a recorded run's directory")
    replay.add_argument(
        "--mission", metavar="FILE", help="another mission to run on it (default: the run's own)"
    )
    replay.add_argument(
        "--out", type=Path, metavar="DIR", help="run directory (default: under runs/)"
    )
    replay.add_argument(
        "--solver", choices=SOLVERS, help="the stack's solver (default: the recorded run's)"
    )
    replay.add_argument(
        "--no-report", action="store_true", help="do not write report.html, the run's page"
    )
    sets(replay)
    common(replay)
    replay.set_defaults(handler=_replay)


def _replay(args: argparse.Namespace) -> int:
    from runtime.engine.recording import RecordingError
    from runtime.engine.replay import ReplayError
    from runtime.io.rundir import RunDirectoryError
    from sotlang.api import lint_text, loads, replay
    from sotlang.cli import _colour, _misuse, _overrides, _read, exit_code
    from sotlang.errors import MissionError
    from sotlang.source import decode

    colour = _colour(args.color, sys.stderr)
    overrides = _overrides(args.set)
    mission = None
    if args.mission is not None:
        data = _read(args.mission)
        if data is None:
            return 2
        diags = lint_text(data, args.mission, overrides=overrides)
        if diags:
            print(render_text(diags, colour), file=sys.stderr)
        if has_errors(diags):
            print(f"error: {args.mission} is not a valid mission; nothing was run", file=sys.stderr)
            return 2
        text, _ = decode(data, args.mission)
        mission = loads(text or "", args.mission, overrides)
    try:
        summary = replay(
            args.run_dir,
            mission=mission,
            overrides=overrides,
            out=args.out,
            solver=args.solver,
            report=not args.no_report,
        )
    except MissionError as exc:
        print(render_text(exc.diagnostics, colour), file=sys.stderr)
        print(f"error: {args.run_dir} cannot be replayed with it; nothing was run", file=sys.stderr)
        return 2
    except (RecordingError, RunDirectoryError) as exc:
        return _misuse(str(exc))
    except ReplayError as exc:
        print(f"sotlang replay: {exc}", file=sys.stderr)
        return 1
    except Exception as exc:
        print(f"sotlang replay: internal fault: {type(exc).__name__}: {exc}", file=sys.stderr)
        return 3
    from sotlang.summary_text import describe

    print(describe(summary))
    return exit_code(summary)
