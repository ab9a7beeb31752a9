"""``--view``: MuJoCo's passive viewer on the running simulation, when a display exists.

The viewer runs in its own thread and window; the engine hands it the simulation's state at
about 30 Hz of simulated time (:meth:`LiveViewer.update`). Closing the window does not stop the
run: it goes on headless, and the run directory is written as always.
"""

from __future__ import annotations

import os
import threading
from typing import TYPE_CHECKING, Any

from runtime.errors import MissingDependencyError

if TYPE_CHECKING:
    from runtime.sim.simulation import Simulation

__all__ = ["LiveViewer", "display_available"]

_JOIN_TIMEOUT_S = 10.0  # a viewer thread that does not end by then is left to the daemon's fate


def display_available() -> bool:
    """Whether a window can be opened (an X11 or Wayland display is named)."""
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


class LiveViewer:
    """A passive viewer window on ``sim``, refreshed every ``1/rate`` s of simulated time."""

    def __init__(self, sim: Simulation, rate: float = 30.0) -> None:
        if not display_available():
            raise MissingDependencyError(
                "--view needs a display: neither DISPLAY nor WAYLAND_DISPLAY is set "
                "(on a headless machine, run without --view and watch video.mp4)"
            )
        import mujoco.viewer

        world = sim.world
        before = set(threading.enumerate())
        self._handle: Any = mujoco.viewer.launch_passive(
            world.model, world.data, show_left_ui=False, show_right_ui=False
        )
        # the viewer's own thread (launch_passive does not return it), joined by close()
        self._threads = [t for t in threading.enumerate() if t not in before]
        self._period = 1.0 / rate
        self._next = 0.0

    @property
    def running(self) -> bool:
        return bool(self._handle is not None and self._handle.is_running())

    def update(self, t: float) -> None:
        """Show the state at time ``t`` (s) if a refresh is due and the window is open."""
        if t + 1e-9 < self._next or not self.running:
            return
        self._next += self._period
        self._handle.sync()

    def close(self) -> None:
        """Close the window and wait for the viewer's thread to end: at exit, GLFW's
        ``terminate`` (which mujoco.viewer registers with atexit) must not run while that
        thread still renders, or the two deadlock and the process never exits."""
        if self._handle is not None:
            self._handle.close()
            self._handle = None
            for thread in self._threads:
                thread.join(timeout=_JOIN_TIMEOUT_S)
