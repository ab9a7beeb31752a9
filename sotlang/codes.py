"""The registry of diagnostic codes: stable strings, each with a severity and its documentation.

Families (the first digit):

* ``E0xx`` the input itself (not text, not UTF-8, empty) and internal errors;
* ``E1xx`` syntax and file structure;
* ``E2xx`` names: unknown, duplicate, reserved;
* ``E3xx`` units, types and call signatures;
* ``E4xx``/``W4xx`` gains and rates, the stack, rules (lint rules in :mod:`sotlang.lint`);
* ``W5xx``/``I5xx`` model-aware checks at the initial posture (``--model``);
* ``E6xx``/``W6xx`` cameras and perception;
* ``E7xx`` what the runtime refuses when the mission is compiled for a run.

Codes of the parser and the checker are defined here; lint rules define theirs next to the
rule (:class:`sotlang.lint.base.LintRule`). ``docs/lint-codes.md`` is generated from this
registry (``python -m sotlang.docgen``) and a test keeps it current. A code never changes
meaning once released; retired codes stay reserved.
"""

from __future__ import annotations

from dataclasses import dataclass

from sotlang.diagnostics import Diagnostic, Note, Severity
from sotlang.spans import SourceSpan

__all__ = ["CODES", "Code", "define"]

CODES: dict[str, Code] = {}


@dataclass(frozen=True)
class Code:
    """One diagnostic code; calling it makes a :class:`Diagnostic` of that code."""

    code: str
    name: str  # kebab-case, e.g. "unknown-name"
    severity: Severity
    summary: str  # one line, for the docs table
    explanation: str  # a paragraph: what it means, why it matters, how to fix it

    def __call__(
        self,
        span: SourceSpan,
        message: str,
        *,
        help: str | None = None,
        note: str | None = None,
        source_line: str | None = None,
    ) -> Diagnostic:
        notes = []
        if note:
            notes.append(Note(note, "note"))
        if help:
            notes.append(Note(help, "help"))
        return Diagnostic(self.code, self.severity, message, span, tuple(notes), source_line)


_SEVERITIES = {"E": Severity.ERROR, "W": Severity.WARNING, "I": Severity.INFO}


def define(code: str, name: str, summary: str, explanation: str) -> Code:
    """Register a code; codes and names are unique; the first letter gives the severity."""
    if code in CODES:
        raise ValueError(f"diagnostic code {code} is defined twice")
    if any(c.name == name for c in CODES.values()):
        raise ValueError(f"diagnostic name {name!r} is defined twice")
    if code[:1] not in _SEVERITIES or len(code) != 4 or not code[1:].isdigit():
        raise ValueError(f"diagnostic code {code!r} is not E/W/I and three digits")
    c = Code(code, name, _SEVERITIES[code[0]], summary, " ".join(explanation.split()))
    CODES[code] = c
    return c


# --- E0xx: the input ------------------------------------------------------------------------

INTERNAL = define(
    "E000",
    "internal-error",
    "sotlang itself failed (a bug)",
    """
    The checker raised an exception it did not expect. The message names it; please report
    it with the mission that caused it. lint never lets such an error escape.""",
)
NOT_UTF8 = define(
    "E001",
    "not-utf8",
    "the file is not UTF-8 text",
    """
    Mission files are UTF-8. The diagnostic points at the first byte that does not decode.""",
)
BINARY = define(
    "E002",
    "binary-file",
    "the file contains NUL characters",
    """
    A NUL character means the file is binary data, not a mission; nothing else is checked.""",
)
EMPTY = define(
    "E003",
    "empty-file",
    "the file has no statements",
    """
    A mission needs at least `mission NAME` and `robot NAME`. An empty file (or one with
    only comments and blank lines) is reported once, instead of one error per missing part.""",
)

OMITTED = define(
    "I004",
    "more-diagnostics-not-shown",
    "a file has more diagnostics than lint shows",
    """
    lint shows the first 200 diagnostics of a file, in the order of the file, and ends with
    this note, which says how many more errors and warnings were found. Fix the first ones
    and run lint again. The exit code and the summary count every diagnostic, shown or not.
    (A cap keeps lint's time and memory bounded on a file that is not a mission at all.)""",
)

