"""
A small goal client: publishes ``goal_pose`` and follows the planner's ``diagnostics``.

Used by the demo and the integration tests; spin it with any executor.
"""

from __future__ import annotations

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Pose2D as Pose2DMsg
from rclpy.node import Node

TERMINAL = ('succeeded', 'failed', 'rejected', 'preempted')


class GoalClient(Node):
    def __init__(self, name='impulse_goal_client', on_status=None, **kwargs):
        super().__init__(name, **kwargs)
        self.statuses = []  # every status dict received, in order
        self.pose = None
        self._on_status = on_status
        self._goal_pub = self.create_publisher(Pose2DMsg, 'goal_pose', 10)
        self.create_subscription(DiagnosticArray, 'diagnostics', self._on_diag, 10)
        self.create_subscription(Pose2DMsg, 'puck/pose', self._on_pose, 10)
        self._watermark = 0  # highest goal id seen before the last send

    def _on_pose(self, msg):
        self.pose = msg

    def _on_diag(self, msg):
        for st in msg.status:
            kv = {k.key: k.value for k in st.values}
            if 'goal_id' not in kv:
                continue
            kv['goal_id'] = int(kv['goal_id'])
            self.statuses.append(kv)
            if self._on_status:
                self._on_status(kv)

    @property
    def connected(self):
        return self._goal_pub.get_subscription_count() > 0 and self.pose is not None

    def send(self, x, y, theta):
        """Publish a goal; later statuses with a higher goal id belong to it."""
        self._watermark = max([s['goal_id'] for s in self.statuses], default=0)
        self._goal_pub.publish(Pose2DMsg(x=float(x), y=float(y), theta=float(theta)))

    def history(self):
        """Statuses of the most recently sent goal."""
        ids = [s['goal_id'] for s in self.statuses if s['goal_id'] > self._watermark]
        return [s for s in self.statuses if ids and s['goal_id'] == ids[0]]

    def outcome(self):
        """Terminal status of the last goal sent, or None while it runs."""
        done = [s for s in self.history() if s['state'] in TERMINAL]
        return done[0] if done else None
