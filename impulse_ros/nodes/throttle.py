"""
Log lines held back in a flood, decided before the logger is called.

rclpy's own ``throttle_duration_sec`` filters only after the logger has found its caller
(``inspect.getframeinfo``, which reads the source file: 0.4–0.6 ms a line, held back or not,
about what the rest of a refused command costs the sim, its DDS delivery included:
``benchmarks/bench_flood.py``), so a throttled flood costs as much as a logged one.
:class:`LogThrottle` decides first; what it holds back is counted and said with the next line
of its key, and every refusal stays on the diagnostics it is reported on.
"""
from __future__ import annotations

import time

__all__ = ['LogThrottle']


class LogThrottle:
    """
    Pass at most ``burst`` lines per key in each window of ``period`` [s]; count the rest.

    ``clock`` gives monotonic seconds.  Keys are few (refusal kinds, topic names): one window
    and one count of held lines is kept per key.
    """

    def __init__(self, period=1.0, burst=10, clock=time.monotonic):
        if not period > 0.0 or int(burst) < 1:
            raise ValueError(f'LogThrottle needs period > 0 and burst ≥ 1; got {period}, {burst}')
        self.period, self.burst, self.clock = float(period), int(burst), clock
        self._windows = {}   # key -> [window start [s], lines passed in it, lines held since]

    def admit(self, key):
        """
        Return None to hold a line of ``key`` back, else how many were held since its last line.

        A window opens with the first line of the key after the previous one closed.
        """
        now = self.clock()
        window = self._windows.get(key)
        if window is None or now - window[0] >= self.period:
            self._windows[key] = [now, 1, 0]
            return 0 if window is None else window[2]
        if window[1] < self.burst:
            window[1] += 1
            return 0
        window[2] += 1
        return None

    def line(self, key, text, note=''):
        """
        Return ``text`` to log, telling of the lines of ``key`` held back before it, or None.

        ``note`` says where the held lines went.  The caller logs it at its own severity
        (rclpy pins one severity per call site, so the logging stays there).
        """
        held = self.admit(key)
        return None if held is None else text + self.said(held, note)

    @staticmethod
    def said(held, note=''):
        """Return the suffix telling of ``held`` lines held back (``note``: where they went)."""
        return f' ({held} more like it since the last such line{note})' if held else ''
