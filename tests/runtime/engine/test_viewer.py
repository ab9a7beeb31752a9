"""--view opens MuJoCo's passive viewer on the run when a display exists (here a virtual one,
Xvfb), and a run without a display says so and goes on headless."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest

from runtime.engine.viewer import LiveViewer, display_available
from runtime.errors import MissingDependencyError

MISSION = (
    Path(__file__).resolve().parents[2] / "sotlang" / "fixtures" / "run" / "stand_and_succeed.sot"
)
PROBE = """
import sys
from pathlib import Path
from runtime.engine import RunOptions, run_mission
from runtime.engine.engine import Engine
import sotlang
from sotlang.compiler import compile_mission

seen = []
real_tick = Engine.tick
def tick(self):
    real_tick(self)
    seen.append(self.viewer is not None and self.viewer.running)
Engine.tick = tick
plan = compile_mission(sotlang.load(sys.argv[1]))
opts = RunOptions(out=Path(sys.argv[2]), mode="kinematic", perception="oracle", video=False,
                  frames=False, plots=False, view=True)
print("OUTCOME", run_mission(plan, opts)["outcome"], "VIEWER", all(seen) and len(seen) > 50)
"""


@pytest.fixture(scope="module")
def xvfb():
    if shutil.which("Xvfb") is None:
        pytest.skip("Xvfb is not installed (apt-get install xvfb)")
    display = f":{170 + os.getpid() % 50}"
    proc = subprocess.Popen(
        ["Xvfb", display, "-screen", "0", "800x600x24"],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    time.sleep(1.5)
    yield display
    proc.terminate()
    proc.wait(timeout=10)


def test_the_viewer_follows_the_run_on_a_display(xvfb, tmp_path):
    env = {**os.environ, "DISPLAY": xvfb}
    done = subprocess.run(
        [sys.executable, "-c", PROBE, str(MISSION), str(tmp_path)],
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert "OUTCOME success VIEWER True" in done.stdout, done.stdout + done.stderr


def test_without_a_display_the_viewer_says_what_is_missing(monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    assert not display_available()
    with pytest.raises(MissingDependencyError, match="--view needs a display"):
        LiveViewer(sim=None)  # type: ignore[arg-type]


def test_close_waits_for_the_viewer_thread_to_end():
    """close() asks the window to close, then joins the viewer's thread: GLFW's terminate at
    exit must not run while that thread still renders (the two deadlock)."""
    import threading

    stop = threading.Event()

    class Handle:  # what close() uses of mujoco.viewer's handle
        def close(self) -> None:
            stop.set()

    def render_loop() -> None:  # ends a little after it is asked to
        stop.wait()
        time.sleep(0.2)

    thread = threading.Thread(target=render_loop, daemon=True)
    thread.start()
    viewer = object.__new__(LiveViewer)
    viewer._handle, viewer._threads = Handle(), [thread]
    viewer.close()
    assert not thread.is_alive() and viewer._handle is None
