"""The VS Code extension's files: valid JSON that points at itself, and a TextMate grammar that
highlights every keyword of the lark grammar and every built-in name of the registries.

The keywords and names are read from the grammar and the registries, so that adding one
without highlighting it fails here. The grammar is tried with a small tokenizer that works as
TextMate does on one line: at each place, the rule whose match starts first wins, the earlier
rule on a tie, and a rule's captures give the scopes of its parts.
"""

from __future__ import annotations

import json
import re
import shutil
import subprocess
from pathlib import Path
from typing import Any

import pytest

from sotlang import grammar
from sotlang.signatures import (
    CONSTRAINTS,
    FUNCTIONS,
    MOTIONS,
    PLANS,
    SHAPES,
    TARGETS,
    TASK_KINDS,
)

VSCODE = Path(__file__).resolve().parents[2] / "editors" / "vscode"
KEYWORDS = sorted(v for v in grammar.terminal_text().values() if v.isalpha())
CALLABLE = sorted(
    {n for r in (TASK_KINDS, TARGETS, FUNCTIONS, SHAPES, MOTIONS, PLANS, CONSTRAINTS) for n in r}
)


def _json(name: str) -> Any:
    return json.loads((VSCODE / name).read_text(encoding="utf-8"))


@pytest.fixture(scope="module")
def tm() -> dict[str, Any]:
    return _json("syntaxes/sotlang.tmLanguage.json")


