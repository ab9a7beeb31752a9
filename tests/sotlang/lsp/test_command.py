"""``sotlang lsp`` as a command: its help, its exit codes, and a stdout that carries nothing
but the protocol's messages (the workers' own output must never reach it)."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest
from lsp_editor import ROOT

from sotlang.cli import main

ENV = {
    **os.environ,
    "PYTHONPATH": os.pathsep.join(p for p in (str(ROOT), os.environ.get("PYTHONPATH")) if p),
}


def _frame(message: dict) -> bytes:
    body = json.dumps({"jsonrpc": "2.0", **message}).encode("utf-8")
    return b"Content-Length: %d\r\n\r\n" % len(body) + body


def _messages(stdout: bytes) -> list[dict]:
    """The messages of an LSP byte stream; fails on anything that is not a framed message."""
    out = []
    while stdout:
        head, sep, rest = stdout.partition(b"\r\n\r\n")
        assert sep, stdout[:200]
        headers = dict(line.split(b": ", 1) for line in head.split(b"\r\n"))
        n = int(headers[b"Content-Length"])
        out.append(json.loads(rest[:n]))
        stdout = rest[n:]
    return out


def test_help_names_the_protocol() -> None:
    done = subprocess.run(
        [sys.executable, "-m", "sotlang", "lsp", "--help"],
        capture_output=True,
        text=True,
        env=ENV,
        timeout=60,
    )
    assert done.returncode == 0
    assert "usage: sotlang lsp" in done.stdout and "stdin/stdout" in done.stdout


def test_without_pygls_it_says_what_to_install(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setitem(sys.modules, "pygls", None)  # `import pygls` now fails
    assert main(["lsp"]) == 3
    assert "pip install 'sotlang[lsp]'" in capsys.readouterr().err


def test_a_session_writes_only_protocol_messages_and_exits_0() -> None:
    """initialize, open the showcase with a typo, shutdown, exit: stdout is LSP frames only,
    with lint's E201 among them, and the command exits 0 once the client says exit."""
    text = (ROOT / "missions" / "grasp_while_walking.sot").read_text(encoding="utf-8")
    text = text.replace("after e_theta", "after e_thta")
    uri = (ROOT / "missions" / "typo.sot").as_uri()
    session = [
        {"id": 1, "method": "initialize", "params": {"capabilities": {}, "processId": None}},
        {"method": "initialized", "params": {}},
        {
            "method": "textDocument/didOpen",
            "params": {
                "textDocument": {"uri": uri, "languageId": "sotlang", "version": 1, "text": text}
            },
        },
    ]
    server = subprocess.Popen(
        [sys.executable, "-m", "sotlang", "lsp"],
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        env=ENV,
    )
    assert server.stdin is not None and server.stdout is not None
    server.stdin.write(b"".join(_frame(m) for m in session))
    server.stdin.flush()
    received = b""
    while b'"E201"' not in received:  # the diagnostics of the typo
        chunk = server.stdout.read1(65536)
        assert chunk, "the server ended before publishing diagnostics"
        received += chunk
    server.stdin.write(_frame({"id": 2, "method": "shutdown"}) + _frame({"method": "exit"}))
    stdout, _ = server.communicate(timeout=60)  # closes stdin after flushing
    assert server.returncode == 0
    messages = _messages(received + stdout)
    replies = {m["id"]: m for m in messages if "id" in m and "method" not in m}
    assert "capabilities" in replies[1]["result"] and replies[2]["result"] is None
    published = [m for m in messages if m.get("method") == "textDocument/publishDiagnostics"]
    assert [d["code"] for d in published[0]["params"]["diagnostics"]] == ["E201"]
