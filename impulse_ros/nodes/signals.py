"""
Stop signals recorded, never raised: SIGINT and SIGTERM end an executable with exit code 0.

Imported by the entry points before anything heavy (:mod:`.entry`), and by :func:`msgs.run`.
"""
from __future__ import annotations

import signal

__all__ = ['StopSignals', 'STOP_SIGNALS']

STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)   #: a request to stop: exit 0, quietly


class StopSignals:
    """Record the stop signals that arrive while an executable runs; never raise."""

    def __init__(self):
        self.received = []
        self._previous = {}

    def __call__(self, signum, frame):
        self.received.append(signum)

    def install(self):
        """
        Take over the stop signals (keeping what was there for :meth:`restore`).

        A SIGINT that came just before is a stop like any other: ``signal.signal`` first runs
        the handlers of pending signals, and Python's default one raises KeyboardInterrupt
        there, before any handler is changed; it is recorded and the handlers installed.
        """
        while True:
            try:
                self._previous = {s: signal.signal(s, self) for s in STOP_SIGNALS}
                return self
            except KeyboardInterrupt:
                self.received.append(signal.SIGINT)

    def restore(self):
        """Give the stop signals back; after a stop, ignore them while the process exits."""
        for s, handler in self._previous.items():
            # A second signal (a second Ctrl-C, launch's SIGTERM after its SIGINT) must not
            # turn the clean exit into a kill.
            signal.signal(s, signal.SIG_IGN if self.received else handler)
