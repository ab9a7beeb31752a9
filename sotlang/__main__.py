"""``python -m sotlang``: the same as the ``sotlang`` command."""

from sotlang.cli import main

raise SystemExit(main())
