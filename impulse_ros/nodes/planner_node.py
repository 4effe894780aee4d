"""
Planner: turns goal poses into striker commands, closing the loop on the observed pose.

Subscribes ``puck/pose``, ``goal_pose``, ``diagnostics`` (a striker
driver's refusal of the strike it sent, by stamp) and, for each name in
``neighbours.names`` (the other objects, which every strike keeps clear of, with the
table's cushions, :mod:`impulse_ros.mechanics.scene`), ``neighbours/<name>/pose`` and
``neighbours/<name>/goal_pose`` (move that object: each object's goal is kept, one struck at a
time over the table in an order that blocks none, :class:`impulse_ros.goal.TableGoals`); publishes
``striker/strike_pose`` and ``striker/cmd_vel`` (equal stamps), one
``diagnostics`` status per goal and state change ("impulse_planner: goal", its ``object``
the name of the object it moves)
and the learnt table ("impulse_planner: model"), and RViz ``markers``.  The goal logic lives in
:mod:`impulse_ros.goal` and the physics in :mod:`impulse_ros.mechanics`; this
node translates messages, parameters and timers.
"""
from __future__ import annotations

from dataclasses import dataclass
import functools
import itertools
import os
import sys
import threading
import time

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import Pose2D as Pose2DMsg
from geometry_msgs.msg import PoseStamped, TwistStamped
from rclpy.node import Node
from visualization_msgs.msg import MarkerArray

from . import markers, params
from .msgs import pose_from_msg, reception_seconds, run, stamp_nanoseconds, yaw_to_quaternion
from .throttle import LogThrottle
from .worker import Worker
from ..config import FIRST_OBJECT
from ..goal import (
    GoalConfig,
    GoalLogic,
    GoalState,
    load_calibration,
    save_calibration,
    TableEstimator,
    TableGoals,
)
from ..mechanics import wrap_angle

_LEVEL = {GoalState.SUCCEEDED: DiagnosticStatus.OK, GoalState.PLANNING: DiagnosticStatus.OK,
          GoalState.STRIKING: DiagnosticStatus.OK, GoalState.SLIDING: DiagnosticStatus.OK,
          GoalState.PREEMPTED: DiagnosticStatus.WARN, GoalState.FAILED: DiagnosticStatus.ERROR,
          GoalState.REJECTED: DiagnosticStatus.ERROR}
_PRIOR_KEYS = ('object.', 'surface.', 'striker.', 'planner.prior_sigma')
#: what a calibration file calibrates: the object, and the nominal surface and striker
_CALIBRATES = ('object.', 'surface.', 'striker.friction', 'striker.restitution',
               'table.restitution', 'table.friction', 'scene.restitution', 'scene.friction')
#: [s] the interpreter's switch interval while this node runs: the plan thread and the
#: executor share the GIL, and at CPython's 5 ms the executor waits up to that long to take it
#: back after every wait for DDS and every system call (behind a box's learning on that
#: thread, poses waited 0.2 s: the subscription's whole queue)
SWITCH_INTERVAL = 5e-4


@dataclass(frozen=True)
class _Setup:
    """Everything derived from one accepted set of parameter values."""

    values: dict
    obj: object
    striker: object
    config: GoalConfig
    neighbours: dict = None   #: name → body


