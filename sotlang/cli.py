"""The command line (DESIGN.md §5.1): ``lint``, ``fmt``, ``run``, ``sweep``, ``report``, ``lsp``,
``robots``, ``robot check``.

Exit codes:

* ``lint`` — 0 no errors (warnings allowed), 1 some file has errors, 2 misuse (bad option,
  unreadable file);
* ``fmt`` — 0 done, 1 with ``--check`` some file would change, or some file cannot be parsed,
  2 misuse or a file that cannot be read or written (a file is replaced atomically,
  :func:`sotlang.files.replace_file`: a full disk leaves it as it was);
* ``run`` — 0 the mission succeeded, 1 it failed (a ``fail`` rule, a fall, the time limit), 2 the
  mission is invalid or the command is misused, 3 internal fault (the run directory is still
  written; its ``summary.json`` and ``error.txt`` say what happened) or a missing dependency
  (the message says what to install; nothing is run);
* ``sweep`` — 0 every run succeeded, 1 some run did not, 2 misuse, 3 the sweep itself broke
  (:mod:`sotlang.sweep.command`);
* ``report`` — 0 the page is written, 2 misuse (a directory that is missing, not a run's or a
  sweep's, or being written), 3 an internal fault;
* ``lsp`` — 0 after the client's ``exit`` (following ``shutdown``), 2 misuse, 3 when pygls and
  lsprotocol are not installed (the message says what to install) (:mod:`sotlang.lsp`);
* ``robots`` — 0; ``robot check`` — 0 nothing is wrong, 1 something is (each listed), 2 misuse
  (:mod:`sotlang.robots_command`).

``--robots DIR`` (lint, run, sweep, lsp, robots, robot check) adds a folder of robot profiles,
searched before ``SOTLANG_ROBOTS``'s and the shipped ones; a folder that is not one is exit 2.

Colour only on a terminal, never when ``NO_COLOR`` is set (``--color`` overrides).
"""

from __future__ import annotations

import argparse
import faulthandler
import os
import sys
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TextIO

from runtime.robots.profile import ROBOTS_ENV
from sotlang.diagnostics import (
    Diagnostic,
    Severity,
    count_by_severity,
    has_errors,
    render_json,
    render_text,
)
from sotlang.printable import printable

__all__ = ["exit_code", "main"]


def _colour(choice: str, stream: TextIO) -> bool:
    if choice != "auto":
        return choice == "always"
    if os.environ.get("NO_COLOR") or os.environ.get("TERM") == "dumb":
        return False
    return hasattr(stream, "isatty") and stream.isatty()


def _overrides(items: Sequence[str]) -> dict[str, str]:
    from sotlang.overrides import split_assignment

    out = {}
    for item in items:
        try:
            name, value = split_assignment(item)
        except ValueError as exc:
            raise SystemExit(_misuse(str(exc))) from None
        out[name] = value
    return out


def _faults(items: Sequence[str]) -> dict[str, str]:
    """``--fault NAME=VALUE`` options as a mapping (a repeated name: the last one wins)."""
    from sotlang.overrides import split_assignment

    out = {}
    for item in items:
        try:
            name, value = split_assignment(item)
        except ValueError:
            raise SystemExit(_misuse(f"expected --fault NAME=VALUE, got {item!r}")) from None
        out[name] = value
    return out


def _misuse(message: str) -> int:
    print(f"sotlang: error: {message}", file=sys.stderr)
    return 2


def _summary(diags: Sequence[Diagnostic], files: int) -> str:
    counts = count_by_severity(diags)
    parts = []
    for sev, word in (
        (Severity.ERROR, "error"),
        (Severity.WARNING, "warning"),
        (Severity.INFO, "note"),
    ):
        n = counts[sev]
        if n:
            parts.append(f"{n} {word}{'s' if n != 1 else ''}")
    noun = f"{files} file{'s' if files != 1 else ''}"
    if not parts:
        return f"All checks passed ({noun})."
    return f"Found {' and '.join(parts)} in {noun}."


def _read(path: str) -> bytes | None:
    try:
        return sys.stdin.buffer.read() if path == "-" else Path(path).read_bytes()
    except OSError as exc:
        _misuse(f"cannot read {path}: {exc.strerror or exc}")
        return None


# --- lint -----------------------------------------------------------------------------------


