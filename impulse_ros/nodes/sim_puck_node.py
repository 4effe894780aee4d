"""
Simulated puck: a striker driver that refuses unsafe commands, the table, and a camera.

Subscribes ``striker/strike_pose`` + ``striker/cmd_vel`` (paired by equal
stamp), ``sim/set_pose`` and ``neighbours/<name>/set_pose``; publishes ``puck/pose`` (what a
camera tracker reports: optional noise, dropouts, latency, outliers), ``puck/odom`` (the
truth), ``neighbours/<name>/pose`` and ``/odom`` for every other object on the table (a
strike plays the whole scene: every contact, every cushion) and ``diagnostics``
("sim_puck: commands" after every command: counts of accepted and refused commands, and the
last refusal, its key and its command's stamp, so a planner can tie a refusal to the strike
it sent).
Commands are vetted by :class:`sim.CommandGate`, the impulse and slide come
from :class:`sim.SimulatedPuck` (its models warmed up before the timers start
and whenever the object changes), the camera from :class:`sim.Tracker`; this
node wires them to topics, parameters and timers.
"""
from __future__ import annotations

from dataclasses import dataclass
import math

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import Pose2D as Pose2DMsg
from geometry_msgs.msg import PoseStamped, TwistStamped
from nav_msgs.msg import Odometry
import numpy as np
from rclpy.node import Node

from . import params
from .msgs import pose_from_msg, pose_to_msg, run, stamp_nanoseconds, yaw_to_quaternion
from .throttle import LogThrottle
from ..mechanics import Pose2D, rotate
from ..sim import CommandGate, SimulatedPuck, Tracker
from ..sim.puck import place_scene

MODEL_PREFIXES = ('object.', 'surface.')   #: the parameters the sim's object is built from


@dataclass(frozen=True)
class _SimSetup:
    """Everything derived from one accepted set of parameter values."""

    values: dict
    obj: object
    striker: object
    noise: object
    neighbours: dict = None   #: name → body


