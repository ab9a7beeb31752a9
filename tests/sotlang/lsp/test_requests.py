"""Hover, completion, definitions, references, symbols and formatting, asked by a real client.

One server for the module; each test opens its own document. Positions are found in the text
(``at(text, "push e_3D", 5)`` is the offset of ``e_3D`` in the first ``push e_3D``).
"""

from __future__ import annotations

import pytest
from lsp_editor import ROOT, Editor, position, span
from lsprotocol import types as lsp

import sotlang

pytestmark = pytest.mark.asyncio(loop_scope="module")

PHASED = (ROOT / "tests" / "e2e" / "fixtures" / "phased_reach.sot").read_text(encoding="utf-8")


def at(text: str, find: str, plus: int = 0) -> int:
    return text.index(find) + plus


def doc(uri: str) -> lsp.TextDocumentIdentifier:
    return lsp.TextDocumentIdentifier(uri)


async def hover_text(editor: Editor, uri: str, offset: int) -> str:
    h = await editor.client.text_document_hover_async(
        lsp.HoverParams(doc(uri), position(editor.texts[uri], offset))
    )
    assert h is not None and isinstance(h.contents, lsp.MarkupContent)
    return h.contents.value


async def labels(editor: Editor, uri: str, offset: int) -> list[str]:
    found = await editor.client.text_document_completion_async(
        lsp.CompletionParams(doc(uri), position(editor.texts[uri], offset))
    )
    assert isinstance(found, lsp.CompletionList)
    return [i.label for i in found.items]


async def test_hover_names(editor: Editor, showcase: str):
    uri = editor.open("hover.sot", showcase)
    await editor.diagnostics(uri, 1)
    t = showcase
    value = await hover_text(editor, uri, at(t, "0.8 * d_max", 8))
    assert "const d_max = 0.8 m" in value and "= 0.8 m (SI)" in value
    value = await hover_text(editor, uri, at(t, "posture(torso", 9))
    assert "**joint group** `torso` of talos: 2 joints" in value
    assert "`torso_1_joint`" in value and "`torso_2_joint`" in value
    assert "**frame** `torso` of talos" in value  # torso is a frame too
    value = await hover_text(editor, uri, at(t, "close right_gripper", 7))
    assert "**frame** `right_gripper`" in value and "**gripper** `right_gripper`" in value
    value = await hover_text(editor, uri, at(t, "camera: left", 9))
    assert "**camera** `left` of talos" in value and "px" in value
    value = await hover_text(editor, uri, at(t, "camera: left", 2))  # the keyword argument
    assert "`camera` of `center`: camera" in value
    value = await hover_text(editor, uri, at(t, "2 cm/s", 3))
    assert value.startswith("**unit** `cm/s`: speed; 1 cm/s = 0.01 m/s")
    value = await hover_text(editor, uri, at(t, "task e_theta", 6))
    assert "gripper_axis, gain 5 /s" in value and "priority 4 of 6" in value
    value = await hover_text(editor, uri, at(t, "time > 30 s", 1))
    assert "Time since the start of the mission" in value
    value = await hover_text(editor, uri, at(t, "walk(path)", 1))
    assert "walk(plan: plan)" in value
    editor.close(uri)


async def test_completion_places(editor: Editor, showcase: str):
    uri = editor.open("complete.sot", showcase)
    await editor.diagnostics(uri, 1)

    async def after(old: str, new: str) -> list[str]:
        """Replace ``old`` by ``new`` and complete where ``new`` has its '|' (default: its end)."""
        cursor = new.index("|") if "|" in new else len(new)
        new = new.replace("|", "")
        editor.replace(uri, old, new)
        return await labels(editor, uri, at(editor.texts[uri], new, cursor))

    found = await after("task e_G     = center(", "task e_G     = ")
    assert {"posture", "center", "gripper_axis", "walk"} <= set(found) and "distance" not in found
    found = await after("task e_G     = ", "task e_G     = center(ball, ")
    assert "camera:" in found and "object:" not in found  # given positionally
    found = await after("center(ball, ", "center(ball, camera: ")
    assert set(found) == {"left", "right"}  # the profile's cameras
    found = await after("gain 5 /s\ntask e_vert", "gain 5 |\ntask e_vert")
    assert {"/s", "cm", "Hz"} <= set(found)
    found = await after("push e_3D after e_theta", "push e_3D after ")
    assert {"e_theta", "e_walk", "e_3D"} <= set(found) and "ball" not in found
    found = await after(": close right_gripper", ": close ")
    assert set(found) == {"right_gripper", "left_gripper"}
    found = await after("when time > 30 s:", "when ")
    assert {"distance", "norm", "time", "holding", "d_max"} <= set(found)
    found = await after("stack e_walk > ", "stack e_walk > ")
    assert "e_chest" in found
    found = await after(
        "object ball = sphere(radius: 4 cm, ", "object ball = sphere(radius: 4 cm, color: "
    )
    assert "red" in found and "green" in found
    found = await after("seed 7\n", "seed 7\nview ")
    assert {"right_gripper", "head", "left_sole"} <= set(found) and "e_chest" not in found
    editor.replace(uri, "mission grasp_while_walking", "mission grasp_while_walking\nsm")
    text = editor.texts[uri]
    found = await labels(editor, uri, at(text, "\nsm", 3))
    assert {"smooth", "stack", "when", "phase"} <= set(found)
    editor.close(uri)