def _lint(args: argparse.Namespace) -> int:
    from sotlang.api import lint_text

    overrides = _overrides(args.set)
    found: list[Diagnostic] = []
    unread = 0  # a file that could not be read was not checked: it never "passed"
    for path in args.files:
        data = _read(path)
        if data is None:
            unread += 1
            continue
        found.extend(
            lint_text(
                data, "<stdin>" if path == "-" else path, overrides=overrides, model=args.model
            )
        )
    if args.format == "json":
        print(render_json(found))
    else:
        if found:
            print(render_text(found, _colour(args.color, sys.stdout)))
            print()
        read = len(args.files) - unread
        if not unread:
            print(_summary(found, read))
        else:
            lost = f"{unread} file{'s' if unread != 1 else ''} could not be read"
            if not read:
                print(f"Nothing was checked: {lost}.")
            elif not found:
                print(f"No problems in {read} file{'s' if read != 1 else ''}; {lost}.")
            else:
                print(f"{_summary(found, read).rstrip('.')}; {lost}.")
    if unread:
        return 2
    return 1 if has_errors(found) else 0


# --- fmt ------------------------------------------------------------------------------------


def _fmt(args: argparse.Namespace) -> int:
    import difflib

    from sotlang.api import format_text
    from sotlang.errors import MissionError
    from sotlang.files import replace_file
    from sotlang.source import decode

    status = 0
    changed = unchanged = 0
    colour = _colour(args.color, sys.stderr)
    for path in args.files:
        data = _read(path)
        if data is None:
            status = 2
            continue
        name = "<stdin>" if path == "-" else path
        text, problem = decode(data, name)
        try:
            if text is None:
                raise MissionError(name, [problem] if problem else [])
            crlf = "\r\n" in text
            formatted = format_text(text.replace("\r\n", "\n"), name)
            if crlf:
                formatted = formatted.replace("\n", "\r\n")
        except MissionError as exc:
            print(render_text(exc.diagnostics, colour), file=sys.stderr)
            print(f"error: cannot format {name}: it does not parse", file=sys.stderr)
            status = max(status, 1)
            continue
        if path == "-":
            sys.stdout.write(formatted)
            continue
        if formatted == text:
            unchanged += 1
            continue
        changed += 1
        if args.diff:
            sys.stdout.writelines(
                difflib.unified_diff(
                    text.splitlines(keepends=True), formatted.splitlines(keepends=True), name, name
                )
            )
        if args.check or args.diff:
            sys.stdout.flush()
            print(f"would reformat {name}", file=sys.stderr)
            status = max(status, 1) if args.check else status
        else:
            try:
                replace_file(path, formatted.encode("utf-8"))
            except OSError as exc:  # the file is unchanged
                _misuse(f"cannot write {name}: {exc.strerror or exc}; it was left unchanged")
                status = 2
                changed -= 1
                continue
            print(f"reformatted {name}", file=sys.stderr)
    verb = "would be reformatted" if args.check or args.diff else "reformatted"
    if changed + unchanged:
        print(
            f"{changed} file{'s' if changed != 1 else ''} {verb}, {unchanged} left unchanged.",
            file=sys.stderr,
        )
    return status


# --- run ------------------------------------------------------------------------------------


def _run(args: argparse.Namespace) -> int:
    from runtime.errors import MissingDependencyError
    from runtime.io.rundir import RunDirectoryError
    from sotlang.api import lint_text, loads, run
    from sotlang.errors import MissionError
    from sotlang.faults import FaultError
    from sotlang.source import decode

    overrides = _overrides(args.set)
    data = _read(args.mission)
    if data is None:
        return 2
    name = "<stdin>" if args.mission == "-" else args.mission
    diags = lint_text(data, name, overrides=overrides)
    colour = _colour(args.color, sys.stderr)
    if diags:
        print(render_text(diags, colour), file=sys.stderr)
    if has_errors(diags):
        print(f"error: {name} is not a valid mission; nothing was run", file=sys.stderr)
        return 2
    text, _ = decode(data, name)
    try:
        # the text read once, linted above, is the one that runs (stdin included)
        summary = run(
            loads(text or "", name, overrides),
            out=args.out,
            mode=args.mode,
            perception=args.perception,
            seed=args.seed,
            video=not args.no_video,
            view=args.view,
            solver=args.solver,
            faults=_faults(args.fault),
            report=not args.no_report,
            record=not args.no_record,
            overrides=overrides,  # recorded: a replay compiles the mission with them again
        )
    except MissionError as exc:
        print(render_text(exc.diagnostics, colour), file=sys.stderr)
        print(f"error: the runtime refuses {name}; nothing was run", file=sys.stderr)
        return 2
    except (FaultError, RunDirectoryError) as exc:
        return _misuse(str(exc))
    except MissingDependencyError as exc:  # what to install; nothing was run
        print(f"sotlang run: {exc}", file=sys.stderr)
        return 3
    except Exception as exc:  # a fault of the runtime: exit 3, the run directory says more
        print(f"sotlang run: internal fault: {type(exc).__name__}: {exc}", file=sys.stderr)
        return 3
    from sotlang.summary_text import describe

    print(describe(summary))
    return exit_code(summary)


