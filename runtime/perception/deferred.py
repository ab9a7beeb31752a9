"""Attributes of frozen values computed when first read: the same numbers, later or never.

The control loop reads an object's estimate every tick (200 Hz) but only its position: the
covariance the filter predicts with it, P⁻ = F P Fᵀ + Q (6, 6) (:mod:`kalman`), or the one a
held object's estimate carries, R_g P_g R_gᵀ (:mod:`held`), is read by tests, benchmarks and
the filter's own update, not by the tasks. A value made with :func:`construct` can hold the function
that computes such an attribute instead; the first read calls it (with the operands it captured
when the value was made, so the result is the one an eager computation gives, bit for bit) and
keeps the result. A value constructed normally holds its attribute in its ``__dict__``, which
shadows the (non-data) descriptor: reading it costs nothing more.

Functions given to :func:`construct` must capture arrays nobody writes afterwards (the filter's
states, the gripper poses: all replaced, never written in place). The first read is not
thread-safe; values are read in the control thread.
"""

from __future__ import annotations

from typing import Any, TypeVar

__all__ = ["DeferredAttribute", "construct", "deferrable", "deferred_key"]

T = TypeVar("T")

_PREFIX = "_deferred_"


class DeferredAttribute:
    """A class's attribute ``name`` computed on first read on the instances :func:`construct`
    made with a function for it."""

    def __init__(self, name: str) -> None:
        self.name = name
        self.key = _PREFIX + name

    def __get__(self, obj: object, objtype: type | None = None) -> Any:
        if obj is None:  # a class access (dataclasses looks for a default here): none
            raise AttributeError(self.name)
        state = obj.__dict__
        try:
            make = state.pop(self.key)
        except KeyError:
            raise AttributeError(
                f"{type(obj).__name__}.{self.name}: neither a value nor a deferred one"
            ) from None
        value = state[self.name] = make()
        return value


def deferrable(cls: type[T], name: str) -> type[T]:
    """Let :func:`construct` postpone attribute ``name`` of (frozen dataclass) ``cls``."""
    setattr(cls, name, DeferredAttribute(name))
    return cls


def deferred_key(name: str) -> str:
    """The key, in a :func:`construct` state, of the function that computes ``name``."""
    return _PREFIX + name


def construct(cls: type[T], state: dict[str, Any]) -> T:
    """A ``cls`` whose attributes are ``state`` (taken, not copied): field name -> value, or
    :func:`deferred_key` (name) -> the function computing that field when first read. Made
    without calling ``cls.__init__``: what a frozen dataclass's ``__init__`` does (set every
    field) without its per-field ``object.__setattr__`` calls (a third of the cost of an
    estimate made every control tick). Only for dataclasses without ``__post_init__``, and
    every field must be in ``state``, as itself or deferred."""
    obj = object.__new__(cls)
    object.__setattr__(obj, "__dict__", state)
    return obj
