"""The Ray backend: the same work items as Ray tasks, on a local Ray or a cluster (``--address``).

Each :class:`~sotlang.sweep.work.WorkItem` becomes one task of :func:`run_item` with
``num_cpus=1`` and ``max_retries=0``: a task whose worker process dies fails alone
(``WorkerCrashedError``) and is recorded as that run's ``error``; it is not retried, so a run
that kills its worker cannot kill more. At most ``jobs`` tasks are in flight, so a run's
timeout is counted from its submission, which is its start when the cluster has at least
``jobs`` free CPUs; a task past it is cancelled (``ray.cancel(force=True)``).

Without ``--address`` a local Ray is started with ``jobs`` CPUs, on the loopback interface
only, and shut down at the end. On
a cluster every node needs sotlang installed and the sweep directory on a shared file system
(the runs write their directories where they run; the records come back to the driver, which
writes ``sweep.json``). A cluster at a loopback address (``127.0.0.1:6379``, one started on
this machine with ``ray start --head --node-ip-address 127.0.0.1``) is joined on the loopback
too: Ray would otherwise replace ``127.0.0.1`` with the machine's network address, where that
cluster does not listen. A Ray already initialised in this process (``ray.init()`` by the
caller) is used as it is, and left running.
"""

from __future__ import annotations

import importlib.util
import logging
import os
import sys
import time
from collections.abc import Callable, Sequence
from typing import Any

from sotlang.sweep.work import WorkItem, error_record, run_item, salvage_killed_run

__all__ = ["INSTALL_HINT", "RayMissing", "on_loopback", "require_ray", "run_ray"]

INSTALL_HINT = "pip install 'sotlang[ray]'"
_POLL_S = 0.5
_LOOPBACK_ONLY = "RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER"


class RayMissing(RuntimeError):
    """``--backend ray`` without Ray installed (exit code 2)."""


def require_ray() -> None:
    """RayMissing, with the command that installs it, unless ``ray`` can be imported."""
    try:
        found = importlib.util.find_spec("ray") is not None
    except (ImportError, ValueError):
        found = False
    if not found:
        raise RayMissing(
            f"the ray backend needs Ray, which is not installed; install it with: {INSTALL_HINT}"
        )


def on_loopback(address: str | None) -> bool:
    """Whether a sweep's Ray is on this machine alone: a local one (no ``--address``), or a
    cluster at a loopback address (``127.0.0.1:6379``, ``localhost:6379``, ``[::1]:6379``)."""
    if not address:
        return True
    host = address.split("://", 1)[-1].rsplit(":", 1)[0].strip("[]").lower()
    return host in ("localhost", "::1") or host.startswith("127.")


def _import_ray(loopback: bool) -> Any:
    """``ray``; a Ray on this machine alone (``loopback``) keeps every connection there.

    Ray gives its nodes the machine's network address, and turns a loopback ``--address`` into
    it, unless its cluster mode is off (``RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER=0``, read when
    ``ray`` is imported); a one-machine Ray needs no other address, so that is how a local
    sweep starts it and joins a cluster on the loopback.
    """
    require_ray()
    if loopback and "ray" not in sys.modules:
        os.environ.setdefault(_LOOPBACK_ONLY, "0")
    import ray

    return ray


def run_ray(
    items: Sequence[WorkItem],
    jobs: int,
    report: Callable[[dict[str, Any]], None],
    timeout: float | None = None,
    address: str | None = None,
) -> None:
    """Run ``items`` as Ray tasks, at most ``jobs`` at a time; ``report(record)`` as each ends."""
    ray = _import_ray(loopback=on_loopback(address))
    started_here = not ray.is_initialized()
    if started_here:
        kwargs: dict[str, Any] = {
            "include_dashboard": False,
            "log_to_driver": False,
            "logging_level": logging.WARNING,
        }
        if address:
            kwargs["address"] = address
        else:
            kwargs["num_cpus"] = jobs
        ray.init(**kwargs)
    task = ray.remote(num_cpus=1, max_retries=0)(run_item)
    pending = list(reversed(items))
    in_flight: dict[Any, tuple[WorkItem, float]] = {}
    cancelled: list[WorkItem] = []  # their log chunks are merged at the end
    try:
        while pending or in_flight:
            while pending and len(in_flight) < max(1, jobs):
                item = pending.pop()
                in_flight[task.remote(item)] = (item, time.monotonic())
            ready, _ = ray.wait(list(in_flight), num_returns=1, timeout=_POLL_S)
            for ref in ready:
                item, t0 = in_flight.pop(ref)
                try:
                    report(ray.get(ref))
                except Exception as exc:  # the task's worker died, or Ray lost it
                    reason = f"ray task failed: {type(exc).__name__}: {_first_line(exc)}"
                    report(error_record(item, reason, time.monotonic() - t0))
            now = time.monotonic()
            for ref, (item, t0) in list(in_flight.items()):
                if timeout is not None and now - t0 > timeout:
                    ray.cancel(ref, force=True)
                    del in_flight[ref]
                    cancelled.append(item)
                    report(error_record(item, f"timed out after {timeout:g} s", now - t0))
    finally:
        for ref, (item, _) in in_flight.items():
            ray.cancel(ref, force=True)
            cancelled.append(item)
        if started_here:
            ray.shutdown()
        for item in cancelled:  # on a shared file system, as the runs' directories are
            salvage_killed_run(item)


def _first_line(exc: Exception) -> str:
    text = str(exc).strip()
    return text.splitlines()[0] if text else ""