# --- report ---------------------------------------------------------------------------------


def _report(args: argparse.Namespace) -> int:
    from runtime.errors import RuntimeFault
    from runtime.reports.page import report_run_directory
    from sotlang.sweep.page import is_sweep_directory, sweep_page_of_directory

    where = Path(args.run_dir)
    try:
        if is_sweep_directory(where):
            path = sweep_page_of_directory(where)
        else:
            path = report_run_directory(where)
    except RuntimeFault as exc:  # not a run's directory, or one a run is writing
        return _misuse(str(exc))
    except Exception as exc:
        print(f"sotlang report: internal fault: {type(exc).__name__}: {exc}", file=sys.stderr)
        return 3
    size = path.stat().st_size / 1e6
    print(f"Wrote {printable(path)} ({size:.1f} MB; it opens with no network).")
    return 0


def exit_code(summary: Mapping[str, object]) -> int:
    """``sotlang run``'s exit code for a run's summary: 0 success, 1 failure, 130 interrupted
    by Ctrl-C (SIGINT), 143 by SIGTERM (128 + the signal's number, as a shell reports a process
    the signal ended), 3 an internal error."""
    outcome = str(summary.get("outcome"))
    if outcome == "interrupted":
        return 143 if summary.get("signal") == "SIGTERM" else 130
    return {"success": 0, "failure": 1}.get(outcome, 3)


# --- lsp ------------------------------------------------------------------------------------


def _lsp(args: argparse.Namespace) -> int:
    from sotlang.lsp import main as serve

    return serve()


# --- parser ---------------------------------------------------------------------------------