# --- E1xx: syntax and structure -------------------------------------------------------------

SYNTAX = define(
    "E101",
    "syntax-error",
    "the statement does not follow the grammar",
    """
    The message says what was expected where ("expected ':' after the condition of this
    rule"). Each logical line is parsed on its own, so one error never hides another.""",
)
UNCLOSED = define(
    "E102",
    "unclosed-bracket",
    "a '(' is never closed",
    """
    Inside brackets a statement may continue on the next line; a '(' left open would swallow
    the rest of the file, so the statement is cut where a line starts with a statement
    keyword at the left margin, and the '(' is reported.""",
)
UNMATCHED = define(
    "E103",
    "unmatched-bracket",
    "a ')' has no '(' before it",
    """
    A closing bracket with no opening bracket in the same statement.""",
)
UNTERMINATED = define(
    "E104",
    "unterminated-string",
    "a string is not closed",
    """
    Strings are written between double quotes on one line; `\\"` and `\\\\` escape a quote
    and a backslash.""",
)
BAD_CHARACTER = define(
    "E105",
    "invalid-character",
    "a character the language has no use for",
    """
    Names use ASCII letters, digits and `_` (a letter such as `é` or `λ` is refused: two
    names that look alike must not mean two things); strings use double quotes; statements
    end at the end of the line (no `;`). The message names the character and its Unicode
    name, so that an invisible one (a no-break space, a zero-width space) can be found.""",
)
TOO_DEEP = define(
    "E106",
    "too-deeply-nested",
    "an expression is nested too deeply",
    """
    Expressions may nest up to a fixed depth (100). Deeper nesting is refused with this error
    rather than exhausting the checker's stack: lint stays safe on untrusted input.""",
)
CHAINED = define(
    "E107",
    "chained-comparison",
    "comparisons do not chain",
    """
    `a < x < b` is not allowed: its meaning differs between languages. Write
    `a < x and x < b`.""",
)
NOT_ASCII_DIGIT = define(
    "E108",
    "non-ascii-digit",
    "a digit that is not one of the ASCII digits 0-9",
    """
    Numbers are written with the ASCII digits 0-9. Other scripts' digits (Arabic-Indic
    `١٠`, fullwidth `１０`, Devanagari `१०`...) look like numbers but are refused, so that
    what a reader sees is what the mission means; the message names the character and gives
    the number in ASCII digits.""",
)
FOR_NOT_LAST = define(
    "E109",
    "for-not-last",
    "`for DURATION` is followed by more of the condition",
    """
    In `when CONDITION for DURATION: ...` the duration ends the condition and applies to all
    of it: the whole condition must hold for that long. `when a for 1 s and b: ...` is read
    as a duration `1 s and b`, which means nothing; the message says so once, at `for`.
    Move `for 1 s` to the end (`when a and b for 1 s: ...`), or split the rule in two.""",
)
NO_HEADER = define(
    "E110",
    "missing-mission",
    "the file does not start with `mission NAME`",
    """
    Every mission file names itself on its first statement; the name appears in run
    summaries and logs.""",
)
MISPLACED = define(
    "E111",
    "misplaced-mission",
    "`mission NAME` is not the first statement",
    """
    The header comes first so that a reader knows at once what the file is.""",
)
REPEATED = define(
    "E112",
    "repeated-statement",
    "a statement that may appear once appears twice",
    """
    `mission`, `robot`, `control`, `camera`, `seed`, `limit`, `view`, `stack` and `smooth`
    are given once (in a phase, its `stack` once); the second one is reported with a note
    pointing at the first.""",
)
NO_ROBOT = define(
    "E113",
    "missing-robot",
    "the mission does not say which robot it runs on",
    """
    Add `robot NAME`; the names a mission may use (joint groups, frames, cameras, grippers)
    come from that robot's profile. The message lists the known robots.""",
)

PHASE_BLOCK = define(
    "E120",
    "phase-block",
    "a phase that is not closed, nested in another, or an `end` with no phase",
    """
    A phase is a block: `phase NAME` on a line, then its `stack`, `on entry` and `when`
    lines, then `end`. Phases do not nest: close one with `end` before the next `phase`.
    The checker reads on as if the phase had been closed where the error is.""",
)

