"""The language server of sotlang (``sotlang lsp``): what lint says, where an editor shows it.

Modules, one concept each; only :mod:`~sotlang.lsp.server` knows pygls:

* :mod:`~sotlang.lsp.positions` — offsets <-> LSP positions (UTF-16 by default);
* :mod:`~sotlang.lsp.documents` — the open documents, and offsets carried over edits;
* :mod:`~sotlang.lsp.worker`, :mod:`~sotlang.lsp.lanes`, :mod:`~sotlang.lsp.process` — lint
  and fmt in worker processes, the newest version of each document only;
* :mod:`~sotlang.lsp.index` — names, uses and outline of an analysed text;
* :mod:`~sotlang.lsp.convert`, :mod:`~sotlang.lsp.fixes` — lint's diagnostics as LSP ones,
  and the quick fixes of their "did you mean";
* :mod:`~sotlang.lsp.context`, :mod:`~sotlang.lsp.describe`, :mod:`~sotlang.lsp.hover`,
  :mod:`~sotlang.lsp.completion`, :mod:`~sotlang.lsp.navigation` — the requests.

It needs the ``lsp`` extra (``pip install 'sotlang[lsp]'``: pygls and lsprotocol). Nothing in
``sotlang lint`` imports this package.
"""

from __future__ import annotations

__all__ = ["MISSING", "main"]

#: What ``sotlang lsp`` says when pygls or lsprotocol is not installed.
MISSING = (
    "sotlang lsp needs pygls and lsprotocol, which are not installed; "
    "install them with: pip install 'sotlang[lsp]'"
)


def main() -> int:
    """Run the server over stdio; 3 (a missing dependency, as for ``run``) without pygls."""
    import sys

    try:
        import lsprotocol  # noqa: F401
        import pygls  # noqa: F401
    except ImportError as exc:
        print(f"{MISSING} ({exc})", file=sys.stderr)
        return 3
    from sotlang.lsp.server import serve

    return serve()
