"""Signal handling of a training run: SIGTERM behaves like Ctrl-C (``KeyboardInterrupt``), so
the trainer's interrupt path saves a usable model and config either way."""

from __future__ import annotations

import signal
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from types import FrameType


def _raise_interrupt(signum: int, frame: FrameType | None) -> None:
    raise KeyboardInterrupt(f"received signal {signal.Signals(signum).name}")


@contextmanager
def terminate_as_interrupt() -> Iterator[None]:
    """Within the block, SIGTERM raises ``KeyboardInterrupt`` (main thread only; elsewhere a no-op)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGTERM, _raise_interrupt)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


#: Whether an :func:`interrupts_deferred` block is open (main thread): an inner block then
#: leaves the holding, and the re-delivery, to the outermost one.
_deferring = False


@contextmanager
def interrupts_deferred() -> Iterator[None]:
    """Within the block, SIGINT and SIGTERM are held back and re-delivered as one
    ``KeyboardInterrupt`` at its end: a checkpoint or the final save is not cut short by
    Ctrl-C (a ``KeyboardInterrupt`` inside ``torch.save`` leaves its zip writer raising a
    ``RuntimeError`` instead, which no interrupt path catches). Re-entrant: a nested block
    holds nothing of its own."""
    global _deferring
    if threading.current_thread() is not threading.main_thread() or _deferring:
        yield
        return
    received: list[int] = []

    def hold(signum: int, frame: FrameType | None) -> None:
        received.append(signum)

    old_int = signal.signal(signal.SIGINT, hold)
    old_term = signal.signal(signal.SIGTERM, hold)
    _deferring = True
    try:
        yield
    finally:
        _deferring = False
        signal.signal(signal.SIGINT, old_int)
        signal.signal(signal.SIGTERM, old_term)
    if received:
        raise KeyboardInterrupt(f"received signal {signal.Signals(received[0]).name}")