NOT_IN_PHASE = define(
    "E121",
    "not-in-phase",
    "a statement on the wrong side of a phase's boundary",
    """
    A phase holds only its `stack`, its `on entry` actions and its rules; declarations
    (`task`, `object`, `plan`, `const`, `motion`), the header and `smooth`/`avoid` are the whole
    mission's and stay outside every phase. `on entry` says what to do when a phase is
    entered, so it belongs inside one.""",
)

GO_IN_ENTRY = define(
    "E122",
    "go-in-entry",
    "`go to` among the actions of `on entry`",
    """
    Entering a phase cannot enter another one at once: the first phase's stack and rules
    would never run. Move the `go to` into a rule of the phase (`when ...: go to next`), with
    the condition that says when to leave.""",
)

# --- E2xx: names ----------------------------------------------------------------------------

UNKNOWN_NAME = define(
    "E201",
    "unknown-name",
    "a name that is not declared and not the robot's",
    """
    Every reference is resolved by what the place expects: a task, an object, a plan, a
    constant, or one of the robot's joint groups, frames, cameras or grippers. The help
    suggests the closest name of the right kind.""",
)
UNKNOWN_KIND = define(
    "E202",
    "unknown-kind",
    "an unknown task kind, shape, motion, plan or constraint",
    """
    The right-hand side of `task`, `object`, `motion`, `plan` and `avoid` names an entry of
    a registry (docs/signatures.md); the help suggests the closest one.""",
)
UNKNOWN_FUNCTION = define(
    "E203",
    "unknown-function",
    "a function that conditions do not have",
    """
    Conditions may call distance, norm, approaching_limit, holding, visible, finished,
    active and time_in (docs/signatures.md), take `since(EVENT)`, and use the signal
    `time`.""",
)
UNKNOWN_ROBOT = define(
    "E204",
    "unknown-robot",
    "no profile for this robot",
    """
    A robot is a profile in runtime/robots/<name>.yaml; the message lists those that exist.""",
)
DUPLICATE = define(
    "E205",
    "duplicate-name",
    "a name is declared twice",
    """
    Constants, objects, plans and tasks share one namespace, so that every name means one
    thing; an object has at most one `motion`.""",
)
RESERVED = define(
    "E206",
    "reserved-name",
    "a declared name is a keyword, a built-in or the robot's",
    """
    A declared name may not be a keyword (`when`, `gain`...), the signal `time`, a function,
    or a name of the robot's profile (a joint group, frame, camera or gripper): each
    reference must resolve to one thing.""",
)
USED_BEFORE = define(
    "E207",
    "const-before-declaration",
    "a constant is used before its declaration",
    """
    A constant can be used by any expression after its `const` statement; this keeps the
    evaluation order obvious and rules out cycles.""",
)
UNKNOWN_OVERRIDE = define(
    "E208",
    "unknown-override",
    "`--set` names a constant or an object the mission does not have",
    """
    `--set NAME=VALUE` replaces the value of `const NAME`, and `--set OBJECT.at=VALUE` where
    an object starts; the help suggests the closest constant or object, or says what of an
    object can be set.""",
)

# --- E3xx: units, types, signatures ---------------------------------------------------------

