"""
Planner: turns goal poses into striker commands, closing the loop on the observed pose.

Subscribes ``puck/pose`` and ``goal_pose``; publishes ``striker/strike_pose``
and ``striker/cmd_vel`` (equal stamps) and one ``diagnostics`` status per goal
and state change.  All mechanics live in :mod:`impulse_ros.mechanics`.
"""

from __future__ import annotations

import itertools

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import Pose2D as Pose2DMsg
from geometry_msgs.msg import PoseStamped, TwistStamped
from rclpy.node import Node
from visualization_msgs.msg import MarkerArray

from . import markers, params
from .msgs import pose_from_msg, run, yaw_to_quaternion
from ..mechanics import InfeasibleStrike, plan_goal, wrap_angle

TERMINAL = ('succeeded', 'failed', 'rejected', 'preempted')
_LEVEL = {
    'succeeded': DiagnosticStatus.OK,
    'planning': DiagnosticStatus.OK,
    'striking': DiagnosticStatus.OK,
    'sliding': DiagnosticStatus.OK,
    'preempted': DiagnosticStatus.WARN,
    'failed': DiagnosticStatus.ERROR,
    'rejected': DiagnosticStatus.ERROR,
}
_STATIONARY_MSGS = 3  # consecutive still poses that mean "at rest"


class GoalTask:
    """Book-keeping of one goal (what diagnostics reports)."""

    def __init__(self, goal_id, goal):
        self.id, self.goal = goal_id, goal
        self.state, self.strikes, self.reason = 'planning', 0, ''
        self.plan = self.bounds = self.verdict = None
        self.strike_pose = self.strike_time = None