def _parser() -> argparse.ArgumentParser:
    from sotlang.execution import MODES, PERCEPTIONS, SOLVERS, seed_argument

    top = argparse.ArgumentParser(
        prog="sotlang", description="Stack-of-tasks missions: check, format, run."
    )
    top.add_argument("--version", action="version", version=f"sotlang {_version()}")
    sub = top.add_subparsers(dest="command", required=True, metavar="COMMAND")

    def common(p: argparse.ArgumentParser) -> None:
        p.add_argument(
            "--color",
            choices=("auto", "always", "never"),
            default="auto",
            help="colour the diagnostics (default: on a terminal, unless NO_COLOR)",
        )

    def robots(p: argparse.ArgumentParser) -> None:
        p.add_argument(
            "--robots",
            action="append",
            default=[],
            type=Path,
            metavar="DIR",
            help=f"also look for robot profiles (NAME.yaml) in DIR, before ${ROBOTS_ENV}'s "
            "folders and the shipped ones (docs/robots.md)",
        )

    def sets(p: argparse.ArgumentParser) -> None:
        p.add_argument(
            "--set",
            action="append",
            default=[],
            metavar="NAME=VALUE",
            help="override a 'const' of the mission, or where an object starts, units checked "
            "(e.g. d_max=0.7m, 'ball.at=(1.3,-0.3,1)m')",
        )
        robots(p)

    lint = sub.add_parser("lint", help="check missions and report every problem")
    lint.add_argument("files", nargs="+", metavar="FILE", help="mission files ('-' for stdin)")
    lint.add_argument("--format", choices=("text", "json"), default="text")
    lint.add_argument(
        "--model",
        action="store_true",
        help="also run the model-aware checks (loads the robot's kinematics)",
    )
    sets(lint)
    common(lint)
    lint.set_defaults(handler=_lint)

    fmt = sub.add_parser("fmt", help="rewrite missions in the canonical layout")
    fmt.add_argument(
        "files", nargs="+", metavar="FILE", help="mission files ('-': stdin to stdout)"
    )
    fmt.add_argument(
        "--check", action="store_true", help="change nothing; exit 1 if a file would change"
    )
    fmt.add_argument("--diff", action="store_true", help="change nothing; print what would change")
    common(fmt)
    fmt.set_defaults(handler=_fmt)

    run = sub.add_parser("run", help="run a mission in simulation")
    run.add_argument("mission", metavar="MISSION", help="the mission file ('-': read stdin)")
    run.add_argument("--out", type=Path, metavar="DIR", help="run directory (default: under runs/)")
    run.add_argument("--mode", choices=MODES, default="dynamic")
    run.add_argument("--perception", choices=PERCEPTIONS, default="camera")
    run.add_argument("--seed", type=seed_argument, metavar="N", help="override the mission's seed")
    sets(run)
    run.add_argument(
        "--solver",
        choices=SOLVERS,
        default="nullspace",
        help="recursive null-space projection (eq. 1) or a hierarchy of QPs with joint bounds",
    )
    run.add_argument(
        "--fault",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="inject a fault: drop_frames=0.2, pixel_noise=2, latency=50ms, "
        "occlusion='5s..5.5s', actuator_noise=0.02, push='(0,0.3,0) m/s @ 6 s', "
        "imu_noise=1, encoder_noise='0.001 deg'",
    )
    run.add_argument("--no-video", action="store_true", help="do not write video.mp4")
    run.add_argument("--view", action="store_true", help="open MuJoCo's viewer (needs a display)")
    run.add_argument(
        "--no-report", action="store_true", help="do not write report.html, the run's page"
    )
    run.add_argument(
        "--no-record",
        action="store_true",
        help="do not record the sensor stream in recording/ (sotlang replay needs it)",
    )
    common(run)
    run.set_defaults(handler=_run)

    from sotlang.replay_command import add_replay_parser

    add_replay_parser(sub, common, sets)

    report = sub.add_parser(
        "report", help="write report.html, a run's page (or sweep.html, a sweep's) again"
    )
    report.add_argument(
        "run_dir", metavar="RUN_DIR", help="a run's directory (sotlang run --out), or a sweep's"
    )
    report.set_defaults(handler=_report)

    from sotlang.sweep.command import add_sweep_parser

    add_sweep_parser(sub, common, sets)

    lsp = sub.add_parser(
        "lsp",
        help="serve the language server protocol over stdio (needs 'sotlang[lsp]')",
        description="A language server over stdin/stdout for editors: the diagnostics of "
        "'sotlang lint' as you type, hover, completion, definitions, references, symbols "
        "and 'sotlang fmt'. Exit 3 when pygls is not installed.",
    )
    lsp.add_argument("--stdio", action="store_true", help="accepted for editors; always stdio")
    robots(lsp)
    lsp.set_defaults(handler=_lsp)

    from sotlang.robots_command import add_robot_parsers

    add_robot_parsers(sub, robots)
    return top


def _use_robot_folders(folders: Sequence[Path]) -> str | None:
    """Put ``--robots`` folders first in ``SOTLANG_ROBOTS`` (so that the processes a command
    starts, a sweep's workers or the language server's, search them too); the error of a
    folder that is not one, or None."""
    for folder in folders:
        if folder.is_file():
            return (
                f"--robots {folder}: a file; --robots names the folder that holds profiles "
                f"(--robots {folder.parent})"
            )
        if not folder.is_dir():
            return f"--robots {folder}: not a directory"
    if folders:
        now = os.environ.get(ROBOTS_ENV, "")
        os.environ[ROBOTS_ENV] = os.pathsep.join(
            [*(str(f.resolve()) for f in folders), *([now] if now else [])]
        )
    return None


def _version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("sotlang")
    except PackageNotFoundError:
        return "unknown"


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``sotlang`` console script and of ``python -m sotlang``."""
    if not faulthandler.is_enabled():  # a native crash prints where each thread was
        faulthandler.enable(all_threads=True)
    args = _parser().parse_args(argv)
    problem = _use_robot_folders(getattr(args, "robots", []))
    if problem is not None:
        action = getattr(args, "action", None)  # robot check
        print(f"sotlang {args.command}{f' {action}' if action else ''}: {problem}", file=sys.stderr)
        return 2
    try:
        return int(args.handler(args))
    except SystemExit as exc:
        return int(exc.code) if isinstance(exc.code, int) else 2
    except KeyboardInterrupt:
        return 130
    except BrokenPipeError:
        return 0
