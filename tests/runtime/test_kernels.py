"""runtime.kernels: a notice at the first real compile of a package's kernel, none otherwise."""

from __future__ import annotations

import numpy as np
from numba import njit

from runtime.kernels import on_compile


def _kernel() -> object:
    """A fresh compiled function of this module (not cached: every call of this helper compiles
    anew at its first call)."""

    @njit(cache=False)
    def double(x: np.ndarray) -> np.ndarray:  # pragma: no cover - compiled
        return 2.0 * x

    return double


def test_the_first_compile_of_the_package_gives_one_notice() -> None:
    kernel = _kernel()
    notices: list[str] = []
    with on_compile(lambda: notices.append("compiling"), package=__name__):
        kernel(np.ones(3))
        kernel(np.ones(3, dtype=np.int64))  # a second signature compiles too: still one notice
    assert notices == ["compiling"]


def test_no_notice_when_nothing_compiles_or_another_package_does() -> None:
    kernel = _kernel()
    kernel(np.ones(3))  # compiled before the block
    notices: list[str] = []
    with on_compile(lambda: notices.append("compiling"), package=__name__):
        kernel(np.ones(3))
    with on_compile(lambda: notices.append("compiling"), package="not_" + __name__):
        _kernel()(np.ones(3))
    assert notices == []


def test_the_listener_is_gone_after_the_block() -> None:
    notices: list[str] = []
    with on_compile(lambda: notices.append("compiling"), package=__name__):
        pass
    _kernel()(np.ones(3))
    assert notices == []
