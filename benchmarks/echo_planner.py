"""
The floor of goal → strike latency: a node that answers each goal with a strike command at once.

It stands where ``impulse_planner`` stands in :mod:`bench_loop`'s loop: it takes the same
``puck/pose`` stream and ``goal_pose``, and for each goal publishes the two halves of a
strike command (``striker/strike_pose`` then ``striker/cmd_vel``, stamped now, as the
planner does) without planning anything.  Its latency is what rclpy, DDS and the other
processes on the machine cost before any planning; the sim refuses its commands (frame
``echo``), as it should.

    python benchmarks/echo_planner.py
"""
from __future__ import annotations

from geometry_msgs.msg import Pose2D, PoseStamped, TwistStamped
import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node

FRAME = 'echo'   #: no frame of the table's: the sim refuses these commands


class EchoPlanner(Node):
    """Answer every goal on ``goal_pose`` with a (refused) strike command, at once."""

    def __init__(self):
        super().__init__('echo_planner')
        self.strike_pose_pub = self.create_publisher(PoseStamped, 'striker/strike_pose', 10)
        self.cmd_vel_pub = self.create_publisher(TwistStamped, 'striker/cmd_vel', 10)
        self.create_subscription(Pose2D, 'puck/pose', self._on_pose, 10)
        self.create_subscription(Pose2D, 'goal_pose', self._on_goal, 10)

    def _on_pose(self, msg):
        """Take a pose as the planner does, and do nothing with it (the floor plans nothing)."""

    def _on_goal(self, msg):
        stamp = self.get_clock().now().to_msg()
        ps = PoseStamped()
        ps.header.stamp, ps.header.frame_id = stamp, FRAME
        ps.pose.position.x, ps.pose.position.y = msg.x, msg.y
        ps.pose.orientation.w = 1.0
        tw = TwistStamped()
        tw.header.stamp, tw.header.frame_id = stamp, FRAME
        tw.twist.linear.x = 0.1
        self.strike_pose_pub.publish(ps)
        self.cmd_vel_pub.publish(tw)


def main(args=None):
    rclpy.init(args=args)
    node = EchoPlanner()
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
