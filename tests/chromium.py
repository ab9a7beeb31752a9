"""Headless Chromium driven over the DevTools protocol through a pipe, for the page tests.

``--remote-debugging-pipe`` makes Chromium read protocol messages from its file descriptor 3
and write its answers and events to descriptor 4, each message JSON ended by a NUL byte: no
WebSocket, no port, no library (Playwright's own browser download is not available here;
Debian's ``chromium`` is). :class:`Browser` sends commands to one page (a flattened session) and
keeps every event it receives, so that a test reads the console, the exceptions and the
network requests after the fact.
"""

from __future__ import annotations

import base64
import fcntl
import json
import os
import shutil
import subprocess
import tempfile
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

__all__ = [
    "Browser",
    "LoadedPage",
    "chromium_path",
    "drawn_fraction",
    "file_url",
    "load_page",
    "open_browser",
]

FLAGS = (
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
    "--no-default-browser-check",
    "--remote-debugging-pipe",
)


def chromium_path() -> str | None:
    for name in ("chromium", "chromium-browser", "google-chrome"):
        found = shutil.which(name)
        if found:
            return found
    return None


class Browser:
    def __init__(self, process: subprocess.Popen[bytes], to_browser: int, from_browser: int):
        self.process = process
        self._out = to_browser
        self._in = from_browser
        self._buffer = b""
        self._next_id = 0
        self.events: list[dict[str, Any]] = []
        self.session: str | None = None

    # --- the protocol ---------------------------------------------------------------------

    def _send(self, method: str, params: dict[str, Any] | None, session: str | None) -> int:
        self._next_id += 1
        message: dict[str, Any] = {"id": self._next_id, "method": method, "params": params or {}}
        if session:
            message["sessionId"] = session
        os.write(self._out, json.dumps(message).encode() + b"\0")
        return self._next_id

    def _receive(self, timeout: float) -> dict[str, Any]:
        deadline = time.monotonic() + timeout
        while b"\0" not in self._buffer:
            if time.monotonic() > deadline:
                raise TimeoutError("Chromium did not answer")
            import select

            ready, _, _ = select.select([self._in], [], [], 0.2)
            if ready:
                chunk = os.read(self._in, 1 << 20)
                if not chunk:
                    raise ConnectionError("Chromium closed its pipe")
                self._buffer += chunk
        raw, self._buffer = self._buffer.split(b"\0", 1)
        return json.loads(raw)  # type: ignore[no-any-return]

    def call(
        self,
        method: str,
        params: dict[str, Any] | None = None,
        *,
        browser: bool = False,
        timeout: float = 30.0,
    ) -> dict[str, Any]:
        """Send a command (to the page's session unless ``browser``) and return its result."""
        wanted = self._send(method, params, None if browser else self.session)
        deadline = time.monotonic() + timeout
        while True:
            message = self._receive(max(0.1, deadline - time.monotonic()))
            if message.get("id") == wanted:
                if "error" in message:
                    raise RuntimeError(f"{method}: {message['error']}")
                return message.get("result", {})  # type: ignore[no-any-return]
            if "method" in message:
                self.events.append(message)

    def wait_for(self, method: str, timeout: float = 30.0) -> dict[str, Any]:
        """The first event ``method`` (already received, or the next to come)."""
        for event in self.events:
            if event["method"] == method:
                return event
        deadline = time.monotonic() + timeout
        while True:
            message = self._receive(max(0.1, deadline - time.monotonic()))
            if "method" in message:
                self.events.append(message)
                if message["method"] == method:
                    return message

    # --- what a test does -----------------------------------------------------------------

    domains = ("Page", "Runtime", "Log", "Network")

    def open_page(self, width: int = 1400, height: int = 900) -> None:
        target = self.call("Target.createTarget", {"url": "about:blank"}, browser=True)
        attached = self.call(
            "Target.attachToTarget",
            {"targetId": target["targetId"], "flatten": True},
            browser=True,
        )
        self.session = attached["sessionId"]
        for domain in self.domains:
            self.call(f"{domain}.enable")
        self.call(
            "Emulation.setDeviceMetricsOverride",
            {"width": width, "height": height, "deviceScaleFactor": 1, "mobile": False},
        )

    def navigate(self, url: str, timeout: float = 30.0) -> None:
        self.events.clear()
        self.call("Page.navigate", {"url": url})
        self.wait_for("Page.loadEventFired", timeout)

    def evaluate(self, expression: str) -> Any:
        result = self.call(
            "Runtime.evaluate",
            {"expression": expression, "returnByValue": True, "awaitPromise": True},
        )
        if "exceptionDetails" in result:
            raise RuntimeError(f"{expression}: {result['exceptionDetails']}")
        return result["result"].get("value")

    def screenshot(self, clip: dict[str, float] | None = None) -> bytes:
        params: dict[str, Any] = {"format": "png", "captureBeyondViewport": True}
        if clip:
            params["clip"] = {**clip, "scale": 1}
        return base64.b64decode(self.call("Page.captureScreenshot", params)["data"])

    def console_problems(self) -> list[str]:
        """Every console error or warning, uncaught exception and error log entry so far."""
        found = []
        for e in self.events:
            p = e.get("params", {})
            if e["method"] == "Runtime.consoleAPICalled" and p.get("type") in (
                "error",
                "warning",
                "assert",
            ):
                found.append(f"console.{p['type']}: {[a.get('value') for a in p.get('args', [])]}")
            elif e["method"] == "Runtime.exceptionThrown":
                found.append(f"exception: {p.get('exceptionDetails')}")
            elif e["method"] == "Log.entryAdded" and p["entry"].get("level") in (
                "error",
                "warning",
            ):
                found.append(f"log {p['entry']['level']}: {p['entry'].get('text')}")
        return found

    def click(self, x: float, y: float, count: int = 1) -> None:
        """A real mouse click at page coordinates in the viewport (CSS px)."""
        for kind in ("mousePressed", "mouseReleased"):
            self.call("Input.dispatchMouseEvent", {"type": kind, "x": x, "y": y,
                      "button": "left", "clickCount": count})  # fmt: skip

    def mouse(self, kind: str, x: float, y: float, buttons: int = 0) -> None:
        """A mouse event at viewport coordinates: ``mouseMoved`` (``buttons`` 1 while the left
        button is held), ``mousePressed``, ``mouseReleased`` (of the left button)."""
        pressing = kind in ("mousePressed", "mouseReleased")
        params: dict[str, Any] = {
            "type": kind,
            "x": x,
            "y": y,
            "button": "left" if pressing or buttons else "none",
            "buttons": buttons,
        }
        if pressing:
            params["clickCount"] = 1
        self.call("Input.dispatchMouseEvent", params)

    def requests(self) -> list[str]:
        """The URLs the page asked for (the page itself first)."""
        return [
            e["params"]["request"]["url"]
            for e in self.events
            if e["method"] == "Network.requestWillBeSent"
        ]


