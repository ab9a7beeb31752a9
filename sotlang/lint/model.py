"""Model-aware checks at the initial posture (``sotlang lint --model``).

Each task of the initial stack has a dimension m_i (the rows of its error) and receives the
degrees of freedom that the tasks above it leave: rank(J_i P_{i-1}) in eq. (1). A task left
with no DoF does nothing; one left with fewer than it needs is only partly achieved. Both
need the robot's kinematics, which the lint fast path does not load: these checks run only
when asked for, through a :data:`~sotlang.lint.base.ModelContext` — by default
:func:`default_model_context`, which calls the runtime's entry point

    ``runtime.analysis.stack_dof(mission: dict) -> Sequence[Mapping | object]``

with the plain-data form of the checked mission (:func:`sotlang.plain.to_plain`) and reads,
for each task of the initial stack, ``task``, ``rows``, ``dof_left`` and ``absorbed_by``.
When that entry point does not exist yet or fails, the checks are skipped with a note
(I501). The rank computation itself belongs to the runtime.
"""

from __future__ import annotations

import importlib
from collections.abc import Iterator, Mapping, Sequence

from sotlang import ast, checked
from sotlang.codes import define
from sotlang.diagnostics import Diagnostic
from sotlang.lint.base import LintContext, LintRule, ModelContext, TaskDof, register

__all__ = ["ENTRY_POINT", "ModelUnavailable", "NoDofLeft", "default_model_context"]

ENTRY_POINT = ("runtime.analysis", "stack_dof")


class ModelUnavailable(Exception):
    """The kinematic model (or the runtime's analysis of it) cannot be had; says why."""


def _field(item: object, name: str) -> object:
    return item[name] if isinstance(item, Mapping) else getattr(item, name)


def default_model_context(mission: checked.CheckedMission) -> Sequence[TaskDof]:
    """Ask the runtime for the DoF left to each task of the initial stack."""
    from sotlang.plain import to_plain

    module, attr = ENTRY_POINT
    try:
        fn = getattr(importlib.import_module(module), attr)
    except (ImportError, AttributeError) as exc:
        raise ModelUnavailable(
            f"{module}.{attr} is not available ({type(exc).__name__}: {exc})"
        ) from exc
    try:
        items = fn(to_plain(mission))
        return [
            TaskDof(
                str(_field(i, "task")),
                int(_field(i, "rows")),  # type: ignore[call-overload]
                int(_field(i, "dof_left")),  # type: ignore[call-overload]
                tuple(_field(i, "absorbed_by")),  # type: ignore[arg-type]
            )
            for i in items
        ]
    except Exception as exc:  # the runtime failed: lint reports it as a note, never crashes
        raise ModelUnavailable(f"{module}.{attr} failed: {type(exc).__name__}: {exc}") from exc


def analyse(ctx: LintContext, model: ModelContext) -> tuple[Sequence[TaskDof], str | None]:
    try:
        return model(ctx.mission), None
    except ModelUnavailable as exc:
        return (), str(exc)
    except Exception as exc:
        return (), f"{type(exc).__name__}: {exc}"


@register
class ModelSkipped(LintRule):
    code = define(
        "I501",
        "model-checks-skipped",
        "model-aware checks were asked for but could not run",
        """
        `--model` asks for the checks that need the robot's kinematics; when the model or the
        runtime's analysis is not available, they are skipped and this note says why.""",
    )
    needs_model = True
    needs_complete = True

    def check(self, ctx: LintContext) -> Iterator[Diagnostic]:
        assert ctx.model is not None
        _, why = analyse(ctx, ctx.model)
        header = next(ctx.statements(ast.MissionStmt), None)
        if why is not None and header is not None:
            yield self.code(header.span, f"model-aware checks skipped: {why}")


@register
class NoDofLeft(LintRule):
    code = define(
        "W501",
        "no-dof-left",
        "a task of the initial stack has no degree of freedom left",
        """
        At the initial posture the tasks above it use every degree of freedom this task would
        need (rank(J_i P_{i-1}) = 0 in eq. 1), so it has no effect until one of them is
        popped. The message names the tasks that absorb it.""",
    )
    needs_model = True
    needs_complete = True

    def check(self, ctx: LintContext) -> Iterator[Diagnostic]:
        assert ctx.model is not None
        facts, _ = analyse(ctx, ctx.model)
        for f in facts:
            stmt = ctx.task_statement(f.task)
            if stmt is None or f.dof_left > 0:
                continue
            by = ", ".join(f"'{t}'" for t in f.absorbed_by) or "the tasks above it"
            verb = "takes" if len(f.absorbed_by) == 1 else "take"
            yield self.code(
                stmt.name.span,
                f"task '{f.task}' ({f.rows} rows) has no degree of freedom "
                f"left at the initial posture: {by} {verb} them all",
            )
