"""Memoised pure helpers of the grounders, and one switch that empties them all.

The composer asks the same pure questions of a text many times (of a sentence, then of each
of its clauses, for every term of the lab): the word set of a text, its substance mentions,
whether a word set names a term's key word. `memoised(maxsize)` is `functools.lru_cache`
(bounded: untrusted input cannot grow it without limit) whose cache is registered, so that
`clear()` empties every one, e.g. before each pass of a throughput bench that must not time
cache hits. The bounds are sized for reuse within a rule and across a few hundred rules (a
few tens of MB at most when every entry holds a long text's words). Only functions of immutable arguments whose answer depends on nothing else
(no clock, no mutable state) may be memoised; callers get tuples or frozensets back, never
a shared mutable object.
"""

from __future__ import annotations

import weakref
from collections.abc import Callable
from functools import _lru_cache_wrapper, lru_cache
from typing import Any, TypeVar

T = TypeVar("T")

_CACHES: weakref.WeakSet[_lru_cache_wrapper[Any]] = weakref.WeakSet()


def memoised(maxsize: int) -> Callable[[Callable[..., T]], _lru_cache_wrapper[T]]:
    """`functools.lru_cache(maxsize)`, registered for `clear()`."""
    if maxsize <= 0:
        raise ValueError(f"maxsize must be positive, got {maxsize}")

    def wrap(fn: Callable[..., T]) -> _lru_cache_wrapper[T]:
        cached = lru_cache(maxsize=maxsize)(fn)
        _CACHES.add(cached)
        return cached

    return wrap


def clear() -> int:
    """Empty every registered cache; returns how many there were."""
    caches = list(_CACHES)
    for c in caches:
        c.cache_clear()
    return len(caches)
