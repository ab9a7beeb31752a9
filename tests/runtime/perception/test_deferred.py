"""deferred: an attribute computed on first read, once, and the eager values left alone."""

from dataclasses import dataclass

import numpy as np
import pytest

from runtime.perception.deferred import construct, deferrable, deferred_key


@dataclass(frozen=True)
class _Pair:
    a: float
    b: np.ndarray


deferrable(_Pair, "b")


def test_an_eager_value_keeps_its_attribute():
    b = np.arange(3.0)
    pair = _Pair(1.0, b)
    assert pair.b is b and pair.a == 1.0


def test_a_deferred_attribute_is_computed_once_on_first_read():
    calls = []

    def make() -> np.ndarray:
        calls.append(1)
        return np.full(2, 7.0)

    pair = construct(_Pair, {"a": 2.0, deferred_key("b"): make})
    assert calls == []
    first = pair.b
    assert calls == [1] and np.array_equal(first, [7.0, 7.0])
    assert pair.b is first and calls == [1]
    assert pair == _Pair(2.0, first)  # the dataclass's eq reads it like any field


def test_construct_takes_the_state_given():
    b = np.zeros(2)
    pair = construct(_Pair, {"a": 4.0, "b": b})
    assert pair.a == 4.0 and pair.b is b and pair == _Pair(4.0, b)


def test_a_missing_value_is_an_error():
    with pytest.raises(AttributeError, match="neither a value nor a deferred one"):
        _ = construct(_Pair, {"a": 1.0}).b
    with pytest.raises(TypeError):
        _Pair(1.0)  # type: ignore[call-arg]  # the field keeps no default
