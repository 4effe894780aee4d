"""
Simulated puck: plays strikes and the exact slide to rest, publishes pose and odometry.

Subscribes ``striker/strike_pose`` + ``striker/cmd_vel`` (paired by equal
stamp) and ``sim/set_pose``; publishes ``puck/pose`` and ``puck/odom``.  The
impulse comes from its own impact model (friction cone, slip, restitution),
never from the planner's intent; the slide interpolates the exact coupled dynamics'
trajectory (from the tables, :meth:`SlidingObject.trajectory`).
"""

from __future__ import annotations

import math

from geometry_msgs.msg import Pose2D as Pose2DMsg
from geometry_msgs.msg import PoseStamped, TwistStamped
from nav_msgs.msg import Odometry
import numpy as np
from rclpy.node import Node

from . import params
from .msgs import pose_from_msg, pose_to_msg, run, stamp_key, yaw_to_quaternion
from ..mechanics import impact, Pose2D, pose_after_slide, rotate


class Slide:
    """One slide in world coordinates, interpolated in the mechanics' exact trajectory."""

    def __init__(self, obj, start: Pose2D, heading, speed, omega, t0):
        self.start, self.heading, self.t0 = start, heading, t0
        self.path = obj.trajectory(speed, omega)
        self.duration = float(self.path.t[-1])

    def state(self, t):
        """(pose, v_world (vx, vy), ω, done) at sim time ``t``."""
        tau = t - self.t0
        path = self.path
        if tau >= self.duration:
            rest = pose_after_slide(self.start, self.heading, path.x[-1], path.theta[-1])
            return rest, (0.0, 0.0), 0.0, True
        tau = max(tau, 0.0)
        x, theta, v, w = (
            float(np.interp(tau, path.t, q)) for q in (path.x, path.theta, path.v, path.omega)
        )
        pose = pose_after_slide(self.start, self.heading, x, theta)
        return pose, rotate((v, 0.0), self.heading), w, False


