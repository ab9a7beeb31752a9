"""``sotlang lsp`` end to end: a real client over stdio opens, edits, asks and applies.

The issue's acceptance path: a mission with a typo gets lint's E201 at the typo's range, the
quick fix replaces it, completion after ``posture(`` offers its keyword arguments and joint
groups, hover on ``center`` shows its signature. Diagnostics are lint's own, compared with
``sotlang.lint_text`` code by code, span by span, message by message.
"""

from __future__ import annotations

import pytest
from lsp_editor import Editor, position, span
from lsprotocol import types as lsp

import sotlang

pytestmark = pytest.mark.asyncio(loop_scope="module")

TYPO = "push e_3D after e_theta"


def _same_as_lint(text: str, found: list[lsp.Diagnostic], model: bool = False) -> None:
    """The server's diagnostics are lint's: same codes, ranges and messages, same order."""
    expected = sotlang.lint_text(text, "x.sot", model=model)
    got = [(d.code, d.range, d.message) for d in found]
    want = [(d.code, span(text, d.span.start, d.span.end), d.message) for d in expected]
    assert got == want


async def test_typo_quick_fix_then_completion_and_hover(editor: Editor, showcase: str):
    text = showcase.replace(TYPO, "push e_3D after e_thta")
    uri = editor.open("typo.sot", text)
    found, took = await editor.diagnostics(uri, 1)
    print(f"\nfirst diagnostics after didOpen: {took * 1000:.0f} ms")
    _same_as_lint(text, found)
    (e201,) = found
    at = text.index("e_thta")
    assert e201.code == "E201" and e201.severity == lsp.DiagnosticSeverity.Error
    assert e201.range == span(text, at, at + len("e_thta"))
    assert e201.source == "sotlang"
    related = e201.related_information or []
    assert [r.message for r in related] == ["help: did you mean 'e_theta'?"]
    declared = text.index("e_theta ")  # the suggestion's declaration
    assert related[0].location.range == span(text, declared, declared + len("e_theta"))

    actions = await editor.client.text_document_code_action_async(
        lsp.CodeActionParams(
            lsp.TextDocumentIdentifier(uri), e201.range, lsp.CodeActionContext([e201])
        )
    )
    assert actions is not None
    (fix,) = actions
    assert isinstance(fix, lsp.CodeAction)
    assert fix.title == "Replace 'e_thta' with 'e_theta'"
    assert fix.kind == lsp.CodeActionKind.QuickFix and fix.is_preferred
    assert fix.edit is not None and fix.edit.changes is not None
    version = editor.edit(uri, fix.edit.changes[uri])
    assert editor.texts[uri] == showcase
    found, took = await editor.diagnostics(uri, version)
    print(f"diagnostics after the quick fix: {took * 1000:.0f} ms")
    assert found == []

    line = "task e_chest = posture(torso, 0 deg)"
    version = editor.replace(uri, line, "task e_chest = posture(")
    text = editor.texts[uri]
    at = text.index("posture(") + len("posture(")
    items = await editor.client.text_document_completion_async(
        lsp.CompletionParams(lsp.TextDocumentIdentifier(uri), position(text, at))
    )
    assert isinstance(items, lsp.CompletionList)
    labels = [i.label for i in items.items]
    assert {"group:", "target:"} <= set(labels)
    assert {"torso", "neck", "right_arm", "legs"} <= set(labels)  # the profile's groups
    assert "right_gripper" not in labels  # a frame: not a joint group
    target = next(i for i in items.items if i.label == "target:")
    assert "posture(group: group, target:" in target.documentation.value  # type: ignore[union-attr]

    at = text.index("center(") + 2
    hover = await editor.client.text_document_hover_async(
        lsp.HoverParams(lsp.TextDocumentIdentifier(uri), position(text, at))
    )
    assert hover is not None and isinstance(hover.contents, lsp.MarkupContent)
    value = hover.contents.value
    assert "center(object: object, camera: camera)" in value
    assert "image point" in value and "| `camera` | camera | required |" in value
    start = text.index("center(")
    assert hover.range == span(text, start, start + len("center"))
    editor.close(uri)


async def test_diagnostics_are_lints_own(editor: Editor, showcase: str):
    """Several kinds of mistake at once: every code, span and message as lint gives them."""
    text = (
        showcase.replace("gain 4 /s", "gain 4 /sec")
        .replace("color: red", "color: rde")
        .replace("posture(torso, 0 deg)", "posture(head, 0 deg)")
        .replace("when time > 30 s", "whne time > 30 s")
    )
    uri = editor.open("mistakes.sot", text)
    found, _ = await editor.diagnostics(uri, 1)
    _same_as_lint(text, found)
    assert {d.code for d in found} >= {"E301", "E201", "E303", "E101"}
    actions = await editor.client.text_document_code_action_async(
        lsp.CodeActionParams(
            lsp.TextDocumentIdentifier(uri),
            span(text, 0, len(text)),
            lsp.CodeActionContext(found),
        )
    )
    titles = sorted(a.title for a in actions or [])
    assert titles == [
        "Replace 'head' with 'neck'",
        "Replace 'rde' with 'red'",
        "Replace 'sec' with 's'",
        "Replace 'whne' with 'when'",
    ]
    editor.close(uri)
