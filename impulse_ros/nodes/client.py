"""
A small goal client: publishes ``goal_pose`` (or a neighbour's) and follows ``diagnostics``.

Used by the demo and the integration tests; spin it with any executor.  A
goal's statuses are found by what they echo, not by guessing ids: the first
new goal id whose status echoes the goal that was sent (wrapped yaw) is that
goal's, so a planner that restarted (and counts from 1 again) cannot confuse it.
A goal for a neighbour (``neighbours``: their names) goes to
``neighbours/<name>/goal_pose``, and its statuses also echo the object's name.
"""
from __future__ import annotations

import math

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Pose2D as Pose2DMsg
from rclpy.node import Node

from ..config import FIRST_OBJECT as PUCK
from ..goal import GoalState
from ..mechanics import wrap_angle

_ECHO = 1e-6   #: echoed goal values are printed with 9 significant digits


class GoalClient(Node):
    """Send goals and follow their statuses; see the module docstring."""

    def __init__(self, name='impulse_goal_client', on_status=None, neighbours=(), **kwargs):
        super().__init__(name, **kwargs)
        self.statuses = []  #: every goal status received, in order (dicts of strings)
        self.models = []    #: every "model" status received
        self.pose = None
        self._on_status = on_status
        self._goal_pub = self.create_publisher(Pose2DMsg, 'goal_pose', 10)
        self._goal_pubs = {PUCK: self._goal_pub, **{
            n: self.create_publisher(Pose2DMsg, f'neighbours/{n}/goal_pose', 10)
            for n in neighbours}}
        self.create_subscription(DiagnosticArray, 'diagnostics', self._on_diag, 10)
        self.create_subscription(Pose2DMsg, 'puck/pose', self._on_pose, 10)
        self._sent = None           #: the goal last sent
        self._subject = PUCK        #: the object it was for
        self._known = set()         #: goal ids seen before it was sent
        self._goal_id = None        #: its id, once matched

    def _on_pose(self, msg):
        self.pose = msg

    def _on_diag(self, msg):
        for st in msg.status:
            fields = {k.key: k.value for k in st.values}
            if st.name.endswith(': model'):
                self.models.append(fields)
                continue
            if 'goal_id' not in fields:
                continue
            self.statuses.append(fields)
            if self._goal_id is None and self._sent is not None and self._echoes(fields):
                self._goal_id = fields['goal_id']
            if self._on_status:
                self._on_status(fields)

    def _echoes(self, fields):
        if fields['goal_id'] in self._known or fields.get('object', PUCK) != self._subject:
            return False
        try:
            echo = [float(fields[k]) for k in ('goal_x', 'goal_y', 'goal_theta')]
        except (KeyError, ValueError):
            return False
        sent = list(self._sent)
        if fields.get('state') != GoalState.REJECTED.value:
            sent[2] = wrap_angle(sent[2]) if math.isfinite(sent[2]) else sent[2]
        return all(a == b or (math.isnan(a) and math.isnan(b))
                   or abs(a - b) <= _ECHO * max(1.0, abs(b))
                   for a, b in zip(echo, sent))

    @property
    def connected(self):
        """Whether the planner subscribes to goals and a pose has been seen."""
        return self._goal_pub.get_subscription_count() > 0 and self.pose is not None

    def send(self, x, y, theta, subject=PUCK):
        """Publish a goal for ``subject``; its statuses echo it under a new goal id."""
        self._known = {s['goal_id'] for s in self.statuses}
        self._sent, self._goal_id = (float(x), float(y), float(theta)), None
        self._subject = subject
        self._goal_pubs[subject].publish(Pose2DMsg(x=float(x), y=float(y), theta=float(theta)))

    def history(self):
        """Statuses of the most recently sent goal."""
        return [s for s in self.statuses if s['goal_id'] == self._goal_id]

    def outcome(self):
        """Terminal status of the last goal sent, or None while it runs."""
        terminal = {s.value for s in GoalState if s.terminal}
        done = [s for s in self.history() if s['state'] in terminal]
        return done[0] if done else None
