"""
The executables' entry points: a stop signal is honoured from their first line on.

``ros2 run impulse_ros planner_node`` (a console script) imports only this small module
before it installs the stop handlers, and only then rclpy, the messages and the mechanics
(about a second on a small machine).  A SIGINT or SIGTERM that arrives meanwhile is
recorded, not a traceback, and :func:`msgs.run` then ends the executable quietly with
exit code 0, as it does for a stop at any later time.
"""
from __future__ import annotations

from .signals import StopSignals

__all__ = ['planner_main', 'sim_puck_main']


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