def _rules(tm: dict[str, Any], patterns: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """The ``match`` rules of a pattern list, in order, with includes resolved."""
    out = []
    for p in patterns:
        if "include" in p:
            out += _rules(tm, [tm["repository"][p["include"].removeprefix("#")]])
        elif "patterns" in p:
            out += _rules(tm, p["patterns"])
        else:
            assert "match" in p, f"only one-line rules: {p}"
            out.append(p)
    return out


def tokens(tm: dict[str, Any], line: str) -> list[tuple[str, str]]:
    """(text, scope) of each scoped part of ``line``, as TextMate would tokenize it."""
    rules = [(re.compile(r["match"]), r) for r in _rules(tm, tm["patterns"])]
    out, pos = [], 0
    while pos < len(line):
        found = [
            (m.start(), i, m, r) for i, (rx, r) in enumerate(rules) if (m := rx.search(line, pos))
        ]
        if not found:
            break
        _, _, m, rule = min(found, key=lambda f: (f[0], f[1]))
        if "captures" in rule:
            for group, scope in sorted(rule["captures"].items(), key=lambda c: int(c[0])):
                if m.group(int(group)):
                    out.append((m.group(int(group)), scope["name"]))
        else:
            out.append((m.group(), rule["name"]))
        pos = max(m.end(), pos + 1)
    return out


def test_the_files_are_valid_json_and_point_at_each_other(tm: dict[str, Any]) -> None:
    package = _json("package.json")
    (language,) = package["contributes"]["languages"]
    (highlighting,) = package["contributes"]["grammars"]
    assert language["id"] == highlighting["language"] == "sotlang"
    assert language["extensions"] == [".sot"]
    assert highlighting["scopeName"] == tm["scopeName"] == "source.sotlang"
    assert (VSCODE / highlighting["path"]).resolve() == (
        VSCODE / "syntaxes/sotlang.tmLanguage.json"
    )
    config = _json(language["configuration"])
    assert config["comments"]["lineComment"] == "#"
    assert (VSCODE / package["main"]).is_file()
    assert "vscode-languageclient" in package["dependencies"]
    command = package["contributes"]["configuration"]["properties"]["sotlang.server.command"]
    assert command["default"] == ["sotlang", "lsp"]
    for rule in _rules(tm, tm["patterns"]):  # every regex compiles (the common subset)
        re.compile(rule["match"])


@pytest.mark.parametrize("word", KEYWORDS)
def test_every_keyword_of_the_grammar_is_highlighted(tm: dict[str, Any], word: str) -> None:
    ((text, scope),) = tokens(tm, word)
    assert text == word and scope.split(".")[0] in ("keyword", "storage"), scope


@pytest.mark.parametrize("word", KEYWORDS)
def test_a_keyword_after_a_number_is_no_unit(tm: dict[str, Any], word: str) -> None:
    found = tokens(tm, f"1 {word}")
    assert found[0] == ("1", "constant.numeric.sotlang")
    assert found[1][0] == word and "unit" not in found[1][1]


@pytest.mark.parametrize("name", CALLABLE)
def test_every_built_in_call_is_highlighted(tm: dict[str, Any], name: str) -> None:
    assert tokens(tm, f"{name}(")[0] == (name, "support.function.sotlang")


def test_numbers_with_units_strings_and_comments(tm: dict[str, Any]) -> None:
    line = 'object ball = sphere(radius: 4 cm, at: (1.4, -0.35, 1.0) m)  # the "ball"'
    found = tokens(tm, line)
    assert ("4", "constant.numeric.sotlang") in found
    assert ("cm", "keyword.other.unit.sotlang") in found
    assert ("m", "keyword.other.unit.sotlang") in found  # a tuple's unit
    assert ("radius", "variable.parameter.sotlang") in found
    assert ("at", "variable.parameter.sotlang") in found  # a keyword, here a parameter
    assert ("ball", "entity.name.type.sotlang") in found
    assert found[-1] == ('# the "ball"', "comment.line.number-sign.sotlang")
    found = tokens(tm, 'when time > 30 s: fail "no # comment here", log "a \\" quote"')
    assert ("s", "keyword.other.unit.sotlang") in found
    assert ('"no # comment here"', "string.quoted.double.sotlang") in found
    assert ('"a \\" quote"', "string.quoted.double.sotlang") in found
    for text, unit in (("gain 4 /s", "/s"), ("2 cm/s", "cm/s"), ("1e-3 rad", "rad")):
        assert (unit, "keyword.other.unit.sotlang") in tokens(tm, text)


def test_the_showcase_has_no_unscoped_word_but_names(tm: dict[str, Any]) -> None:
    """Every keyword, number and unit of the showcase gets a scope (names may go plain)."""
    text = (VSCODE.parents[1] / "missions" / "grasp_while_walking.sot").read_text()
    for line in text.splitlines():
        scoped = " ".join(t for t, _ in tokens(tm, line))
        for word in re.findall(r"\b[A-Za-z_]\w*\b", line.split("#")[0]):
            if word in KEYWORDS:
                assert re.search(rf"\b{word}\b", scoped), f"{word!r} in {line!r}"


#: Loads extension.js with stand-ins for ``vscode`` and ``vscode-languageclient/node``,
#: activates and deactivates it, and prints the clients it created as JSON.
HARNESS = """
const Module = require("module");
const made = [];
const fakes = {
  vscode: {
    workspace: {
      getConfiguration: () => ({ get: (key, fallback) => fallback }),
      onDidChangeConfiguration: () => ({ dispose() {} }),
    },
  },
  "vscode-languageclient/node": {
    LanguageClient: class {
      constructor(id, name, server, client) {
        this.record = { id, name, server, client, started: false, stopped: false };
        made.push(this.record);
      }
      async start() { this.record.started = true; }
      async stop() { this.record.stopped = true; }
    },
  },
};
const load = Module._load;
Module._load = function (request, ...rest) {
  return request in fakes ? fakes[request] : load.call(this, request, ...rest);
};
const extension = require(process.argv[2]);
const context = { subscriptions: [] };
extension.activate(context)
  .then(() => extension.deactivate())
  .then(() => console.log(JSON.stringify({ made, subscriptions: context.subscriptions.length })));
"""


@pytest.mark.skipif(shutil.which("node") is None, reason="needs Node.js")
def test_the_extension_starts_sotlang_lsp_for_sot_files(tmp_path: Path) -> None:
    harness = tmp_path / "harness.js"
    harness.write_text(HARNESS, encoding="utf-8")
    done = subprocess.run(
        ["node", str(harness), str(VSCODE / "extension.js")],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert done.returncode == 0, done.stderr
    report = json.loads(done.stdout)
    (client,) = report["made"]
    assert client["id"] == "sotlang" and client["started"] and client["stopped"]
    assert client["server"] == {"command": "sotlang", "args": ["lsp"]}  # no '--stdio' added
    languages = {s["language"] for s in client["client"]["documentSelector"]}
    assert languages == {"sotlang"}
    assert report["subscriptions"] == 1  # the restart on a change of sotlang.server.command
