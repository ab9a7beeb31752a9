"""Fixtures of the language server's tests: the server under a real client, one per module."""

from __future__ import annotations

import asyncio
import os
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))  # for ``import lsp_editor``

import pytest_lsp
from lsp_editor import CAPABILITIES, ROOT, Editor, make_client
from lsprotocol import types as lsp
from pytest_lsp import ClientServerConfig, LanguageClient

CONFIG = ClientServerConfig(
    server_command=[sys.executable, "-m", "sotlang", "lsp"],
    client_factory=make_client,
    server_env={
        **os.environ,
        "PYTHONPATH": os.pathsep.join(p for p in (str(ROOT), os.environ.get("PYTHONPATH")) if p),
    },
)


@pytest_lsp.fixture(config=CONFIG, scope="module")
async def client(lsp_client: LanguageClient):
    await lsp_client.initialize_session(
        lsp.InitializeParams(capabilities=CAPABILITIES, root_uri=ROOT.as_uri())
    )
    # the workers load sotlang and the robot's model once; measure what follows, warm
    while not any("workers ready" in m.message for m in lsp_client.log_messages):
        await asyncio.wait_for(lsp_client.wait_for_notification(lsp.WINDOW_LOG_MESSAGE), 60)
    yield
    await lsp_client.shutdown_session()


@pytest.fixture(scope="module")
def editor(client: LanguageClient) -> Editor:
    e = Editor(client)
    client.editor = e  # type: ignore[attr-defined]
    return e


@pytest.fixture(scope="session")
def showcase() -> str:
    return (ROOT / "missions" / "grasp_while_walking.sot").read_text(encoding="utf-8")
