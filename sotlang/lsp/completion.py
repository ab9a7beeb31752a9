"""Completion: what may be written at the cursor, by the place it is in.

Candidates come from the same registries as lint (task kinds, functions, shapes, motions,
plans, constraints, targets, keywords, units), from the robot profile the mission names
(joint groups, frames, cameras, grippers) and from the last index (the mission's tasks,
objects, plans, consts and phases). The place (:mod:`sotlang.lsp.context`) chooses which:

* the start of a statement: the statement keywords;
* after ``task NAME =`` (``object``, ``motion``, ``plan``, ``avoid``): that registry;
* inside a call: its keyword arguments not yet given (``posture(`` offers ``group:`` and
  ``target:``) and the names the next parameter's type accepts (``torso``, ``neck``, ...);
  after ``name:``, the names that parameter accepts;
* a rule's condition: functions, ``time``, constants; its actions (after ``:`` or ``,``):
  the action keywords, then tasks after ``push``/``pop``/``after``/``before``, grippers after
  ``close``/``open``, phases after ``go to``;
* after a number or a tuple: units, those of the dimension the place expects first.
"""

from __future__ import annotations

import re

from lsprotocol import types as lsp

from runtime.colors import NAMED_COLORS
from runtime.robots.profile import RobotProfile, available_robots
from sotlang.keywords import STATEMENT_KEYWORDS
from sotlang.lsp import describe
from sotlang.lsp.context import Place, place_at, statement_start
from sotlang.lsp.documents import Document
from sotlang.lsp.index import Index
from sotlang.paramtypes import InFrame, Offset, OneOf, ParamType, Quantity, Ref, Word
from sotlang.signatures import FUNCTIONS, Signature
from sotlang.units import ATOMS, FREQUENCY, NUMBER, RATE, TIME, Dimension, parse_unit

__all__ = ["UNITS", "complete"]

K = lsp.CompletionItemKind
#: The units offered after a number: every atom, and the rates and speeds made of them.
UNITS = (*ATOMS, "/s", "/ms", "m/s", "cm/s", "mm/s", "deg/s", "rad/s")
_DECLARATIONS = {"task": "task", "object": "object", "motion": "motion", "plan": "plan"}
_ACTIONS = ("push", "pop", "pop best of", "close", "open", "set gain", "succeed", "fail", "log")
_DECLARED_KINDS = ("task", "object", "plan", "const", "phase")
_PARTIAL = re.compile(r"[A-Za-z_][A-Za-z0-9_]*$")
_PARTIAL_UNIT = re.compile(r"/?[A-Za-z_][A-Za-z0-9_]*(?:/[A-Za-z0-9_]*)*$|/$")
_EXPECTED = {"gain": RATE, "smooth": RATE, "control": FREQUENCY, "at": FREQUENCY}
_EXPECTED |= {"limit": TIME, "for": TIME, "within": TIME}


def _item(
    label: str,
    kind: lsp.CompletionItemKind,
    detail: str = "",
    doc: str = "",
    *,
    insert_text: str | None = None,
    sort_text: str | None = None,
) -> lsp.CompletionItem:
    return lsp.CompletionItem(
        label=label,
        kind=kind,
        detail=detail or None,
        documentation=lsp.MarkupContent(lsp.MarkupKind.Markdown, doc) if doc else None,
        insert_text=insert_text,
        sort_text=sort_text,
    )


def _keywords(words: tuple[str, ...] | list[str], detail: str = "keyword") -> list:
    return [_item(w, K.Keyword, detail) for w in words]


def _registry(statement: str) -> list:
    out = []
    for registry in describe.REGISTRIES.get(statement, ())[:1]:
        for sig in registry.values():
            out.append(_item(sig.name, K.Function, str(sig), describe.describe_signature(sig)))
    return out


def _declared(index: Index, kinds: tuple[str, ...]) -> list:
    out = []
    for sym in index.symbols.values():
        if sym.kind in kinds:
            out.append(_item(sym.name, _KIND_OF[sym.kind], sym.value or sym.kind))
    return out


