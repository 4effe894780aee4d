"""
The executables' entry points: a stop signal is honoured from their first line on.

``ros2 run impulse_ros planner_node`` (a console script) imports only this small module
before it installs the stop handlers, and only then rclpy, the messages and the mechanics
(about a second on a small machine).  A SIGINT or SIGTERM that arrives meanwhile is
recorded, not a traceback, and :func:`msgs.run` then ends the executable quietly with
exit code 0, as it does for a stop at any later time.
"""
from __future__ import annotations

import signal

__all__ = ['StopSignals', 'STOP_SIGNALS', 'planner_main', 'sim_puck_main']

STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)   #: a request to stop: exit 0, quietly


class StopSignals:
    """Record the stop signals that arrive while an executable runs; never raise."""

    def __init__(self):
        self.received = []
        self._previous = {}

    def __call__(self, signum, frame):
        self.received.append(signum)

    def install(self):
        """Take over the stop signals (keeping what was there for :meth:`restore`)."""
        self._previous = {s: signal.signal(s, self) for s in STOP_SIGNALS}
        return self

    def restore(self):
        """Give the stop signals back; after a stop, ignore them while the process exits."""
        for s, handler in self._previous.items():
            # A second signal (a second Ctrl-C, launch's SIGTERM after its SIGINT) must not
            # turn the clean exit into a kill.
            signal.signal(s, signal.SIG_IGN if self.received else handler)


def planner_main(args=None):
    """Run the impulse_planner node (the ``planner_node`` executable)."""
    stop = StopSignals().install()
    # Imported only now, with the handlers in place: these imports take most of start-up.
    from .msgs import run
    from .planner_node import PlannerNode
    return run(PlannerNode, args, stop)


def sim_puck_main(args=None):
    """Run the sim_puck node (the ``sim_puck_node`` executable)."""
    stop = StopSignals().install()
    from .msgs import run
    from .sim_puck_node import SimPuckNode
    return run(SimPuckNode, args, stop)