async def test_unit_completion_prefers_the_expected_dimension(editor: Editor, showcase: str):
    text = showcase.replace("gain 5 /s\ntask e_vert", "gain 5 \ntask e_vert")
    uri = editor.open("units.sot", text)
    found = await editor.client.text_document_completion_async(
        lsp.CompletionParams(doc(uri), position(text, at(text, "gain 5 \n", 7)))
    )
    assert isinstance(found, lsp.CompletionList)
    first = sorted(found.items, key=lambda i: i.sort_text or i.label)[0]
    assert first.label in ("/s", "/ms")  # a gain is a rate
    editor.close(uri)


async def test_definition_references_and_symbols(editor: Editor):
    text = PHASED
    uri = editor.open("phased.sot", text)
    await editor.diagnostics(uri, 1)
    where = position(text, at(text, "go to grasp", 7))
    found = await editor.client.text_document_definition_async(
        lsp.DefinitionParams(doc(uri), where)
    )
    assert isinstance(found, lsp.Location)
    a = at(text, "phase grasp", 6)
    assert found.range == span(text, a, a + len("grasp"))

    found = await editor.client.text_document_references_async(
        lsp.ReferenceParams(
            text_document=doc(uri),
            position=where,
            context=lsp.ReferenceContext(include_declaration=True),
        )
    )
    assert found is not None
    shown = [text[_offset(text, r.range.start) : _offset(text, r.range.end)] for r in found]
    assert shown == ["grasp"] * 3  # the declaration, go to grasp, time_in(grasp)

    where = position(text, at(text, "pop e_3D", 5))
    found = await editor.client.text_document_references_async(
        lsp.ReferenceParams(
            text_document=doc(uri),
            position=where,
            context=lsp.ReferenceContext(include_declaration=False),
        )
    )
    assert found is not None and len(found) == 3  # reach's stack, norm(e_3D), pop e_3D

    symbols = await editor.client.text_document_document_symbol_async(
        lsp.DocumentSymbolParams(doc(uri))
    )
    assert symbols is not None
    names = [s.name for s in symbols]
    assert names[:2] == ["mission phased_reach", "ball"]
    assert {"look", "reach", "grasp", "hold"} <= set(names)
    reach = next(s for s in symbols if s.name == "reach")
    assert isinstance(reach, lsp.DocumentSymbol) and reach.kind == lsp.SymbolKind.Namespace
    inside = [c.name for c in reach.children or []]
    assert inside[0] == "stack e_legs > e_G > e_theta > e_vert > e_3D"
    assert inside[1].startswith("when norm(e_3D) < 1 cm for 100 ms: go to grasp")
    editor.close(uri)


async def test_positions_follow_edits_before_the_next_index(editor: Editor):
    """Definitions are right while a newer version is being linted: offsets follow edits."""
    text = PHASED
    uri = editor.open("moving.sot", text)
    await editor.diagnostics(uri, 1)
    insert = "# a comment\n# and another\n"
    version = editor.replace(uri, "mission phased_reach", insert + "mission phased_reach")
    text = editor.texts[uri]
    found = await editor.client.text_document_definition_async(
        lsp.DefinitionParams(doc(uri), position(text, at(text, "go to grasp", 7)))
    )
    assert isinstance(found, lsp.Location)
    a = at(text, "phase grasp", 6)
    assert found.range == span(text, a, a + len("grasp"))
    await editor.diagnostics(uri, version)
    editor.close(uri)


async def test_formatting_is_fmts(editor: Editor, showcase: str):
    messy = showcase.replace(
        "task e_G     = center(ball, camera: left)", "task e_G=center( ball,camera:left )"
    )
    uri = editor.open("fmt.sot", messy)
    edits = await editor.client.text_document_formatting_async(
        lsp.DocumentFormattingParams(
            doc(uri), lsp.FormattingOptions(tab_size=4, insert_spaces=True)
        )
    )
    assert edits
    editor.edit(uri, edits)
    assert editor.texts[uri] == sotlang.format_text(messy)
    edits = await editor.client.text_document_formatting_async(
        lsp.DocumentFormattingParams(
            doc(uri), lsp.FormattingOptions(tab_size=4, insert_spaces=True)
        )
    )
    assert edits is not None and len(edits) == 0  # formatted already
    editor.replace(uri, "mission grasp_while_walking", "mission grasp_while_walking)")
    edits = await editor.client.text_document_formatting_async(
        lsp.DocumentFormattingParams(
            doc(uri), lsp.FormattingOptions(tab_size=4, insert_spaces=True)
        )
    )
    assert edits is None  # a text that does not parse is left alone
    editor.close(uri)


def _offset(text: str, p: lsp.Position) -> int:
    lines = text.split("\n")
    return sum(len(line) + 1 for line in lines[: p.line]) + p.character