_KIND_OF = {
    "task": K.Function,
    "object": K.Struct,
    "plan": K.Module,
    "const": K.Constant,
    "phase": K.Event,
}


def _robot(profile: RobotProfile | None, kinds: tuple[str, ...]) -> list:
    if profile is None:
        return []
    tables = {
        "group": (profile.joint_groups, K.Enum),
        "frame": (profile.frames, K.Reference),
        "camera": (profile.cameras, K.Interface),
        "gripper": (profile.grippers, K.Property),
    }
    out, seen = [], set()
    for kind in kinds:
        if kind not in tables:
            continue
        table, item_kind = tables[kind]
        for name in table:
            if name not in seen:
                seen.add(name)
                doc = describe.describe_robot_name(profile, name) or ""
                out.append(_item(name, item_kind, f"{kind} of {profile.name}", doc))
    return out


def _for_type(t: ParamType, index: Index, profile: RobotProfile | None) -> list:
    """The names a parameter of type ``t`` accepts."""
    options = t.options if isinstance(t, OneOf) else (t,)
    out = []
    for o in options:
        if isinstance(o, Ref):
            out += _declared(index, tuple(k for k in o.kinds if k in _DECLARED_KINDS))
            out += _robot(profile, o.kinds)
            if "color" in o.kinds:
                out += [_item(c, K.Color, "colour") for c in NAMED_COLORS]
        elif isinstance(o, Word):
            out += _keywords(o.words, "posture target")
        elif isinstance(o, Quantity):
            out += _declared(index, ("const",))
        elif isinstance(o, Offset):
            out += _declared(index, ("object",))
        elif isinstance(o, InFrame):
            out.append(_item("point", K.Function, "a point of a robot frame"))
    unique: dict[str, lsp.CompletionItem] = {}
    for item in out:
        unique.setdefault(item.label, item)
    return list(unique.values())


def _in_call(place: Place, sig: Signature, index: Index, profile: RobotProfile | None) -> list:
    call = place.call
    assert call is not None
    if call.keyword is not None and place.last == ":":
        p = sig.param(call.keyword)
        return _for_type(p.type, index, profile) if p is not None else []
    if place.last not in ("(", ","):
        return []
    out = []
    if not call.keywords and call.args < len(sig.params):
        out += _for_type(sig.params[call.args].type, index, profile)
    for p in sig.params[call.positional :]:
        if p.name not in call.keywords:
            doc = describe.describe_param(sig, p)
            out.append(
                _item(
                    f"{p.name}:",
                    K.Field,
                    p.type.name,
                    doc,
                    insert_text=f"{p.name}: ",
                    sort_text=f"0{p.name}",
                )
            )
    return out


def _units(expected: Dimension | None) -> list:
    out = []
    for u in UNITS:
        dim, factor = parse_unit(u)
        first = expected is not None and dim == expected
        detail = f"{dim.name}, ×{factor:g} {dim.si_unit}".rstrip()
        out.append(_item(u, K.Unit, detail, sort_text=("0" if first else "1") + u))
    return out


def _expected(place: Place, profile: RobotProfile | None) -> Dimension | None:
    """The dimension the number before the cursor should have, if the place says it."""
    call = place.call
    if call is not None and call.name is not None:
        sig = describe.call_signature(call.name, place.statement)
        name = call.keyword
        p = sig.param(name) if sig is not None and name else None
        if p is None and sig is not None and not call.keywords and call.args < len(sig.params):
            p = sig.params[call.args]
        types = (
            p.type.options
            if p is not None and isinstance(p.type, OneOf)
            else ((p.type,) if p is not None else ())
        )
        for t in types:
            if isinstance(t, Quantity) and t.dim != NUMBER:
                return t.dim
    for token in reversed(place.tokens[:-1]):
        if token.text in _EXPECTED:
            return _EXPECTED[token.text]
    return None


