"""Run another checkout's ``benchmarks/bench_engine.py`` with that checkout's own code.

    python benchmarks/bench_tree.py TREE [bench_engine.py's arguments]

A speed goal is a ratio against an earlier commit measured in the same sitting (the machines
are shared and noisy). With sotlang installed in editable mode, ``PYTHONPATH=TREE`` is not
enough: the editable install's import finder comes before ``sys.path`` and would run this
checkout's code under the other's benchmark. This drops that finder, puts ``TREE`` first and
runs its benchmark, so that, e.g. (a worktree of the earlier commit in /tmp/base)::

    git worktree add /tmp/base a1d3f5d
    python benchmarks/bench_tree.py /tmp/base --runs kinematic/oracle --bare 3
    python benchmarks/bench_engine.py --runs kinematic/oracle --bare 3

compares the two in one sitting (alternate them, and run each more than once: a machine under
sustained load slows down).
"""

from __future__ import annotations

import runpy
import sys
from pathlib import Path


def main(argv: list[str]) -> None:
    if not argv or argv[0] in ("-h", "--help"):
        print(__doc__)
        return
    tree = Path(argv[0]).resolve()
    bench = tree / "benchmarks" / "bench_engine.py"
    if not bench.is_file():
        sys.exit(f"bench_tree: {tree} has no benchmarks/bench_engine.py")
    sys.meta_path[:] = [f for f in sys.meta_path if "editable" not in repr(f).lower()]
    sys.path.insert(0, str(tree))
    sys.argv = [str(bench), *argv[1:]]
    runpy.run_path(str(bench), run_name="__main__")


if __name__ == "__main__":
    main(sys.argv[1:])