UNKNOWN_UNIT = define(
    "E301",
    "unknown-unit",
    "a unit the language does not know",
    """
    Units: m, cm, mm (length); rad, deg (angle); s, ms, min (time); Hz, kHz (frequency);
    /s, /ms (rate); m/s, cm/s, mm/s (speed); rad/s, deg/s. A name written right after a
    number is read as a unit: write `0.8 * d_max`, not `0.8 d_max`. Other spellings (`sec`,
    `meter`, `degrees`) get the unit they stand for, other units (`inch`, `rpm`, `us`) the
    value converted. There are no pixels: the error of a centring task is in normalised image
    coordinates (x/Z, y/Z), so a threshold in pixels is divided by the camera's focal length
    (the help does it with the focal lengths of the robot profile's cameras).""",
)
DIMENSION = define(
    "E302",
    "dimension-mismatch",
    "a quantity of the wrong dimension",
    """
    Units are part of the language: a gain is a rate (`10 /s`), a distance is a length,
    `distance(...) < 30 deg` compares a length with an angle. Values are converted to SI
    once, by the checker.""",
)
WRONG_KIND = define(
    "E303",
    "wrong-kind",
    "an argument of the wrong kind",
    """
    A parameter expects a reference of one kind (a frame, an object, a task...) or a
    quantity; the message says what was expected and what the name is.""",
)
MISSING_ARG = define(
    "E304",
    "missing-argument",
    "a required argument is missing",
    """
    The message lists the parameters of the call, with their types (docs/signatures.md).""",
)
TOO_MANY_ARGS = define(
    "E305",
    "too-many-arguments",
    "more positional arguments than parameters",
    """
    The extra arguments are reported; the message gives the signature.""",
)
UNKNOWN_KEYWORD = define(
    "E306",
    "unknown-keyword",
    "a keyword argument the call does not have",
    """
    The help suggests the closest parameter name.""",
)
REPEATED_ARG = define(
    "E307",
    "repeated-argument",
    "an argument is given twice",
    """
    A parameter was given twice, by position and by keyword or twice by keyword.""",
)
OUT_OF_RANGE = define(
    "E308",
    "out-of-range",
    "a value outside its valid range",
    """
    Some parameters have a range: a radius is positive, the joint-limit margin ρ is in
    [0, 0.5] (paper §II-D), a seed is a whole number in [0, 2**63).""",
)
NOT_CONSTANT = define(
    "E309",
    "not-constant",
    "a signal where a constant is needed",
    """
    Gains, rates, arguments of declarations and durations are fixed when the mission is
    loaded; only conditions may use signals such as `distance(...)` or `time`.""",
)
NOT_BOOLEAN = define(
    "E310",
    "not-a-condition",
    "a condition that is not true or false",
    """
    A rule's condition is a comparison, a truth-valued function (holding, visible...) or
    such terms joined by and/or/not; `when distance(a, b): ...` compares nothing.""",
)
TUPLE_SIZE = define(
    "E311",
    "tuple-size",
    "a tuple with the wrong number of components",
    """
    A point in the world is `(x, y, z) m`; a goal on the ground is `(x, y) m`.""",
)
TUPLE_UNIT = define(
    "E312",
    "tuple-unit",
    "a unit inside a tuple that has a unit",
    """
    A tuple takes one unit for all its components: `(1.4, -0.35, 1.0) m`. Components may
    be constants of the same dimension when the tuple has no unit.""",
)
BAD_OPERATION = define(
    "E313",
    "invalid-operation",
    "an operator on values it does not apply to",
    """
    Arithmetic applies to numbers and quantities, not to tuples, names of things, strings or
    truth values; `and`/`or`/`not` apply to conditions.""",
)
NO_GAIN = define(
    "E314",
    "missing-gain",
    "a task or constraint without `gain`",
    """
    Each task's reference is ė* = −λe (paper §II-A); λ is written `gain 3 /s`. The joint-limit
    constraint takes its gain κ (eq. 4) the same way.""",
)
POSITIONAL_AFTER = define(
    "E315",
    "positional-after-keyword",
    "a positional argument after a keyword one",
    """
    Positional arguments come first, then keyword arguments.""",
)
BAD_OFFSET = define(
    "E330",
    "bad-offset-target",
    "an object plus an offset that is not a tuple of 3 lengths",
    """
    A relative target `ball + (0, 0, 10) cm` (or `ball - ...`, or `(0, 0, 10) cm + ball`) is
    an object's estimated position plus a constant offset in world axes: a tuple of 3
    lengths, or a constant that holds one. `ball + 10 cm` (a scalar), `ball + ball` (two
    objects) and `(0, 0, 10) cm - ball` (an object subtracted) are not points. A frame or a
    `point(...)` takes no offset: a point of a frame is written `point((x, y, z) m, in:
    FRAME)`, in the frame's axes.""",
)
TARGET_NOT_ACCEPTED = define(
    "E331",
    "target-not-accepted",
    "a relative target where the parameter does not take one",
    """
    Relative targets are arguments of the tasks that reach for a point: `position` and
    `gripper_axis` take an object plus an offset and `point(..., in: FRAME)`; `posture` takes
    `initial` and `entry`. `center` takes an object (the camera centres what it sees), and
    the functions of conditions (`distance`) take frames and objects. The message says what
    the parameter takes.""",
)
TARGET_IN_OWN_FRAME = define(
    "E332",
    "target-in-own-frame",
    "a task's target is a point of the frame it moves",
    """
    `position(right_gripper, point((0, 0, 0.1) m, in: right_gripper))` asks a frame to reach
    a point that moves with it: the error never changes and its Jacobian is zero. Give the
    point in another frame (`in: waist`, `in: torso`), or in the world.""",
)


