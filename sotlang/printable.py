"""Text from a mission made safe to print on a terminal: :func:`printable`, defined in
:mod:`runtime.reports.printable` (the run's report and paragraph need it on the runtime's
side, which never imports the language)."""

from runtime.reports.printable import printable

__all__ = ["printable"]