def _rule(place: Place, index: Index, profile: RobotProfile | None) -> list:
    last, before = place.last, place.before(2)
    if not place.in_actions:
        if last in (
            "when",
            "and",
            "or",
            "not",
            "(",
            "<",
            "<=",
            ">",
            ">=",
            "==",
            "!=",
            "+",
            "-",
            "*",
            "/",
        ):
            out = [
                _item(f.name, K.Function, str(f), describe.describe_signature(f))
                for f in FUNCTIONS.values()
            ]
            return out + _declared(index, ("const",)) + _keywords(["not", "since"])
        return _keywords(["and", "or", "for"])
    if last in (":", ","):
        out = _keywords(_ACTIONS, "action") + _keywords(["go to"], "action")
        return out + (_declared(index, ("task",)) if _popping(place) else [])
    if last in ("push", "pop", "after", "before") or (last == "gain" and before == "set"):
        return _declared(index, ("task",))
    if last in ("close", "open"):
        return _robot(profile, ("gripper",))
    if last == "to" and before == "go":
        return _declared(index, ("phase",))
    if before == "push":
        return _keywords(["after", "before"])
    if last == "go":
        return _keywords(["to"])
    if last == "set":
        return _keywords(["gain"])
    return []


def _popping(place: Place) -> bool:
    """A ``pop a, b`` is going on: after its comma, a task may follow."""
    for t in reversed(place.tokens[:-1]):
        if t.text in (":",) or t.text in _ACTIONS or t.text in ("push", "go", "set"):
            return t.text == "pop"
    return False


def _place_items(place: Place, index: Index, profile: RobotProfile | None) -> list:
    if place.after_number:
        return _units(_expected(place, profile))
    if place.statement is None:
        return _keywords(STATEMENT_KEYWORDS)
    call = place.call
    if call is not None:
        if call.name == "since":
            return _keywords(["push", "pop", "close", "open"]) + _rule(place, index, profile)
        if call.name is None and place.before(2) == "of":  # pop best of (a, b)
            return _declared(index, ("task",))
        sig = describe.call_signature(call.name, place.statement) if call.name else None
        if sig is not None:
            return _in_call(place, sig, index, profile)
        if place.statement in ("when", "on"):
            return _rule(place, index, profile)
        return _declared(index, ("const", "object"))
    n = len(place.tokens)
    s = place.statement
    if s in _DECLARATIONS and n == 3 and place.last == "=":
        return _registry(s)
    if s == "motion" and n == 1:
        return _declared(index, ("object",))
    if s == "avoid" and n == 1:
        return _registry("avoid")
    if s in ("task", "avoid") and place.last == ")":
        return _keywords(["gain"])
    if s == "robot" and n == 1:
        return [_item(r, K.Module, "robot profile") for r in available_robots()]
    if s == "camera" and (place.last in ("camera", ",")):
        return _robot(profile, ("camera",))
    if s == "view" and n == 1:
        return _robot(profile, ("frame",))
    if s == "camera" and place.last != "at":
        return _keywords(["at"])
    if s == "stack" and place.last in ("stack", ">"):
        return _declared(index, ("task",))
    if s == "on" and n == 1:
        return _keywords(["entry"])
    if s in ("when", "on"):
        return _rule(place, index, profile)
    if s == "const" and n >= 3:
        return _declared(index, ("const",))
    return []


def complete(doc: Document, offset: int) -> lsp.CompletionList:
    text = doc.text
    before = text[max(0, offset - 200) : offset]
    m = _PARTIAL_UNIT.search(before) or _PARTIAL.search(before)
    word_start = offset - (len(m.group()) if m else 0)
    begin = statement_start(doc.lines, doc.lines.position(offset)[0])
    place = place_at(text, begin, word_start)
    if not place.after_number and m and "/" in m.group():  # a '/' that is not a unit's
        name = _PARTIAL.search(before)
        word_start = offset - (len(name.group()) if name else 0)
        place = place_at(text, begin, word_start)
    items = _place_items(place, doc.index, describe.profile(doc.index.robot))
    rng = doc.lines
    a, b = rng.position(word_start), rng.position(offset)
    edit_range = lsp.Range(lsp.Position(*a), lsp.Position(*b))
    for item in items:
        item.text_edit = lsp.TextEdit(edit_range, item.insert_text or item.label)
        item.insert_text = None
    return lsp.CompletionList(is_incomplete=False, items=items)