class PlannerNode(Node):
    def __init__(self, **kwargs):
        super().__init__('impulse_planner', **kwargs)
        self._specs = params.OBJECT + params.PLANNER
        params.declare(self, self._specs, on_change=self._configure)
        self._ids = itertools.count(1)
        self.task = None
        self.pose = None
        self._last_pose_time = None
        self._still = 0
        self.strike_pose_pub = self.create_publisher(PoseStamped, 'striker/strike_pose', 10)
        self.cmd_vel_pub = self.create_publisher(TwistStamped, 'striker/cmd_vel', 10)
        self.diag_pub = self.create_publisher(DiagnosticArray, 'diagnostics', 10)
        self.marker_pub = self.create_publisher(MarkerArray, 'markers', 10)
        self.create_subscription(Pose2DMsg, 'puck/pose', self._on_pose, 10)
        self.create_subscription(Pose2DMsg, 'goal_pose', self._on_goal, 10)
        self.create_timer(0.1, self._step)  # timeouts also advance without new poses
        self.create_timer(0.1, self._publish_markers)

    def _configure(self):
        v = params.values(self, self._specs)
        self.v = v
        self.obj = params.make_object(v)
        self.striker = params.make_striker(v)
        self.model = params.make_error_model(v, 'planner.error.')

    # -- inputs ------------------------------------------------------------------
    def _on_pose(self, msg):
        try:
            pose = pose_from_msg(msg)
        except ValueError as exc:
            self.get_logger().warning(f'puck/pose ignored: {exc}', throttle_duration_sec=1.0)
            return
        now = self.get_clock().now()
        if self.pose is not None:
            dt = max((now - self._last_pose_time).nanoseconds * 1e-9, 1e-6)
            speed = (
                max(
                    self.pose.distance_to(pose),
                    self.obj.radius * abs(pose.theta - self.pose.theta),
                )
                / dt
            )
            self._still = self._still + 1 if speed < self.v['planner.rest_speed'] else 0
        self.pose, self._last_pose_time = pose, now
        self._step()

    @property
    def at_rest(self):
        return self.pose is not None and self._still >= _STATIONARY_MSGS

    def _on_goal(self, msg):
        goal_id = next(self._ids)
        try:
            goal = pose_from_msg(msg)
        except ValueError as exc:
            self._report_rejected(goal_id, f'malformed goal: {exc}')
            return
        previous = self.task
        self.task = GoalTask(goal_id, goal)
        # Strike first when the puck is ready, report after: keeps goal-to-command latency low.
        self._step()
        if previous is not None and previous.state not in TERMINAL:
            self._set(previous, 'preempted', f'preempted by goal {goal_id}')
        if self.task.state == 'planning':
            self._set(
                self.task,
                'planning',
                'waiting for the puck pose' if self.pose is None else 'waiting for rest',
            )

    # -- the loop ------------------------------------------------------------------
    def _step(self):
        task = self.task
        if task is None or task.state in TERMINAL or self.pose is None:
            return
        now = self.get_clock().now()
        if task.state == 'striking':
            if (
                self.pose.distance_to(task.strike_pose) > 1e-9
                or self.pose.angle_error(task.strike_pose) > 1e-9
            ):
                self._set(task, 'sliding', f'strike {task.strikes} moving the puck')
            elif (now - task.strike_time).nanoseconds * 1e-9 > self.v['planner.strike_timeout']:
                self.get_logger().warning(
                    f'goal {task.id}: strike {task.strikes} did not move the puck'
                )
                task.state = 'sliding'
            return
        if not self.at_rest:
            return
        pos_err = self.pose.distance_to(task.goal)
        ang_err = self.pose.angle_error(task.goal)
        if (
            pos_err <= self.v['goal.position_tolerance']
            and ang_err <= self.v['goal.angle_tolerance']
        ):
            self._set(
                task,
                'succeeded',
                f'within tolerance after {task.strikes} strike(s): '
                f'{pos_err * 1000:.2f} mm, {ang_err:.4f} rad',
            )
            return
        remaining = self.v['planner.max_strikes'] - task.strikes
        if remaining <= 0:
            self._set(
                task,
                'failed',
                f'not within tolerance after {task.strikes} strikes: '
                f'{pos_err * 1000:.2f} mm, {ang_err:.4f} rad',
            )
            return
        self._plan_and_strike(task, remaining)

    def _plan_and_strike(self, task, remaining):
        try:
            gp = plan_goal(
                self.obj,
                self.striker,
                self.pose,
                task.goal,
                self.model,
                position_tolerance=self.v['goal.position_tolerance'],
                angle_tolerance=self.v['goal.angle_tolerance'],
                max_strikes=remaining,
            )
        except InfeasibleStrike as exc:
            self._set(task, 'rejected' if task.strikes == 0 else 'failed', f'unreachable: {exc}')
            return
        except (ValueError, ArithmeticError) as exc:  # report, never crash the node
            self._set(task, 'rejected' if task.strikes == 0 else 'failed', f'cannot plan: {exc}')
            return
        plan = gp.strikes[0]
        if (
            plan.strike.speed > self.striker.max_speed
        ):  # guaranteed by the mechanics; never exceed it
            self._set(
                task,
                'failed',
                f'internal: strike speed {plan.strike.speed:.3f} m/s above max_speed',
            )
            return
        task.plan, task.bounds, task.verdict = plan, gp.bounds, gp.verdict
        task.strikes += 1
        task.strike_pose, task.strike_time = self.pose, self.get_clock().now()
        self._still = 0
        self._publish_strike(plan)
        self._set(
            task,
            'striking',
            f'strike {task.strikes} of {task.strikes - 1 + len(gp.strikes)} planned',
        )

    def _publish_strike(self, plan):
        stamp = self.get_clock().now().to_msg()  # planned impact time: now
        frame = self.v['frame_id']
        ps = PoseStamped()
        ps.header.stamp, ps.header.frame_id = stamp, frame
        ps.pose.position.x, ps.pose.position.y = plan.strike.contact
        ps.pose.orientation = yaw_to_quaternion(plan.strike.heading)
        tw = TwistStamped()
        tw.header.stamp, tw.header.frame_id = stamp, frame
        tw.twist.linear.x, tw.twist.linear.y = plan.strike.velocity
        self.strike_pose_pub.publish(ps)
        self.cmd_vel_pub.publish(tw)

    # -- reporting ------------------------------------------------------------------
    def _publish_markers(self):
        if self.marker_pub.get_subscription_count() == 0:
            return
        task = self.task
        active = task is not None and task.state in ('striking', 'sliding')
        self.marker_pub.publish(
            markers.build(
                self.obj,
                self.v['frame_id'],
                self.get_clock().now().to_msg(),
                self.pose,
                task.goal
                if task is not None and task.state not in ('rejected', 'preempted')
                else None,
                task.plan if active else None,
            )
        )

    def _set(self, task, state, reason):
        task.state, task.reason = state, reason
        # rclpy pins one severity per call site, hence two calls.
        if state in ('failed', 'rejected'):
            self.get_logger().error(f'goal {task.id}: {state}: {reason}')
        else:
            self.get_logger().info(f'goal {task.id}: {state}: {reason}')
        self._publish_status(task)

    def _report_rejected(self, goal_id, reason):
        self.get_logger().error(f'goal {goal_id}: rejected: {reason}')
        status = DiagnosticStatus(
            level=DiagnosticStatus.ERROR,
            name=f'{self.get_name()}: goal',
            message='rejected',
            hardware_id='impulse_ros',
        )
        status.values = [
            KeyValue(key='goal_id', value=str(goal_id)),
            KeyValue(key='state', value='rejected'),
            KeyValue(key='reason', value=reason),
        ]
        self._publish_statuses([status])

    def _publish_status(self, task):
        kv = {
            'goal_id': task.id,
            'state': task.state,
            'strike': task.strikes,
            'reason': task.reason,
            'goal_x': task.goal.x,
            'goal_y': task.goal.y,
            'goal_theta': task.goal.theta,
        }
        if self.pose is not None:
            kv.update(
                pose_x=self.pose.x,
                pose_y=self.pose.y,
                pose_theta=self.pose.theta,
                position_error=self.pose.distance_to(task.goal),
                angle_error=self.pose.angle_error(task.goal),
            )
        if task.plan is not None:
            p = task.plan
            kv.update(
                v0=p.v0,
                omega0=p.omega0,
                rotation_branch=p.rotation,
                heading=p.heading,
                predicted_x=p.goal.x,
                predicted_y=p.goal.y,
                predicted_theta=wrap_angle(p.goal.theta),
                striker_speed=p.strike.speed,
            )
        if task.bounds is not None:
            kv.update(
                error_bound_position=task.bounds.position, error_bound_angle=task.bounds.angle
            )
        if task.verdict is not None:
            kv.update(
                performability_single=task.verdict.single, performability_multi=task.verdict.multi
            )
        status = DiagnosticStatus(
            level=_LEVEL[task.state],
            name=f'{self.get_name()}: goal',
            message=task.state,
            hardware_id='impulse_ros',
        )
        status.values = [
            KeyValue(key=k, value=(f'{v:.9g}' if isinstance(v, float) else str(v)))
            for k, v in kv.items()
        ]
        self._publish_statuses([status])

    def _publish_statuses(self, statuses):
        arr = DiagnosticArray(status=statuses)
        arr.header.stamp = self.get_clock().now().to_msg()
        self.diag_pub.publish(arr)


def main(args=None):
    return run(PlannerNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
