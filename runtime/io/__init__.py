"""The run directory's files: the events log, the per-tick log and the summary."""

from runtime.io.events import EventLog, read_events
from runtime.io.summary import write_json_atomic
from runtime.io.ticklog import TickLog

__all__ = ["EventLog", "TickLog", "read_events", "write_json_atomic"]
