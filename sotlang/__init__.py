"""sotlang: a declarative language for stack-of-tasks missions.

The public API (DESIGN.md §5.2)::

    import sotlang
    diags = sotlang.lint_text(text, path="<string>")  # any str: diagnostics, never raises
    mission = sotlang.load(path)          # raises sotlang.MissionError (.diagnostics) if invalid
    result = sotlang.run(mission, out=dir, mode="dynamic", perception="camera")

Importing this package is light (lark, PyYAML and the robot profile): the runtime's heavy
dependencies are imported only by :func:`run`.
"""

from sotlang.api import (
    check_text,
    format_text,
    lint_file,
    lint_text,
    load,
    loads,
    parse_text,
    replay,
    run,
)
from sotlang.checked import CheckedMission
from sotlang.diagnostics import Diagnostic, Note, Severity
from sotlang.errors import MissionError, SotlangError

__all__ = [
    "CheckedMission",
    "Diagnostic",
    "MissionError",
    "Note",
    "Severity",
    "SotlangError",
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
