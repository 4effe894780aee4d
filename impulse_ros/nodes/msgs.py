"""Conversions between messages and the mechanics' planar types; the executables' main."""
from __future__ import annotations

import math
import sys

from geometry_msgs.msg import Pose2D as Pose2DMsg
from geometry_msgs.msg import Quaternion
import rclpy
from rclpy.exceptions import InvalidParameterTypeException, InvalidParameterValueException
from rclpy.executors import ExternalShutdownException

from .signals import StopSignals
from ..goal.logic import goal_problem
from ..mechanics import Pose2D

CONFIGURATION_ERRORS = (ValueError, TypeError, InvalidParameterValueException,
                        InvalidParameterTypeException)


def yaw_to_quaternion(yaw):
    """Rotation about +z (REP-103) as a quaternion message."""
    return Quaternion(x=0.0, y=0.0, z=math.sin(0.5 * yaw), w=math.cos(0.5 * yaw))


def pose_from_msg(msg: Pose2DMsg) -> Pose2D:
    """
    Convert a Pose2D message; ValueError for NaN/Inf fields and for poses beyond the workspace.

    The workspace is a goal's (:func:`goal_problem`): a pose farther is no tracker's reading
    of an object on a table, and taken as one it moves the rest detector and the estimators
    by amounts that overflow.
    """
    x, y, theta = float(msg.x), float(msg.y), float(msg.theta)
    problem = goal_problem(x, y, theta, what='pose')
    if problem:
        raise ValueError(problem)
    return Pose2D(x, y, theta)


def pose_to_msg(pose: Pose2D) -> Pose2DMsg:
    """Convert a pose to a Pose2D message."""
    return Pose2DMsg(x=pose.x, y=pose.y, theta=pose.theta)


#: [s] a reception time older than this is not this host's system clock: the node's is used
RECEPTION_WINDOW = 10.0


def reception_seconds(clock, info):
    """
    Return when the middleware received a message [s] on ``clock``, from its message info.

    ``puck/pose`` is a ``geometry_msgs/Pose2D``, which carries no stamp: its arrival is its
    time.  The middleware's reception time does not wait for this node's executor, which
    may be late while a plan or a report holds the interpreter, so a track timed by it is
    not skewed by the node's own load.  It is on the system clock: under simulated time, or
    where the middleware gives none (or one not within RECEPTION_WINDOW of now), the time is
    ``clock``'s now.
    """
    now = clock.now().nanoseconds * 1e-9
    ns = (info or {}).get('received_timestamp', 0)
    if getattr(clock, 'ros_time_is_active', False) or ns <= 0:
        return now
    t = ns * 1e-9
    return t if now - RECEPTION_WINDOW < t <= now else now


def stamp_nanoseconds(stamp):
    """
    Convert a builtin_interfaces/Time to integer nanoseconds (exact, unlike float seconds).

    ValueError for a nanosec field of a second or more: such a stamp is malformed (the
    message type keeps nanosec below 10⁹), and read as it is it would name another time.
    """
    if int(stamp.nanosec) >= 1_000_000_000:
        raise ValueError(f'stamp nanosec {int(stamp.nanosec)} is not below 1e9')
    return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)


def _stopping(stop):
    """Whether a stop was requested (a signal, or rclpy's handler shut the context down)."""
    return bool(stop.received) or not rclpy.ok()


def run(node_factory, args=None, stop=None):
    """
    Run an executable's node: spin until SIGINT, SIGTERM or shutdown, then clean up.

    Only a failure to *construct* the node (an invalid parameter file or
    override) is an invalid configuration: it prints one line and exits 1.
    A stop signal at any time (while the node is built, spinning or being
    destroyed) ends it quietly with exit code 0, as a requested stop: the
    handlers installed here only record it, and rclpy's own (installed by
    ``rclpy.init``, chained to these) shut the context down, which wakes the
    executor and makes whatever was under way give up; errors raised by that
    give-up are the stop, not a failure; further stop signals are then ignored
    while the process exits.  ``stop``: the :class:`signals.StopSignals` an entry
    point installed before its imports (default: installed here).
    """
    stop = stop or StopSignals().install()
    try:
        return 0 if stop.received else _run(node_factory, args, stop)
    finally:
        stop.restore()


def _run(node_factory, args, stop):
    """:func:`run` from ``rclpy.init`` on; returns the exit code."""
    rclpy.init(args=args)
    node = None
    try:
        if stop.received:   # arrived during init, before rclpy's handlers
            return 0
        try:
            node = node_factory()
        except CONFIGURATION_ERRORS as exc:
            if _stopping(stop):
                return 0
            print(f'[{node_factory.__name__}] invalid configuration: {exc}', file=sys.stderr)
            return 1
        except Exception:   # noqa: B902 - a stop under construction is no failure
            if _stopping(stop):
                return 0
            raise
        if not _stopping(stop):
            _spin(node, stop)
    finally:
        if node is not None:
            _destroy(node, stop)
        rclpy.try_shutdown()
    return 0


def _spin(node, stop):
    """Spin ``node`` until the context is shut down; errors of a stop are the stop."""
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except Exception:   # noqa: B902 - e.g. a publish racing the shutdown of the context
        if not _stopping(stop):
            raise


def _destroy(node, stop):
    """Destroy ``node``; a stop signal that shut the context down meanwhile is no failure."""
    try:
        node.destroy_node()
    except Exception:   # noqa: B902
        if not _stopping(stop):
            raise
