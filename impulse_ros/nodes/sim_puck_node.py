"""
Simulated puck: a striker driver that refuses unsafe commands, the table, and a camera.

Subscribes ``striker/strike_pose`` + ``striker/cmd_vel`` (paired by equal
stamp) and ``sim/set_pose``; publishes ``puck/pose`` (what a camera tracker
reports: optional noise, dropouts, latency, outliers), ``puck/odom`` (the
truth) and ``diagnostics`` ("sim_puck: commands", counts of accepted and
refused commands).  Commands are vetted by :class:`sim.CommandGate`, the
impulse and slide come from :class:`sim.SimulatedPuck`, the camera from
:class:`sim.Tracker`; this node wires them to topics, parameters and timers.
"""
from __future__ import annotations

from dataclasses import dataclass

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import Pose2D as Pose2DMsg
from geometry_msgs.msg import PoseStamped, TwistStamped
from nav_msgs.msg import Odometry
import numpy as np
from rclpy.node import Node

from . import params
from .msgs import pose_from_msg, pose_to_msg, run, stamp_nanoseconds, yaw_to_quaternion
from ..goal.logic import ANGLE_LIMIT, WORKSPACE_LIMIT
from ..mechanics import Pose2D, rotate
from ..sim import CommandGate, SimulatedPuck, Tracker


@dataclass(frozen=True)
class _SimSetup:
    """Everything derived from one accepted set of parameter values."""

    values: dict
    obj: object
    striker: object
    noise: object


