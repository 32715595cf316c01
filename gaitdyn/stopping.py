"""Stopping cleanly on SIGINT and SIGTERM, whatever the process inherited.

A job started in the background by a non-interactive shell (``cmd &``, ``nohup``) inherits SIGINT
as ignored, and Python then installs no handler of its own; Python's default leaves SIGTERM killing
the process without unwinding. Inside :func:`stop_on_signals` either signal raises a
:class:`KeyboardInterrupt` in the main thread (:class:`Terminated` for SIGTERM), so outputs under
construction are removed and servers close. The ``gaitdyn`` command wraps every run in it and
exits 130 (SIGINT) or 143 (SIGTERM); the live replay server uses it as a library call too.
"""

from __future__ import annotations

import signal
import threading
from contextlib import contextmanager

__all__ = ["Terminated", "stop_on_signals"]


class Terminated(KeyboardInterrupt):
    """SIGTERM, delivered like Ctrl-C so that every ``except KeyboardInterrupt`` cleans up."""


def _terminate(signum, frame):
    raise Terminated


@contextmanager
def stop_on_signals():
    """SIGINT raises KeyboardInterrupt and SIGTERM :class:`Terminated` while the block runs.

    SIGINT gets Python's own handler back even when the process inherited it as ignored. The
    previous handlers are restored afterwards. Outside the main thread nothing is changed (signals
    are delivered to the main thread only).

    Examples
    --------
    >>> import signal
    >>> with stop_on_signals():
    ...     signal.getsignal(signal.SIGINT) is signal.default_int_handler
    True
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    saved = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
    signal.signal(signal.SIGINT, signal.default_int_handler)
    signal.signal(signal.SIGTERM, _terminate)
    try:
        yield
    finally:
        for s, handler in saved.items():
            signal.signal(s, handler if handler is not None else signal.SIG_DFL)