class PlannerNode(Node):
    """The impulse_planner node; see the module docstring."""

    def __init__(self, **kwargs):
        super().__init__('impulse_planner', **kwargs)
        # Goal ids stay unique across restarts: a start-up token, then a counter.
        self._boot = f'{int(time.time() * 1e3) % 10 ** 10:010d}{os.getpid() % 1000:03d}'
        self._ids = itertools.count(1)
        self._flood = LogThrottle()   # floods of bad poses or goals: logged in part
        self.setup = None
        self.goals = None                    #: TableGoals: one GoalLogic per object
        self.logic = None                    #: the first object's (puck's) GoalLogic
        # Plans (and the learning from each strike) are made off the executor's thread, so that
        # none delays a pose, a timer or a status; a finished plan wakes the executor (a guard
        # condition) to be taken at once.
        sys.setswitchinterval(min(sys.getswitchinterval(), SWITCH_INTERVAL))
        self._planner = Worker('impulse_plan')
        # What the next plans will need is prepared on a thread of its own: no plan waits
        # behind it (each object's models are prepared after every update of the table).
        self._preparer = Worker('impulse_prepare')
        self._plan_done = self.create_guard_condition(self._tick)
        # A plan that ends after the node is destroyed must not trigger its guard condition.
        self._wake_lock = threading.Lock()
        self._destroyed = False
        self._strike_stamp = None            #: [ns] stamp of the last strike sent
        self._refusals_seen = {}             #: driver status name → its refused count
        self.strike_pose_pub = self.create_publisher(PoseStamped, 'striker/strike_pose', 10)
        self.cmd_vel_pub = self.create_publisher(TwistStamped, 'striker/cmd_vel', 10)
        self.diag_pub = self.create_publisher(DiagnosticArray, 'diagnostics', 10)
        self.marker_pub = self.create_publisher(MarkerArray, 'markers', 10)
        self.neighbours, neighbour_specs = params.declare_neighbours(self)
        self._specs = (params.OBJECT + params.PLANNER + params.SHARED_SIM + params.SCENE
                       + neighbour_specs)
        params.declare(self, self._specs, build=self._build, apply=self._apply)
        for name in self.neighbours:
            self.create_subscription(Pose2DMsg, f'neighbours/{name}/pose',
                                     functools.partial(self._on_pose, name=name), 10)
            self.create_subscription(Pose2DMsg, f'neighbours/{name}/goal_pose',
                                     functools.partial(self._on_goal, name=name), 10)
        self.create_subscription(Pose2DMsg, 'puck/pose', self._on_pose, 10)
        self.create_subscription(Pose2DMsg, 'goal_pose', self._on_goal, 10)
        self.create_subscription(DiagnosticArray, 'diagnostics', self._on_diagnostics, 10)
        self.create_timer(0.05, self._tick)   # timeouts advance without new poses
        self.create_timer(0.1, self._publish_markers)
        s = self.setup
        self.get_logger().info(
            f'planning for {s.obj!r}; striker μ_s {s.striker.friction:g}, e '
            f'{s.striker.restitution:g}, ≤ {s.striker.max_speed:g} m/s; learning '
            f'{"on" if s.config.learn else "off"}; frame {s.values["frame_id"]}')

    # -- parameters ------------------------------------------------------------------
    def _now(self):
        return self.get_clock().now().nanoseconds * 1e-9

    def _build(self, values):
        obj = params.make_object(values)
        striker = params.make_striker(values)
        config = params.make_goal_config(values)
        obj.slide_twist(0.1, 0.0, 0.1)   # the body must answer before the set is accepted
        bodies = {n: params.make_neighbour(values, n) for n in self.neighbours}
        params.make_world(values, {})     # a table that cannot be built refuses the set
        return _Setup(dict(values), obj, striker, config, bodies)

    def _apply(self, setup: _Setup, names=()):
        previous, self.setup = self.setup, setup
        restart = previous is None or any(
            previous.values[k] != setup.values[k] for k in setup.values
            if k.startswith(_PRIOR_KEYS) or k == 'planner.calibration_file')
        estimator = None
        if restart:
            estimator = TableEstimator(setup.obj.friction, setup.striker.restitution,
                                       setup.striker.friction,
                                       prior_sigma=setup.values['planner.prior_sigma'])
            path = setup.values['planner.calibration_file']
            if path:
                self.get_logger().info(load_calibration(path, estimator, _subject(setup.values)))
        if self.goals is None:
            self.goals = TableGoals(self._logics(setup, estimator))
            self.logic = self.goals.first
        else:
            bodies = {FIRST_OBJECT: setup.obj, **setup.neighbours}
            for name, logic in self.goals.logics.items():
                logic.configure(bodies[name], setup.striker, setup.config, estimator)
        for name, logic in self.goals.logics.items():
            logic.set_world(self._world(name))
        self._publish_model()

    def _logics(self, setup, estimator):
        """Build a GoalLogic per object, the puck's first, all sharing one estimator."""
        def logic(name, body, source):
            return GoalLogic(body, setup.striker, setup.config, self._publish_strike,
                             self._publish_status, functools.partial(self._on_model, name),
                             self._log, estimator, clock=self._now, name=name,
                             pose_source=source, planner=self._planner,
                             preparer=self._preparer,
                             wake=self._wake)
        logics = {FIRST_OBJECT: logic(FIRST_OBJECT, setup.obj, 'puck/pose')}
        for name, body in setup.neighbours.items():
            logics[name] = logic(name, body, f'neighbours/{name}/pose')
        return logics

    def _world(self, name):
        """
        Return the world of object ``name``'s plans: the table and the other objects.

        Each where it was last seen; a neighbour not seen yet where the sim starts it, the
        puck (whose start only the sim knows) once it is seen.
        """
        v = self.setup.values
        starts = {n: params.neighbour_start(v, n) for n in self.neighbours}
        return params.make_world(v, self.goals.others(name, starts))

    # -- inputs ----------------------------------------------------------------------
    def _on_pose(self, msg, info, name=FIRST_OBJECT):
        # Two arguments: rclpy passes the message info, whose reception time times the pose.
        try:
            pose = pose_from_msg(msg)
        except ValueError as exc:
            source = self.goals.logics[name].pose_source
            text = self._flood.line(source, f'{source} ignored: {exc}')
            if text:
                self.get_logger().warning(text)
            return
        self.goals.on_pose(name, reception_seconds(self.get_clock(), info), pose)

    def _on_goal(self, msg, name=FIRST_OBJECT):
        goal_id = f'{self._boot}-{next(self._ids)}'
        self.goals.on_goal(name, self._now(), goal_id, float(msg.x), float(msg.y),
                           float(msg.theta))

    def _tick(self):
        self.goals.tick(self._now())

    def _on_diagnostics(self, msg):
        """Pass on a striker driver's refusal of the strike this planner sent last."""
        for status in msg.status:
            if not status.name.endswith(': commands'):
                continue
            values = {kv.key: kv.value for kv in status.values}
            count, key = values.get('refused'), values.get('last_refusal', '')
            if not key or self._refusals_seen.get(status.name) == count:
                continue
            self._refusals_seen[status.name] = count
            if values.get('last_refused_stamp') == str(self._strike_stamp):
                text = status.message.split(': ', 1)[-1]   # 'refused (<key>): <text>'
                self.goals.on_refusal(self._now(), key, text)

    # -- outputs ---------------------------------------------------------------------
    def _publish_strike(self, command):
        plan = command.plan
        stamp = self.get_clock().now().to_msg()   # planned impact time: now
        frame = self.setup.values['frame_id']
        ps = PoseStamped()
        ps.header.stamp, ps.header.frame_id = stamp, frame
        ps.pose.position.x, ps.pose.position.y = plan.strike.contact
        ps.pose.orientation = yaw_to_quaternion(plan.strike.heading)
        tw = TwistStamped()
        tw.header.stamp, tw.header.frame_id = stamp, frame
        tw.twist.linear.x, tw.twist.linear.y = plan.strike.velocity
        self._strike_stamp = stamp_nanoseconds(stamp)
        self.strike_pose_pub.publish(ps)
        self.cmd_vel_pub.publish(tw)

    def _log(self, level, text):
        if level == 'error':
            self.get_logger().error(text)
        elif level == 'warn':
            self.get_logger().warning(text)
        else:
            self.get_logger().info(text)

    def _on_model(self, name, estimate):
        self.goals.refresh_models(besides=name)   # the estimator is the whole table's
        self._publish_model()
        path = self.setup.values['planner.calibration_file']
        if path:
            try:
                save_calibration(path, self.logic.estimator, _subject(self.setup.values))
            except OSError as exc:
                self.get_logger().warning(f'cannot write calibration file {path}: {exc}',
                                          throttle_duration_sec=10.0)

    def _publish_model(self):
        if self.logic is None:
            return
        values = self.logic.estimator.estimate().as_values()
        values['learn'] = self.setup.config.learn
        status = DiagnosticStatus(level=DiagnosticStatus.OK, name=f'{self.get_name()}: model',
                                  message='learning' if self.setup.config.learn else 'configured',
                                  hardware_id='impulse_ros')
        status.values = [KeyValue(key=k, value=_text(v)) for k, v in values.items()]
        self._publish_statuses([status])

    def _log_status(self, task):
        # rclpy pins one severity per call site, hence a call per kind of line.
        line = f'goal {task.id} ({task.subject}): {task.state.value}: {task.reason}'
        if task.state is GoalState.REJECTED:      # as many as a flood of goals: in part
            text = self._flood.line(f'rejected {task.subject}', line, ', each on diagnostics')
            if text:
                self.get_logger().error(text)
        elif task.state is GoalState.FAILED:
            self.get_logger().error(line)
        else:
            self.get_logger().info(line)

    def _publish_markers(self):
        if self.marker_pub.get_subscription_count() == 0:
            return
        first, active = self.logic, self.goals.active
        task = active.task
        moving = task is not None and task.state in (GoalState.STRIKING, GoalState.SLIDING)
        shown = task is not None and task.state not in (GoalState.REJECTED, GoalState.PREEMPTED)
        self.marker_pub.publish(markers.build(
            first.obj, self.setup.values['frame_id'], self.get_clock().now().to_msg(),
            first.latest_pose, task.goal if shown else None, task.plan if moving else None,
            world=first.world, target=active.obj))

    def _publish_status(self, task):
        fields = {'goal_id': task.id, 'object': task.subject, 'state': task.state.value,
                  'strike': task.strikes, 'reason': task.reason}
        if task.goal is not None:
            fields.update(goal_x=task.goal.x, goal_y=task.goal.y, goal_theta=task.goal.theta)
        fields.update(task.extra)
        pose = task.pose or self.goals.logics[task.subject].latest_pose
        if pose is not None and task.goal is not None:
            fields.update(pose_x=pose.x, pose_y=pose.y, pose_theta=pose.theta,
                          position_error=pose.distance_to(task.goal),
                          angle_error=pose.angle_error(task.goal))
        if task.plan is not None:
            p = task.plan
            fields.update(v0=p.v0, omega0=p.omega0, rotation_branch=p.rotation,
                          heading=p.heading, predicted_x=p.goal.x, predicted_y=p.goal.y,
                          predicted_theta=wrap_angle(p.goal.theta),
                          striker_speed=p.strike.speed)
        if task.bounds is not None:
            fields.update(error_bound_position=task.bounds.position,
                          error_bound_angle=task.bounds.angle)
        if task.verdict is not None:
            v = task.verdict
            fields.update(performability_single=v.single, performability_multi=v.multi,
                          strikes_bound=v.strikes_bound)
            if v.single_case:
                fields.update(performability_single_case=v.single_case)
            if v.multi == 'eventually':
                fields.update(expected_strikes=v.expected_strikes, strikes_p99=v.strikes_p99)
        status = DiagnosticStatus(level=_LEVEL[task.state], name=f'{self.get_name()}: goal',
                                  message=task.state.value, hardware_id='impulse_ros')
        status.values = [KeyValue(key=k, value=_text(v)) for k, v in fields.items()]
        self._publish_statuses([status])
        self._log_status(task)   # after: a log line costs rclpy ~0.5 ms

    def _wake(self):
        """Wake the executor for a finished plan (from the planner's thread), unless destroyed."""
        with self._wake_lock:
            if not self._destroyed:
                self._plan_done.trigger()

    def destroy_node(self):
        """Drop the plans not started, abandon the one under way, then destroy the node."""
        with self._wake_lock:
            self._destroyed = True
        self._planner.shutdown()
        self._preparer.shutdown()
        super().destroy_node()

    def _publish_statuses(self, statuses):
        arr = DiagnosticArray(status=statuses)
        arr.header.stamp = self.get_clock().now().to_msg()
        self.diag_pub.publish(arr)


def _subject(values):
    """Return what a calibration file made with these parameter values calibrates."""
    return {k: v for k, v in sorted(values.items()) if k.startswith(_CALIBRATES)}


def _text(value):
    return f'{value:.9g}' if isinstance(value, float) else str(value)


def main(args=None):
    return run(PlannerNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