@contextmanager
def open_browser() -> Iterator[Browser]:
    """A headless Chromium with a fresh profile, ended (by its process id) on exit."""
    path = chromium_path()
    if path is None:
        raise FileNotFoundError("no chromium: apt-get install chromium")
    # each end the child keeps, on a descriptor of 10 or more, so that dup2 onto 3 and 4 is
    # never onto itself (which would keep close-on-exec set); every other descriptor of this
    # process is close-on-exec (PEP 446), so close_fds=False passes 3 and 4 alone
    to_child_r, to_child_w = os.pipe()
    from_child_r, from_child_w = os.pipe()
    child_r = fcntl.fcntl(to_child_r, fcntl.F_DUPFD_CLOEXEC, 10)
    child_w = fcntl.fcntl(from_child_w, fcntl.F_DUPFD_CLOEXEC, 10)
    os.close(to_child_r)
    os.close(from_child_w)

    def fds() -> None:  # in the child, before exec
        os.dup2(child_r, 3)
        os.dup2(child_w, 4)

    with tempfile.TemporaryDirectory(prefix="sot-chromium-") as profile:
        process = subprocess.Popen(
            [path, *FLAGS, f"--user-data-dir={profile}", "about:blank"],
            stdin=subprocess.DEVNULL,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            preexec_fn=fds,
            close_fds=False,
        )
        os.close(child_r)
        os.close(child_w)
        browser = Browser(process, to_child_w, from_child_r)
        try:
            yield browser
        finally:
            os.close(to_child_w)
            os.close(from_child_r)
            process.terminate()
            try:
                process.wait(10)
            except subprocess.TimeoutExpired:
                process.kill()
                process.wait()


def file_url(path: Path) -> str:
    return path.resolve().as_uri()


@dataclass(frozen=True)
class LoadedPage:
    """What loading a page showed: how long it took (the navigation to its load event, wall
    clock, and the page's own ``data-ready`` mark, ms from the navigation's start, set when
    its script has drawn everything), the console's problems and every URL it asked for."""

    load_s: float
    ready_ms: float | None
    problems: list[str]
    requests: list[str]


def load_page(browser: Browser, path: Path) -> LoadedPage:
    t0 = time.perf_counter()
    browser.navigate(file_url(path))
    load_s = time.perf_counter() - t0
    ready = browser.evaluate("document.documentElement.dataset.ready || null")
    return LoadedPage(
        load_s,
        float(ready) if ready is not None else None,
        browser.console_problems(),
        browser.requests(),
    )


def element_box(browser: Browser, selector: str) -> dict[str, float]:
    """The page coordinates (CSS px) of the first element ``selector`` matches."""
    box = browser.evaluate(
        f"(() => {{ const r = document.querySelector({json.dumps(selector)})"
        ".getBoundingClientRect(); return {x: r.left + scrollX, y: r.top + scrollY, "
        "width: r.width, height: r.height}; })()"
    )
    return {k: float(v) for k, v in box.items()}


def drawn_fraction(png: bytes) -> tuple[float, float]:
    """Of a screenshot: the fraction of pixels that are not the white background, and the
    fraction that are coloured (not grey: a plot's lines, not its frame or its text)."""
    import cv2
    import numpy as np

    image = cv2.imdecode(np.frombuffer(png, np.uint8), cv2.IMREAD_COLOR).astype(int)
    not_white = (image < 245).any(axis=2)
    coloured = (image.max(axis=2) - image.min(axis=2)) > 60
    return float(not_white.mean()), float(coloured.mean())