# --- E7xx: compiling for a run --------------------------------------------------------------

RUNTIME_REFUSED = define(
    "E701",
    "runtime-refused",
    "the runtime cannot build a task or plan as written",
    """
    Before a run, the compiler builds every task on the robot's model and every walking plan,
    so that a combination the signatures allow but the robot does not (a frame a task kind
    cannot use, a step longer than the legs, a goal the planner cannot reach) is reported at
    its declaration instead of failing mid-run. The message is the runtime's own.""",
)
CONTROL_RATE = define(
    "E702",
    "control-rate",
    "a control rate the simulation's physics step cannot keep",
    """
    The simulation advances a whole number of physics steps (1 ms) per control tick, so the
    control period must be one, two, three... physics steps: 1000, 500, 333.3 (`1 kHz / 3`),
    250, 200 Hz... A faster rate cannot be simulated, and a period between two whole numbers
    of steps would make the simulation's clock drift from the controller's (at 300 Hz, by
    10 %). The message gives the nearest rates that work.""",
)
PLAN_TOO_LONG = define(
    "E703",
    "plan-too-long",
    "a walking plan that lasts longer than a plan may",
    """
    The walking pattern of a plan is computed for the whole plan before the run, sample by
    sample at the control rate, so its size is bounded: a plan lasts at most 300 s
    (`runtime.walking.MAX_PLAN_DURATION`). The message gives the plan's length, its number of
    steps and its duration, computed from its arguments before anything is built. Split a
    long walk into several plans.""",
)
OUT_OF_REACH = define(
    "E704",
    "walk-out-of-reach",
    "a walk the robot's legs cannot follow",
    """
    Before a run the compiler builds each plan's walking pattern on the robot, with the leg
    inverse kinematics over the whole plan, as the run does. A step too long for the legs at
    that timing (a slow walk lets the centre of mass settle over the back foot, so a long step
    must then be reached with a stretched leg), feet wider apart than the hips allow, a swing
    so high the ankle passes its limit, or feet closer than their soles are wide, are refused
    here, at the plan's line, with the step, where it puts the foot and when, instead of
    stopping the run. The envelope measured on each robot is in its profile
    (runtime/robots/talos.yaml: steps up to 0.24 m at every period, 0.37 m at 0.8 s).""",
)
STEREO_PAIR = define(
    "E705",
    "stereo-pair",
    "the cameras are not two different cameras",
    """
    The perception finds each object in the images of two cameras and triangulates it, so the
    `camera` statement names at least two different cameras of the robot (`camera left, right
    at 30 Hz`). One camera cannot triangulate, and a camera named twice makes the two rays the
    same; the runtime stopped at the start of the run with either.""",
)
REPLAY_MISMATCH = define(
    "E706",
    "replay-mismatch",
    "a mission the recorded run cannot be replayed with",
    """
    `sotlang replay RUN_DIR --mission FILE` runs another mission's controller on a recorded
    run's sensor stream. The stream is one robot's, read at one control rate, with images taken
    at one camera rate by some cameras, and holds the true positions of its own objects only: a
    mission on another robot, at another control or camera rate, with a camera the run did not
    render, or, with the oracle perception, an object the run did not have, would ask for
    readings that were never made. Each is refused at its statement, with what the recording
    has.""",
)
