"""Cancellation: a cooperative stop for long renders.

A caller (the service, a UI) makes a :class:`CancelToken`, runs the render
inside ``with token:``, and cancels it from any thread, or gives it a
deadline. The render stages call :func:`check` between units of work (glyph
batches, tile rows, scene items), so a cancelled render stops within one
unit and releases its memory; nothing else is needed from the kernels. With
no token active, :func:`check` costs one context-variable read.
"""

from __future__ import annotations

import contextvars
import threading
import time

__all__ = ["CancelToken", "Cancelled", "check"]


class Cancelled(RuntimeError):
    """The render was cancelled (by :meth:`CancelToken.cancel` or its deadline)."""


_CURRENT: contextvars.ContextVar[CancelToken | None] = contextvars.ContextVar("glyphmask_cancel", default=None)


class CancelToken:
    """A cancel flag with an optional deadline (``time.monotonic()`` seconds).

    >>> t = CancelToken()
    >>> with t:
    ...     check()          # nothing happens
    ...     t.cancel()
    ...     try:
    ...         check()
    ...     except Cancelled as e:
    ...         print(e)
    render cancelled
    """

    def __init__(self, deadline: float | None = None):
        self.deadline = deadline
        self._event = threading.Event()
        self._reset: list[contextvars.Token] = []

    @classmethod
    def after(cls, seconds: float) -> CancelToken:
        return cls(time.monotonic() + seconds)

    def cancel(self) -> None:
        self._event.set()

    @property
    def cancelled(self) -> bool:
        if self._event.is_set():
            return True
        if self.deadline is not None and time.monotonic() >= self.deadline:
            self._event.set()
            return True
        return False

    def check(self) -> None:
        if self.cancelled:
            raise Cancelled(
                "render cancelled"
                if self.deadline is None or time.monotonic() < self.deadline
                else "render cancelled: deadline passed"
            )

    def __enter__(self) -> CancelToken:
        self._reset.append(_CURRENT.set(self))
        return self

    def __exit__(self, *exc) -> None:
        _CURRENT.reset(self._reset.pop())


def check() -> None:
    """Raise :class:`Cancelled` if the active token (if any) was cancelled or ran past its deadline."""
    t = _CURRENT.get()
    if t is not None:
        t.check()
