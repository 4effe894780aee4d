"""Small conversions between messages and the mechanics' planar types."""

from __future__ import annotations

import math
import sys

from geometry_msgs.msg import Pose2D as Pose2DMsg
from geometry_msgs.msg import Quaternion
import rclpy

from ..mechanics import Pose2D


def yaw_to_quaternion(yaw):
    """Rotation about +z (REP-103) as a quaternion message."""
    return Quaternion(x=0.0, y=0.0, z=math.sin(0.5 * yaw), w=math.cos(0.5 * yaw))


def pose_from_msg(msg: Pose2DMsg) -> Pose2D:
    """Convert a Pose2D message; ValueError for NaN/Inf fields."""
    return Pose2D(float(msg.x), float(msg.y), float(msg.theta))


def pose_to_msg(pose: Pose2D) -> Pose2DMsg:
    return Pose2DMsg(x=pose.x, y=pose.y, theta=pose.theta)


def stamp_key(stamp):
    return (stamp.sec, stamp.nanosec)


def run(node_factory, args=None):
    """Run main() of an executable: spin until Ctrl-C; exit 1 on invalid parameters."""
    rclpy.init(args=args)
    node = None
    try:
        node = node_factory()
        rclpy.spin(node)
    except KeyboardInterrupt:
        pass
    except (
        ValueError,
        TypeError,
        rclpy.exceptions.InvalidParameterValueException,
        rclpy.exceptions.InvalidParameterTypeException,
    ) as exc:
        print(f'[{node_factory.__name__}] invalid configuration: {exc}', file=sys.stderr)
        return 1
    except rclpy.executors.ExternalShutdownException:
        pass
    finally:
        if node is not None:
            node.destroy_node()
        if rclpy.ok():
            rclpy.shutdown()
    return 0
