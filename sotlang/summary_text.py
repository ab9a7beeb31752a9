"""The paragraph ``sotlang run`` prints at the end: :func:`describe`, defined in
:mod:`runtime.reports.summary_text` so that the run's report (``report.html``, written by the
runtime) shows the same text."""

from runtime.reports.summary_text import describe

__all__ = ["describe"]
