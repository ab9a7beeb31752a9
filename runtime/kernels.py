"""A notice when the runtime's compiled kernels compile (numba), so a first run is not silent.

The kernels (eq. (1) and (4), the stereo triangulation, the Kalman update, the oracle's
sighting) are ``numba.njit(cache=True)`` functions: the first run on a machine compiles them,
which takes about 40 s on 2 cores, and later runs load them from ``__pycache__`` in about a second.
numba broadcasts a ``"numba:compile"`` event when a dispatcher really compiles (its documented
event API, ``numba.core.event``); a load from the cache broadcasts none. :func:`on_compile`
listens for it while a block runs and calls ``notice`` once, at the first compile of a
function of ``package``.
"""

from __future__ import annotations

import contextlib
from collections.abc import Callable, Iterator

from numba.core import event

__all__ = ["on_compile"]


class _FirstCompile(event.Listener):
    def __init__(self, package: str, notice: Callable[[], None]) -> None:
        self._prefix = package + "."
        self._notice: Callable[[], None] | None = notice

    def on_start(self, ev: event.Event) -> None:
        function = getattr(ev.data.get("dispatcher"), "py_func", None)
        module = getattr(function, "__module__", "") or ""
        if self._notice is not None and (module + ".").startswith(self._prefix):
            notice, self._notice = self._notice, None
            notice()

    def on_end(self, ev: event.Event) -> None:
        pass


@contextlib.contextmanager
def on_compile(notice: Callable[[], None], package: str = "runtime") -> Iterator[None]:
    """Call ``notice()`` once if a compiled function of ``package`` compiles inside the block."""
    listener = _FirstCompile(package, notice)
    event.register("numba:compile", listener)
    try:
        yield
    finally:
        event.unregister("numba:compile", listener)