class SimPuckNode(Node):
    """The sim_puck node; see the module docstring."""

    def __init__(self, **kwargs):
        super().__init__('sim_puck', **kwargs)
        self.setup = None
        self.puck = None
        self.gate = None
        self.tracker = None
        self.sim_time = 0.0
        self._last_tick = self.get_clock().now()
        self._tick_timer = self._publish_timer = None
        self.pose_pub = self.create_publisher(Pose2DMsg, 'puck/pose', 10)
        self.odom_pub = self.create_publisher(Odometry, 'puck/odom', 10)
        self.diag_pub = self.create_publisher(DiagnosticArray, 'diagnostics', 10)
        self._specs = params.OBJECT + params.SIM
        params.declare(self, self._specs, build=self._build, apply=self._apply)
        self.create_subscription(PoseStamped, 'striker/strike_pose', self._on_strike_pose, 10)
        self.create_subscription(TwistStamped, 'striker/cmd_vel', self._on_cmd_vel, 10)
        self.create_subscription(Pose2DMsg, 'sim/set_pose', self._on_set_pose, 10)
        pose = self.puck.pose
        self.get_logger().info(f'simulating {self.setup.obj!r} at ({pose.x:.3f}, {pose.y:.3f}, '
                               f'{pose.theta:.3f}) in frame {self.setup.values["frame_id"]}')

    # -- parameters ------------------------------------------------------------------
    def _build(self, values):
        obj = params.make_object(values)
        return _SimSetup(dict(values), obj, params.make_striker(values),
                         params.make_error_model(values, 'sim.noise.'))

    def _apply(self, setup: _SimSetup, names=()):
        v, previous, self.setup = setup.values, self.setup, setup
        seed = v['sim.noise.seed']
        if self.puck is None:
            start = Pose2D(v['sim.initial_x'], v['sim.initial_y'], v['sim.initial_theta'])
            self.puck = SimulatedPuck(setup.obj, setup.striker, start, setup.noise, seed)
            self.gate = CommandGate(v['frame_id'], v['striker.max_speed'],
                                    v['sim.command_timeout'], v['sim.orientation_tolerance'])
            self.tracker = Tracker(seed=seed + 1)
        else:
            self._advance()
            self.puck.obj, self.puck.striker, self.puck.noise = (setup.obj, setup.striker,
                                                                 setup.noise)
        if 'sim.noise.seed' in names:   # a seed set at run time restarts both sequences
            self.puck.rng = np.random.default_rng(seed)
            self.tracker.rng = np.random.default_rng(seed + 1)
        gate = self.gate
        gate.frame_id, gate.max_speed = v['frame_id'], v['striker.max_speed']
        gate.timeout, gate.orientation_tolerance = (v['sim.command_timeout'],
                                                    v['sim.orientation_tolerance'])
        tr = self.tracker
        tr.position, tr.angle = v['sim.pose_noise.position'], v['sim.pose_noise.angle']
        tr.dropout, tr.latency, tr.outliers = (v['sim.pose_dropout'], v['sim.pose_latency'],
                                               v['sim.pose_outliers'])
        rates = ('sim.rate', 'sim.publish_rate')
        if previous is None or any(previous.values[k] != v[k] for k in rates):
            for timer in (self._tick_timer, self._publish_timer):
                if timer is not None:
                    self.destroy_timer(timer)
            self._tick_timer = self.create_timer(1.0 / v['sim.rate'], self._tick)
            self._publish_timer = self.create_timer(1.0 / v['sim.publish_rate'], self._publish)

    # -- commands --------------------------------------------------------------------
    def _now(self):
        """Read the sim's clock in integer nanoseconds, as the command gate counts."""
        return self.get_clock().now().nanoseconds

    def _on_strike_pose(self, msg):
        p, q = msg.pose.position, msg.pose.orientation
        request, refusals = self.gate.offer_pose(
            self._now(), stamp_nanoseconds(msg.header.stamp), msg.header.frame_id, (p.x, p.y),
            (q.x, q.y, q.z, q.w), self.puck.inward_normal)
        self._handle(request, refusals)

    def _on_cmd_vel(self, msg):
        lin, ang = msg.twist.linear, msg.twist.angular
        request, refusals = self.gate.offer_velocity(
            self._now(), stamp_nanoseconds(msg.header.stamp), msg.header.frame_id,
            (lin.x, lin.y, lin.z), (ang.x, ang.y, ang.z))
        self._handle(request, refusals)

    def _handle(self, request, refusals):
        for refusal in refusals:
            self._refused(refusal)
        if request is None:
            return
        self._advance()
        try:
            hit, duration = self.puck.strike(self.sim_time, request.contact, request.velocity)
        except ValueError as exc:
            self._refused(self.gate.refuse('physics', str(exc)))
            return
        self.gate.accept()
        self.get_logger().info(
            f'strike {self.puck.strikes}: v0={hit.speed:.4f} m/s ω0={hit.omega:+.3f} rad/s '
            f'({"sticking" if hit.sticking else "slipping"}), slide of {duration:.3f} s')
        self._publish_counts('accepted')

    def _refused(self, refusal):
        self.get_logger().warning(f'strike refused ({refusal.key}): {refusal.text}')
        self._publish_counts(refusal.text)

    def _publish_counts(self, last):
        counts = self.gate.counts
        refused = sum(n for k, n in counts.items() if k != 'accepted')
        status = DiagnosticStatus(level=DiagnosticStatus.WARN if refused else DiagnosticStatus.OK,
                                  name=f'{self.get_name()}: commands', message=last,
                                  hardware_id='impulse_ros')
        fields = {'accepted': counts['accepted'], 'refused': refused}
        fields.update({f'refused_{k}': n for k, n in sorted(counts.items()) if k != 'accepted'})
        status.values = [KeyValue(key=k, value=str(n)) for k, n in fields.items()]
        arr = DiagnosticArray(status=[status])
        arr.header.stamp = self.get_clock().now().to_msg()
        self.diag_pub.publish(arr)

    def _on_set_pose(self, msg):
        try:
            pose = pose_from_msg(msg)
        except ValueError as exc:
            self.get_logger().warning(f'sim/set_pose ignored: {exc}')
            return
        if max(abs(pose.x), abs(pose.y)) > WORKSPACE_LIMIT or abs(pose.theta) > ANGLE_LIMIT:
            self.get_logger().warning(
                f'sim/set_pose ignored: ({pose.x:.6g}, {pose.y:.6g}, {pose.theta:.6g}) is outside '
                f'the workspace (|x|, |y| ≤ {WORKSPACE_LIMIT:g} m, |θ| ≤ {ANGLE_LIMIT:g} rad)')
            return
        self.puck.teleport(pose)
        self.tracker.clear()
        self.get_logger().info(f'teleported to ({pose.x:.3f}, {pose.y:.3f}, {pose.theta:.3f})')
        self._publish()

    # -- simulation ------------------------------------------------------------------
    def _advance(self):
        """Bring the simulated clock up to the node clock (scaled by sim.time_scale)."""
        now = self.get_clock().now()
        self.sim_time += (now - self._last_tick).nanoseconds * 1e-9 * \
            self.setup.values['sim.time_scale']
        self._last_tick = now

    def _tick(self):
        self._advance()
        for refusal in self.gate.expire(self._now()):
            self._refused(refusal)
        if self.puck.advance(self.sim_time):
            pose = self.puck.pose
            self.get_logger().info(f'at rest at ({pose.x:.4f}, {pose.y:.4f}, {pose.theta:.4f})')
            self._publish()

    def _publish(self):
        now = self._now() * 1e-9   # the tracker counts seconds
        pose = self.puck.pose
        self.tracker.observe(now, pose)
        for seen in self.tracker.due(now):
            self.pose_pub.publish(pose_to_msg(seen))
        odom = Odometry()
        odom.header.stamp = self.get_clock().now().to_msg()
        odom.header.frame_id = self.setup.values['frame_id']
        odom.child_frame_id = 'puck'
        odom.pose.pose.position.x, odom.pose.pose.position.y = pose.x, pose.y
        odom.pose.pose.orientation = yaw_to_quaternion(pose.theta)
        # nav_msgs/Odometry: twist in the child frame.
        body = rotate(self.puck.velocity, -pose.theta)
        odom.twist.twist.linear.x, odom.twist.twist.linear.y = body
        odom.twist.twist.angular.z = self.puck.omega
        self.odom_pub.publish(odom)


def main(args=None):
    return run(SimPuckNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
