"""All cores for big batches: one process-wide pool of helper threads for the kernels, shared by every caller.

The kernels release the GIL (kernels/_jit.py: nogil), so a batch split into parts of about equal work and
run as one kernel call per part on several threads scales with the cores. The caller's thread runs one part
itself; helpers come from a budget of ``cores() - 1`` tokens that every fan-out in the process draws from
without waiting, so concurrent callers (the service's render threads, which also hold a token each while a
render runs: :func:`occupy`) never run more kernel threads in all than there are cores. A batch too small to
gain (config.PARALLEL_*_WORK per thread) stays on the caller's thread: no hop, no token.
"""

from __future__ import annotations

import contextvars
import os
import threading
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import Future, ThreadPoolExecutor
from contextlib import contextmanager

import numpy as np
from numpy.typing import ArrayLike

from . import check

__all__ = ["check_threads", "cores", "occupy", "plan", "run_parts", "split_even"]

#: Largest ``threads=`` accepted (more than any machine's cores gains nothing; the pool has cores() - 1).
MAX_THREADS = 1024


def cores() -> int:
    """CPU cores this process may run on."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not on Linux
        return max(1, os.cpu_count() or 1)


_lock = threading.Lock()
_spare = cores() - 1  # helper tokens free now
_pool: ThreadPoolExecutor | None = None


def _after_fork() -> None:
    """A forked child has none of the parent's threads: a new pool when first needed, every token free."""
    global _lock, _spare, _pool
    _lock, _spare, _pool = threading.Lock(), cores() - 1, None


if hasattr(os, "register_at_fork"):
    os.register_at_fork(after_in_child=_after_fork)


def check_threads(threads: object) -> int | None:
    """``threads=``: None (all cores for work large enough to gain) or a count >= 1; ValueError names it."""
    if threads is None:
        return None
    return check.integer(threads, "threads", 1, MAX_THREADS)


def plan(threads: int | None, work: float, per_thread: float) -> int:
    """Threads wanted for ``work`` (any unit): ``threads`` (at most cores()), or with None one per
    ``per_thread`` of work, at most cores(). 1: stay on the caller's thread."""
    n = cores()
    if threads is not None:
        return max(1, min(threads, n))
    return max(1, min(n, int(work // per_thread))) if per_thread > 0 else n


def _take(k: int) -> int:
    global _spare
    with _lock:
        got = max(0, min(k, _spare))
        _spare -= got
    return got


def _give(k: int) -> None:
    global _spare
    with _lock:
        _spare += k


@contextmanager
def occupy() -> Iterator[None]:
    """Count the calling thread as a busy core while inside (the service's render threads): fan-outs elsewhere
    then get one helper fewer, so N renders at once on N cores run single-threaded and one render alone gets
    every core. Never waits: with no token free it counts nothing."""
    got = _take(1)
    try:
        yield
    finally:
        _give(got)


def run_parts(want: int, split: Callable[[int], Sequence], fn: Callable) -> list:
    """``fn(*part)`` for each part of ``split(k)`` (k parts, k <= ``want`` as helper tokens allow), the first
    on this thread and the others on the pool; their results in order. An error is raised once every part
    has ended (the first part's that failed), so no helper still writes into the caller's arrays.

    Helpers run in a copy of the caller's context (its cancel token: glyphmask.cancel)."""
    global _pool
    extra = _take(want - 1) if want > 1 else 0
    try:
        parts = split(extra + 1)
        if len(parts) <= 1 or not extra:
            return [fn(*p) for p in parts]
        if _pool is None:
            with _lock:
                if _pool is None:
                    _pool = ThreadPoolExecutor(max_workers=max(1, cores() - 1), thread_name_prefix="glyphmask-core")
        ctx = contextvars.copy_context()
        futs: list[Future] = [_pool.submit(ctx.copy().run, fn, *p) for p in parts[1:]]
        first: BaseException | None = None
        out = []
        try:
            out.append(fn(*parts[0]))
        except BaseException as e:
            first = e
        for f, p in zip(futs, parts[1:]):
            try:
                # A part no helper has started yet runs here: a fan-out nested in a helper's part never waits
                # on a pool whose threads all wait themselves.
                out.append(fn(*p) if f.cancel() else f.result())
            except BaseException as e:
                first = first or e
        if first is not None:
            raise first
        return out
    finally:
        _give(extra)


def split_even(weights: ArrayLike, k: int) -> list[tuple[int, int]]:
    """Index ranges [lo, hi) covering len(weights) items in ``k`` contiguous parts of about equal weight.

    >>> split_even([1, 1, 1, 1, 4], 2)
    [(0, 4), (4, 5)]
    """
    w = np.asarray(weights, np.float64)
    n = w.size
    if k <= 1 or n <= 1:
        return [(0, n)]
    c = np.cumsum(w)
    cuts = np.searchsorted(c, c[-1] * np.arange(1, k) / k, side="left") + 1
    bounds = [0, *sorted({int(min(max(x, 1), n - 1)) for x in cuts}), n]
    return [(a, b) for a, b in zip(bounds, bounds[1:]) if b > a]