class SimPuckNode(Node):
    """The sim_puck node; see the module docstring."""

    def __init__(self, **kwargs):
        super().__init__('sim_puck', **kwargs)
        self.setup = None
        self.puck = None
        self.gate = None
        self.tracker = None
        self.sim_time = 0.0
        self._last_refusal = None
        self._flood = LogThrottle()   # a flood of refusals is logged in part, counted whole
        self._last_tick = self.get_clock().now()
        self._tick_timer = self._publish_timer = None
        # A slide's end is published when it is due, not at the next tick: at a fast
        # sim.time_scale a whole slide is shorter than a tick.
        self._rest_timer = self.create_timer(1.0, self._on_rest_due, autostart=False)
        self.pose_pub = self.create_publisher(Pose2DMsg, 'puck/pose', 10)
        self.odom_pub = self.create_publisher(Odometry, 'puck/odom', 10)
        self.diag_pub = self.create_publisher(DiagnosticArray, 'diagnostics', 10)
        self.neighbours, neighbour_specs = params.declare_neighbours(self)
        self.neighbour_pubs = {
            n: (self.create_publisher(Pose2DMsg, f'neighbours/{n}/pose', 10),
                self.create_publisher(Odometry, f'neighbours/{n}/odom', 10))
            for n in self.neighbours}
        self.neighbour_trackers = {}
        self._specs = params.OBJECT + params.SIM + params.SCENE + neighbour_specs
        params.declare(self, self._specs, build=self._build, apply=self._apply)
        for name in self.neighbours:
            self.create_subscription(Pose2DMsg, f'neighbours/{name}/set_pose',
                                     lambda msg, name=name: self._on_set_pose(msg, name), 10)
        self.create_subscription(PoseStamped, 'striker/strike_pose', self._on_strike_pose, 10)
        self.create_subscription(TwistStamped, 'striker/cmd_vel', self._on_cmd_vel, 10)
        self.create_subscription(Pose2DMsg, 'sim/set_pose', self._on_set_pose, 10)
        pose = self.puck.pose
        self.get_logger().info(f'simulating {self.setup.obj!r} at ({pose.x:.3f}, {pose.y:.3f}, '
                               f'{pose.theta:.3f}) in frame {self.setup.values["frame_id"]}')

    # -- parameters ------------------------------------------------------------------
    def _build(self, values):
        previous = self.setup
        same = previous is not None and all(
            previous.values.get(k) == v for k, v in values.items() if k.startswith(MODEL_PREFIXES))
        # An unchanged object keeps its built tables; a new one is warmed up when applied.
        obj = previous.obj if same else params.make_object(values)
        bodies = {n: params.make_neighbour(values, n) for n in self.neighbours}
        self._check_surroundings(values, obj, bodies)
        return _SimSetup(dict(values), obj, params.make_striker(values),
                         params.make_error_model(values, 'sim.noise.'), bodies)

    def _apply(self, setup: _SimSetup, names=()):
        v, previous, self.setup = setup.values, self.setup, setup
        seed = v['sim.noise.seed']
        if self.puck is None:
            start = Pose2D(v['sim.initial_x'], v['sim.initial_y'], v['sim.initial_theta'])
            self.puck = SimulatedPuck(setup.obj, setup.striker, start, setup.noise, seed)
            self.gate = CommandGate(v['frame_id'], v['striker.max_speed'],
                                    v['sim.command_timeout'], v['sim.orientation_tolerance'])
            self.tracker = Tracker(seed=seed + 1)
            self.neighbour_trackers = {n: Tracker(seed=seed + 2 + k)
                                       for k, n in enumerate(self.neighbours)}
        else:
            self._advance()
            self.puck.configure(setup.obj, setup.striker, setup.noise)   # warms a new object up
        if 'sim.noise.seed' in names:   # a seed set at run time restarts both sequences
            self.puck.rng = np.random.default_rng(seed)
            self.tracker.rng = np.random.default_rng(seed + 1)
        gate = self.gate
        gate.frame_id, gate.max_speed = v['frame_id'], v['striker.max_speed']
        gate.timeout, gate.orientation_tolerance = (v['sim.command_timeout'],
                                                    v['sim.orientation_tolerance'])
        for tracker in [self.tracker, *self.neighbour_trackers.values()]:
            tracker.configure(v['sim.pose_noise.position'], v['sim.pose_noise.angle'],
                              v['sim.pose_dropout'], v['sim.pose_latency'],
                              v['sim.pose_outliers'])
        self._place_surroundings(setup)
        self._schedule_rest()       # sim.time_scale may have changed under a slide
        rates = ('sim.rate', 'sim.publish_rate')
        if previous is None or any(previous.values[k] != v[k] for k in rates):
            for timer in (self._tick_timer, self._publish_timer):
                if timer is not None:
                    self.destroy_timer(timer)
            self._tick_timer = self.create_timer(1.0 / v['sim.rate'], self._tick)
            self._publish_timer = self.create_timer(1.0 / v['sim.publish_rate'], self._publish)

    def _surroundings(self, values, bodies):
        """Return the table and the neighbours {name: (body, pose)}: where they are, or start."""
        now = {} if self.puck is None else {n: e[1] for n, e in self.puck.neighbours.items()}
        return params.make_world(values, {}).table, {
            n: (body, now.get(n) or params.neighbour_start(values, n))
            for n, body in bodies.items()}

    def _check_surroundings(self, values, obj, bodies):
        """Refuse (ValueError) a table or neighbours the objects overlap or lie off."""
        table, neighbours = self._surroundings(values, bodies)
        pose = self.puck.pose if self.puck is not None else Pose2D(
            values['sim.initial_x'], values['sim.initial_y'], values['sim.initial_theta'])
        place_scene(table, values['scene.restitution'], values['scene.friction'],
                    {'puck': (obj, pose), **neighbours})

    def _place_surroundings(self, setup):
        """Give the sim its table and neighbours (where they are now, or where they start)."""
        table, neighbours = self._surroundings(setup.values, setup.neighbours)
        if table is None and not neighbours:
            return
        self.puck.set_surroundings(table, neighbours, setup.values['scene.restitution'],
                                   setup.values['scene.friction'])

    # -- commands --------------------------------------------------------------------
    def _now(self):
        """Read the sim's clock in integer nanoseconds, as the command gate counts."""
        return self.get_clock().now().nanoseconds

    def _on_strike_pose(self, msg):
        stamp = self._stamp(msg, 'strike_pose')
        if stamp is None:
            return
        p, q = msg.pose.position, msg.pose.orientation
        request, refusals = self.gate.offer_pose(
            self._now(), stamp, msg.header.frame_id, (p.x, p.y), (q.x, q.y, q.z, q.w),
            self.puck.inward_normal)
        self._handle(request, refusals)

    def _on_cmd_vel(self, msg):
        stamp = self._stamp(msg, 'cmd_vel')
        if stamp is None:
            return
        lin, ang = msg.twist.linear, msg.twist.angular
        request, refusals = self.gate.offer_velocity(
            self._now(), stamp, msg.header.frame_id, (lin.x, lin.y, lin.z),
            (ang.x, ang.y, ang.z))
        self._handle(request, refusals)

    def _stamp(self, msg, half):
        """Return the half's stamp [ns], or None when it is malformed (then refused as such)."""
        try:
            return stamp_nanoseconds(msg.header.stamp)
        except ValueError as exc:
            self._refused(self.gate.refuse('malformed', f'{half} {exc}'))
            return None

    def _handle(self, request, refusals):
        for refusal in refusals:
            self._refused(refusal)
        if request is None:
            return
        self._advance()
        try:
            hit, duration = self.puck.strike(self.sim_time, request.contact, request.velocity)
        except (ValueError, ArithmeticError) as exc:   # a slide the physics cannot play
            self._refused(self.gate.refuse('physics', str(exc), request.stamp))
            return
        self.gate.accept()
        self._schedule_rest()
        self._publish_counts('accepted')
        self.get_logger().info(   # after what it says is out: a line costs rclpy ~0.5 ms
            f'strike {self.puck.strikes} ({self.puck.last_struck}): v0={hit.speed:.4f} m/s '
            f'ω0={hit.omega:+.3f} rad/s ({"sticking" if hit.sticking else "slipping"}), '
            f'slide of {duration:.3f} s')

    def _refused(self, refusal):
        """Publish one refusal at once (message ``refused (<key>): <text>``), then log it."""
        line = f'refused ({refusal.key}): {refusal.text}'
        self._last_refusal = refusal
        self._publish_counts(line)
        text = self._flood.line(refusal.key, f'strike {line}', ', each counted on diagnostics')
        if text:
            self.get_logger().warning(text)

    def _publish_counts(self, last):
        """
        Publish "sim_puck: commands": ``last`` as the message, the counts, the last refusal.

        Values: ``accepted``, ``refused``, ``refused_<key>`` (counts), ``last_refusal`` (the
        key of the latest refusal) and ``last_refused_stamp`` (its command's stamp [ns]),
        both '' before any refusal (and the stamp when the refusal has none).
        """
        counts = self.gate.counts
        refused = sum(n for k, n in counts.items() if k != 'accepted')
        status = DiagnosticStatus(level=DiagnosticStatus.WARN if refused else DiagnosticStatus.OK,
                                  name=f'{self.get_name()}: commands', message=last,
                                  hardware_id='impulse_ros')
        fields = {'accepted': counts['accepted'], 'refused': refused}
        fields.update({f'refused_{k}': n for k, n in sorted(counts.items()) if k != 'accepted'})
        last_refusal = self._last_refusal
        stamp = None if last_refusal is None else last_refusal.stamp
        fields['last_refusal'] = '' if last_refusal is None else last_refusal.key
        fields['last_refused_stamp'] = '' if stamp is None else stamp
        status.values = [KeyValue(key=k, value=str(n)) for k, n in fields.items()]
        arr = DiagnosticArray(status=[status])
        arr.header.stamp = self.get_clock().now().to_msg()
        self.diag_pub.publish(arr)

    def _on_set_pose(self, msg, name='puck'):
        topic = 'sim/set_pose' if name == 'puck' else f'neighbours/{name}/set_pose'
        try:   # off the table or onto another object: refused by the puck, nothing moved
            pose = pose_from_msg(msg)
            self.puck.teleport(pose, name)
        except ValueError as exc:
            self._ignored(topic, str(exc))
            return
        (self.tracker if name == 'puck' else self.neighbour_trackers[name]).clear()
        self._schedule_rest()       # a teleport ends the slide under way
        self.get_logger().info(f'{name} teleported to ({pose.x:.3f}, {pose.y:.3f}, '
                               f'{pose.theta:.3f})')
        self._publish()

    def _ignored(self, topic, why):
        text = self._flood.line(topic, f'{topic} ignored: {why}')
        if text:
            self.get_logger().warning(text)

    # -- simulation ------------------------------------------------------------------
    def _advance(self):
        """Bring the simulated clock up to the node clock (scaled by sim.time_scale)."""
        now = self.get_clock().now()
        self.sim_time += (now - self._last_tick).nanoseconds * 1e-9 * \
            self.setup.values['sim.time_scale']
        self._last_tick = now

    def _schedule_rest(self):
        """Tick once when the slide under way is due to end (wall time; none when paused)."""
        self._rest_timer.cancel()
        ends, scale = self.puck.ends_at, self.setup.values['sim.time_scale']
        if ends is None or scale <= 0.0:
            return
        # 1 µs late rather than early: the tick then finds the slide over.
        delay_ns = math.ceil(max(ends - self.sim_time, 0.0) / scale * 1e9) + 1000
        self._rest_timer.timer_period_ns = delay_ns
        self._rest_timer.reset()

    def _on_rest_due(self):
        self._rest_timer.cancel()
        self._tick()

    def _tick(self):
        self._advance()
        for refusal in self.gate.expire(self._now()):
            self._refused(refusal)
        if self.puck.advance(self.sim_time):
            self._publish()
            pose = self.puck.pose
            self.get_logger().info(f'at rest at ({pose.x:.4f}, {pose.y:.4f}, {pose.theta:.4f})')

    def _publish(self):
        now = self._now() * 1e-9   # the tracker counts seconds
        self._publish_object(now, 'puck', self.tracker, self.pose_pub, self.odom_pub,
                             self.puck.state_of('puck'))
        for name, (pose_pub, odom_pub) in self.neighbour_pubs.items():
            self._publish_object(now, name, self.neighbour_trackers[name], pose_pub, odom_pub,
                                 self.puck.state_of(name))

    def _publish_object(self, now, name, tracker, pose_pub, odom_pub, state):
        pose, velocity, omega = state
        tracker.observe(now, pose)
        for seen in tracker.due(now):
            pose_pub.publish(pose_to_msg(seen))
        odom = Odometry()
        odom.header.stamp = self.get_clock().now().to_msg()
        odom.header.frame_id = self.setup.values['frame_id']
        odom.child_frame_id = name
        odom.pose.pose.position.x, odom.pose.pose.position.y = pose.x, pose.y
        odom.pose.pose.orientation = yaw_to_quaternion(pose.theta)
        # nav_msgs/Odometry: twist in the child frame.
        body = rotate(velocity, -pose.theta)
        odom.twist.twist.linear.x, odom.twist.twist.linear.y = body
        odom.twist.twist.angular.z = omega
        odom_pub.publish(odom)


def main(args=None):
    return run(SimPuckNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
