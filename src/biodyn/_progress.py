"""Progress bars for long loops: tqdm on stderr, never on stdout (JSON stays clean).

``progress(iterable, desc)`` shows a bar when stderr is a terminal, or always when the
environment sets ``BIODYN_PROGRESS=1`` (``BIODYN_PROGRESS=0`` turns bars off); without tqdm it
returns the iterable unchanged.

``with time_limit(seconds):`` sets a deadline (``--time-limit``) that the long loops check at
their chunk or generation boundaries with :func:`check_time_limit`: past it, the run stops with a
:class:`~biodyn.errors.ResourceError` before anything is written (no signals, no threads killed).

A forked child process gets a lock of its own for tqdm (:func:`_fresh_tqdm_lock_after_fork`):
tqdm's class-wide write lock is made once per process tree, so a child forked while the lock
was held (tqdm's monitor thread takes it every 10 s; a sibling killed while writing a bar never
gives its shared semaphore back) would otherwise wait for it for ever at its first bar.
"""

from __future__ import annotations

import contextlib
import os
import sys
import threading
import time
from collections.abc import Iterable, Iterator
from contextvars import ContextVar
from typing import Any, TypeVar

from biodyn.errors import ResourceError

__all__ = ["check_time_limit", "progress", "progress_bar", "progress_enabled", "time_limit"]

#: ``(limit in seconds, monotonic start)`` of the active ``--time-limit``, or ``None``
_DEADLINE: ContextVar[tuple[float, float] | None] = ContextVar("biodyn_deadline", default=None)


@contextlib.contextmanager
def time_limit(seconds: float | None) -> Iterator[None]:
    """Within the block, :func:`check_time_limit` raises once ``seconds`` have passed
    (``None``: no limit)."""
    if seconds is None:
        yield
        return
    token = _DEADLINE.set((float(seconds), time.monotonic()))
    try:
        yield
    finally:
        _DEADLINE.reset(token)


def check_time_limit(what: str, done: str) -> None:
    """Raise :class:`ResourceError` if the active time limit has passed.

    ``what`` names the run (``montecarlo``), ``done`` says how far it got and what is kept
    (``3 of 10 chunks done; nothing written``). Called at chunk or generation boundaries, in the
    thread that set the limit.
    """
    deadline = _DEADLINE.get()
    if deadline is None:
        return
    limit, start = deadline
    elapsed = time.monotonic() - start
    if elapsed > limit:
        raise ResourceError(
            f"{what} stopped after {elapsed:.3g} s (--time-limit {limit:g}): {done}"
        )


T = TypeVar("T")


def _fresh_tqdm_lock_after_fork() -> None:
    """In a forked child: give tqdm a new write lock and no monitor thread (see module docstring).

    The inherited lock may be held for ever: by a thread of the parent (tqdm's monitor) that
    does not exist in the child, or, for its ``multiprocessing`` semaphore, by a sibling process
    that was killed while writing. Bars of sibling processes may then interleave on stderr;
    they no longer block. Nothing is done if the parent never imported tqdm.
    """
    std = sys.modules.get("tqdm.std")
    if std is None:
        return
    std.tqdm.set_lock(threading.RLock())
    std.tqdm.monitor = None  # the monitor thread was not copied; a new bar starts one


if hasattr(os, "register_at_fork"):  # POSIX
    os.register_at_fork(after_in_child=_fresh_tqdm_lock_after_fork)


def progress_enabled() -> bool:
    """Whether bars are shown (``BIODYN_PROGRESS`` or an interactive stderr)."""
    env = os.environ.get("BIODYN_PROGRESS")
    if env is not None:
        return env.strip() not in ("", "0", "false", "no")
    return bool(getattr(sys.stderr, "isatty", lambda: False)())


def progress_bar(
    total: int, desc: str, *, unit: str = "it", enabled: bool | None = None
) -> Any | None:
    """A tqdm bar on stderr counting to ``total`` (``.update(k)``, ``.close()``), or ``None``
    when disabled (``enabled=None``: see the module docstring) or tqdm is missing."""
    on = progress_enabled() if enabled is None else enabled
    if not on:
        return None
    try:
        from tqdm import tqdm
    except ImportError:  # pragma: no cover - tqdm is a base dependency
        return None
    return tqdm(total=total, desc=desc or None, unit=unit, file=sys.stderr, leave=False)


def progress(
    iterable: Iterable[T],
    desc: str,
    total: int | None = None,
    enabled: bool | None = None,
    *,
    unit: str = "it",
) -> Iterator[T]:
    """``iterable`` wrapped in a tqdm bar on stderr when enabled (see module docstring)."""
    on = progress_enabled() if enabled is None else enabled
    if not on:
        yield from iterable
        return
    try:
        from tqdm import tqdm
    except ImportError:  # pragma: no cover - tqdm is a base dependency
        yield from iterable
        return
    yield from tqdm(iterable, desc=desc, total=total, unit=unit, file=sys.stderr, leave=False)
