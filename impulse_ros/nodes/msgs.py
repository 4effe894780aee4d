"""Conversions between messages and the mechanics' planar types; the executables' main."""
from __future__ import annotations

import math
import sys

from geometry_msgs.msg import Pose2D as Pose2DMsg
from geometry_msgs.msg import Quaternion
import rclpy
from rclpy.exceptions import InvalidParameterTypeException, InvalidParameterValueException
from rclpy.executors import ExternalShutdownException

from ..mechanics import Pose2D

CONFIGURATION_ERRORS = (ValueError, TypeError, InvalidParameterValueException,
                        InvalidParameterTypeException)


def yaw_to_quaternion(yaw):
    """Rotation about +z (REP-103) as a quaternion message."""
    return Quaternion(x=0.0, y=0.0, z=math.sin(0.5 * yaw), w=math.cos(0.5 * yaw))


def pose_from_msg(msg: Pose2DMsg) -> Pose2D:
    """Convert a Pose2D message; ValueError for NaN/Inf fields."""
    return Pose2D(float(msg.x), float(msg.y), float(msg.theta))


def pose_to_msg(pose: Pose2D) -> Pose2DMsg:
    """Convert a pose to a Pose2D message."""
    return Pose2DMsg(x=pose.x, y=pose.y, theta=pose.theta)


def stamp_nanoseconds(stamp):
    """Convert a builtin_interfaces/Time to integer nanoseconds (exact, unlike float seconds)."""
    return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)


def run(node_factory, args=None):
    """
    Run an executable's node: spin until Ctrl-C or shutdown, then clean up.

    Only a failure to *construct* the node (an invalid parameter file or
    override) is an invalid configuration: it prints one line and exits 1.
    """
    rclpy.init(args=args)
    try:
        try:
            node = node_factory()
        except CONFIGURATION_ERRORS as exc:
            print(f'[{node_factory.__name__}] invalid configuration: {exc}', file=sys.stderr)
            return 1
        try:
            rclpy.spin(node)
        except (KeyboardInterrupt, ExternalShutdownException):
            pass
        finally:
            node.destroy_node()
    finally:
        if rclpy.ok():
            rclpy.shutdown()
    return 0