class SimPuckNode(Node):
    def __init__(self, **kwargs):
        super().__init__('sim_puck', **kwargs)
        self._specs = params.OBJECT + params.SIM
        params.declare(self, self._specs, on_change=self._configure)
        v = params.values(self, self._specs)
        self.pose = Pose2D(v['sim.initial_x'], v['sim.initial_y'], v['sim.initial_theta'])
        self.velocity, self.omega = (0.0, 0.0), 0.0
        self.slide = None
        self.sim_time = 0.0
        self._pending = {'pose': {}, 'vel': {}}
        self._rng = np.random.default_rng(v['sim.noise.seed'])
        self.strikes = 0
        self.pose_pub = self.create_publisher(Pose2DMsg, 'puck/pose', 10)
        self.odom_pub = self.create_publisher(Odometry, 'puck/odom', 10)
        self.create_subscription(
            PoseStamped, 'striker/strike_pose', lambda m: self._on_strike_part('pose', m), 10
        )
        self.create_subscription(
            TwistStamped, 'striker/cmd_vel', lambda m: self._on_strike_part('vel', m), 10
        )
        self.create_subscription(Pose2DMsg, 'sim/set_pose', self._on_set_pose, 10)
        self._last_tick = self.get_clock().now()
        self.create_timer(1.0 / v['sim.rate'], self._tick)
        self.create_timer(1.0 / v['sim.publish_rate'], self._publish)
        self.get_logger().info(
            f'simulating {self.obj!r} at ({self.pose.x:.3f}, {self.pose.y:.3f}, '
            f'{self.pose.theta:.3f}) in frame {self.frame_id}'
        )

    def _configure(self):
        v = params.values(self, self._specs)
        self.obj = params.make_object(v)
        self.obj.warm_up()  # every strike plays a trajectory: build its master flow now
        self.striker = params.make_striker(v)
        self.noise = params.make_error_model(v, 'sim.noise.')
        self.frame_id = v['frame_id']
        self.time_scale = v['sim.time_scale']

    # -- inputs --------------------------------------------------------------
    def _on_set_pose(self, msg):
        try:
            self.pose = pose_from_msg(msg)
        except ValueError as exc:
            self.get_logger().warning(f'sim/set_pose ignored: {exc}')
            return
        self.slide, self.velocity, self.omega = None, (0.0, 0.0), 0.0
        self.get_logger().info(
            f'teleported to ({self.pose.x:.3f}, {self.pose.y:.3f}, {self.pose.theta:.3f})'
        )
        self._publish()

    def _on_strike_part(self, kind, msg):
        key = stamp_key(msg.header.stamp)
        other = 'vel' if kind == 'pose' else 'pose'
        if key in self._pending[other]:
            pair = {kind: msg, other: self._pending[other].pop(key)}
            self._strike(pair['pose'], pair['vel'])
        else:
            self._pending[kind][key] = msg
            for k in list(self._pending[kind])[:-20]:  # bounded: unpaired halves expire
                del self._pending[kind][k]

    def _strike(self, pose_msg, vel_msg):
        if self.slide is not None:
            self.get_logger().warning('strike ignored: the puck is still sliding')
            return
        contact = (pose_msg.pose.position.x, pose_msg.pose.position.y)
        vel = (vel_msg.twist.linear.x, vel_msg.twist.linear.y)
        friction_factor, scale, delta = self.noise.sample(self._rng)
        vel = rotate((scale * vel[0], scale * vel[1]), delta)
        try:
            hit = impact(
                self.obj,
                self.striker,
                (self.pose.x, self.pose.y),
                contact,
                vel,
                rim_tolerance=0.05 * self.obj.radius,
            )
        except ValueError as exc:
            self.get_logger().warning(f'strike ignored: {exc}')
            return
        surface = self.obj.with_friction(self.obj.friction * friction_factor)
        rest = surface.slide_full(hit.speed, hit.omega)
        if not all(math.isfinite(v) for v in (rest.distance, rest.rotation, rest.duration)):
            self.get_logger().warning(
                f'strike ignored: striker speed {math.hypot(*vel):.3g} m/s overflows the slide'
            )
            return
        self.strikes += 1
        self._advance()
        self.slide = Slide(surface, self.pose, hit.heading, hit.speed, hit.omega, self.sim_time)
        self.get_logger().info(
            f'strike {self.strikes}: v0={hit.speed:.4f} m/s ω0={hit.omega:+.3f} rad/s '
            f'({"sticking" if hit.sticking else "slipping"}), slide of {self.slide.duration:.3f} s'
        )

    # -- simulation ------------------------------------------------------------
    def _advance(self):
        """Bring the simulated clock up to the node clock (scaled by sim.time_scale)."""
        now = self.get_clock().now()
        self.sim_time += (now - self._last_tick).nanoseconds * 1e-9 * self.time_scale
        self._last_tick = now

    def _tick(self):
        self._advance()
        if self.slide is None:
            return
        self.pose, self.velocity, self.omega, done = self.slide.state(self.sim_time)
        if done:
            self.slide = None
            self.get_logger().info(
                f'at rest at ({self.pose.x:.4f}, {self.pose.y:.4f}, {self.pose.theta:.4f})'
            )
            self._publish()

    def _publish(self):
        self.pose_pub.publish(pose_to_msg(self.pose))
        odom = Odometry()
        odom.header.stamp = self.get_clock().now().to_msg()
        odom.header.frame_id = self.frame_id
        odom.child_frame_id = 'puck'
        odom.pose.pose.position.x, odom.pose.pose.position.y = self.pose.x, self.pose.y
        odom.pose.pose.orientation = yaw_to_quaternion(self.pose.theta)
        # nav_msgs/Odometry: twist in the child frame.
        body = rotate(self.velocity, -self.pose.theta)
        odom.twist.twist.linear.x, odom.twist.twist.linear.y = body
        odom.twist.twist.angular.z = self.omega
        self.odom_pub.publish(odom)


def main(args=None):
    return run(SimPuckNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
