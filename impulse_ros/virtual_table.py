"""
The whole loop without ROS: goal logic, command gate, simulated puck and tracker on a fake clock.

The planner node and the sim node are thin adapters around exactly these
classes (:class:`goal.GoalLogic`, :class:`sim.CommandGate`,
:class:`sim.SimulatedPuck`, :class:`sim.Tracker`), so this loop answers the
same questions as the nodes over DDS, thousands of times faster and
reproducibly: the real-table benchmark and the goal-logic tests run on it.
Clock: simulated seconds, stepped by ``1 / sim.rate``; the tracker samples
at ``sim.publish_rate``; timers tick at 20 Hz as the planner's do.  With
``plan_latency`` each plan takes that much clock time, as a slow planner's does
in a node: the table goes on meanwhile, and the tracker samples that arrive
queue up and reach the planner, stamped when it reads them, once it is back.
The sim's refusals reach the planner the same way (``GoalLogic.on_refusal``), as
the node's ``diagnostics`` do.  :meth:`VirtualTable.bump` and
:meth:`VirtualTable.set_table` change the truth behind the planner's back.
"""
from __future__ import annotations

from concurrent import futures
from dataclasses import dataclass, replace
import functools
import math

from . import config
from .goal import GoalLogic, GoalState, TableEstimator, TableGoals
from .mechanics import Pose2D
from .mechanics.scene.shots import unplanned
from .sim import CommandGate, SimulatedPuck, Tracker
from .sim.commands import NS
from .sim.puck import PUCK

__all__ = ['GoalOutcome', 'VirtualTable']


@dataclass(frozen=True)
class GoalOutcome:
    """How one goal ended, with what the benchmark counts."""

    state: GoalState
    strikes: int
    reason: str
    position_error: float        #: [m] true final position error (from the sim's truth)
    angle_error: float           #: [rad]
    duration: float              #: [s] from goal to terminal status
    refused: int                 #: strikes the sim refused (a moving puck among them)
    contacts: int = 0            #: contacts the sim played during the goal that no plan asked for
    displaced: float = 0.0       #: [m] largest move of any other object during the goal


@dataclass(frozen=True)
class StatusRecord:
    """One status as the planner sent it."""

    goal_id: str
    subject: str
    state: GoalState
    reason: str


class _AtOnce:
    """An executor that runs each job as it is submitted (``submit`` returns its future)."""

    def submit(self, fn):
        future = futures.Future()
        try:
            future.set_result(fn())
        except Exception as exc:  # noqa: B902 - handed over, as a thread pool would
            future.set_exception(exc)
        return future


#: Run what a logic prepares in the step that asks for it (``VirtualTable(preparer=AT_ONCE)``).
AT_ONCE = _AtOnce()


class VirtualTable:
    """
    Planner values and sim values (both parameter dicts, see :mod:`impulse_ros.config`).

    The planner believes ``planner`` (its object, surface and striker); the
    table is ``sim`` (the truth: its μ, e, μ_s, noise and tracker).
    """

    def __init__(self, planner, sim, estimator: TableEstimator = None,
                 command_delay=0.0, plan_latency=0.0, preparer=None):
        self.t = 0.0
        #: where each logic prepares the models ahead (``GoalLogic.preparer``): None, not at
        #: all (a plan computes what it needs); :data:`AT_ONCE`, in the step, as the node's
        #: own thread would before the next goal
        self.preparer = preparer
        self.command_delay = command_delay     #: [s] from the planner's send to the striker
        self.plan_latency = plan_latency       #: [s] of clock time each plan takes
        self._in_flight = []
        self.dt = 1.0 / sim['sim.rate']
        self.sample_period = 1.0 / sim['sim.publish_rate']
        self._next_sample = 0.0
        self._next_tick = 0.0
        self.statuses = []
        self.status_log = []                   #: every status as sent: StatusRecord
        self.refusals = []
        self._unread_refusals = []             #: refusals the planner has not read yet
        self._strike_stamp = None              #: [ns] of the command the planner sent last
        self.moving_strikes = 0                #: commands that reached a sliding object
        self.unplanned = 0                     #: contacts the sim played that no plan asked for
        self.goals = TableGoals(self._logics(planner, estimator))
        self.logic = self.goals.first           #: the puck's
        start = Pose2D(sim['sim.initial_x'], sim['sim.initial_y'], sim['sim.initial_theta'])
        self.puck = SimulatedPuck(config.make_object(sim), config.make_striker(sim), start,
                                  config.make_error_model(sim, 'sim.noise.'),
                                  sim['sim.noise.seed'])
        self.tracker = Tracker(sim['sim.pose_noise.position'], sim['sim.pose_noise.angle'],
                               sim['sim.pose_dropout'], sim['sim.pose_latency'],
                               sim['sim.pose_outliers'], seed=sim['sim.noise.seed'] + 1)
        self.gate = CommandGate(sim['frame_id'], sim['striker.max_speed'],
                                sim['sim.command_timeout'], sim['sim.orientation_tolerance'])
        self._ids = 0
        self.neighbour_trackers = {}
        self._scene(planner, sim)

    def _logics(self, planner, estimator):
        """Build a GoalLogic per object the planner knows, the puck's first, one estimator."""
        striker, cfg = config.make_striker(planner), config.make_goal_config(planner)
        first = GoalLogic(config.make_object(planner), striker, cfg, self._on_strike,
                          self._on_status, functools.partial(self._on_model, PUCK),
                          estimator=estimator, clock=self._planner_clock,
                          preparer=self.preparer)
        logics = {PUCK: first}
        for n in planner.get('neighbours.names', []):
            logics[n] = GoalLogic(config.make_neighbour(planner, n), striker, cfg,
                                  self._on_strike, self._on_status,
                                  functools.partial(self._on_model, n),
                                  estimator=first.estimator, clock=self._planner_clock, name=n,
                                  preparer=self.preparer)
        return logics

    def _on_status(self, task):
        """Keep the task (it changes on) and what this status said (it does not)."""
        self.statuses.append(task)
        self.status_log.append(StatusRecord(task.id, task.subject, task.state, task.reason))

    def _on_model(self, name, estimate):
        """Refresh the other objects' models: a strike of ``name`` taught the whole table."""
        self.goals.refresh_models(besides=name)

    def _scene(self, planner, sim):
        """
        Place the table and the neighbours: the truth from ``sim``, the belief from ``planner``.

        Each names its own ``neighbours.names``: a neighbour the planner is not told of is
        not in its world, but the sim plays it all the same.
        """
        truth = config.neighbours_at_start(sim)
        table = config.make_world({**self._scene_defaults(), **sim}, truth).table
        if table is not None or truth:
            self.puck.set_surroundings(table, truth, sim.get('scene.restitution', 0.9),
                                       sim.get('scene.friction', 0.1))
        known = list(planner.get('neighbours.names', []))
        starts = {n: config.neighbour_start(planner, n) for n in known}
        for name, logic in self.goals.logics.items():
            logic.set_world(config.make_world({**self._scene_defaults(), **planner},
                                              self.goals.others(name, starts)))
        for k, n in enumerate(n for n in known if n in truth):
            self.neighbour_trackers[n] = Tracker(
                sim['sim.pose_noise.position'], sim['sim.pose_noise.angle'],
                sim['sim.pose_dropout'], sim['sim.pose_latency'], sim['sim.pose_outliers'],
                seed=sim['sim.noise.seed'] + 2 + k)

    @staticmethod
    def _scene_defaults():
        return {s.name: s.default for s in config.SCENE}

    def _on_strike(self, command):
        """Send a command: it reaches the striker ``command_delay`` later, stamped now."""
        self._strike_stamp = round(self.t * NS)
        self._in_flight.append((self.t + self.command_delay, self.t, command))

    def _deliver(self, stamp, command):
        """Do what the sim node does with the two halves of a command."""
        s = command.plan.strike
        q = (0.0, 0.0, math.sin(0.5 * s.heading), math.cos(0.5 * s.heading))
        now, stamp = round(self.t * NS), round(stamp * NS)
        if self.puck.sliding:   # the truth: this strike reached a moving object
            self.moving_strikes += 1
        _, refused = self.gate.offer_pose(now, stamp, 'odom', s.contact, q,
                                          self.puck.inward_normal)
        request, more = self.gate.offer_velocity(now, stamp, 'odom',
                                                 (s.velocity[0], s.velocity[1], 0.0),
                                                 (0.0, 0.0, 0.0))
        refusals = refused + more
        if request is not None:
            try:
                played = len(self.puck.contacts)
                self.puck.strike(self.t, request.contact, request.velocity)
                self.gate.accept()
                self.unplanned += unplanned([c for _, c in self.puck.contacts[played:]],
                                            command.plan.contacts)
            except ValueError as exc:
                refusals.append(self.gate.refuse('physics', str(exc), request.stamp))
        self.refusals += refusals
        self._unread_refusals += refusals

    def bump(self, pose: Pose2D):
        """Teleport the object to ``pose`` at rest, as the sim node's ``sim/set_pose`` does."""
        self.puck.teleport(pose)
        self.tracker.clear()
        self.tracker.observe(self.t, pose)   # the node publishes at once

    def set_table(self, friction=None, restitution=None, striker_friction=None):
        """
        Change the true table at run time, behind the planner's back (None keeps a value).

        ``friction``: the surface's μ; ``restitution`` e and ``striker_friction`` μ_s: the
        striker's.  A slide under way ends with the old models.
        """
        obj, striker = self.puck.obj, self.puck.striker
        if friction is not None:
            obj = obj.with_friction(friction)
        changes = {k: v for k, v in (('restitution', restitution),
                                     ('friction', striker_friction)) if v is not None}
        self.puck.configure(obj, replace(striker, **changes) if changes else striker)

    def _read_refusals(self):
        """
        Feed the refusals that reached the planner to its logic.

        As the planner node does: only a refusal of the strike it sent last (by stamp).
        """
        unread, self._unread_refusals = self._unread_refusals, []
        for refusal in unread:
            if refusal.stamp == self._strike_stamp:
                self.goals.on_refusal(self.t, refusal.key, refusal.text)

    def _planner_clock(self):
        """Read the planner's clock after a plan: ``plan_latency`` of table time has passed."""
        end = self.t + self.plan_latency
        while self.t < end:   # the planner is busy: nothing reaches it
            self._advance_table()
        return self.t

    def _advance_table(self):
        """One sim step of the table alone: the puck, commands arriving, the tracker sampling."""
        self.t += self.dt
        self.puck.advance(self.t)
        while self._in_flight and self._in_flight[0][0] <= self.t:
            _, stamp, command = self._in_flight.pop(0)
            self._deliver(stamp, command)
        if self.t >= self._next_sample:
            self._next_sample += self.sample_period
            self.tracker.observe(self.t, self.puck.pose)
            for name, tracker in self.neighbour_trackers.items():
                tracker.observe(self.t, self.puck.neighbours[name][1])

    def step(self):
        """Advance the fake clock by one sim step."""
        self._advance_table()
        self._read_refusals()
        for name, tracker in self._trackers():
            for seen in tracker.due(self.t):
                self.goals.on_pose(name, self.t, seen)
        if self.t >= self._next_tick:
            self._next_tick += 0.05
            self.goals.tick(self.t)

    def _trackers(self):
        """Yield (name, tracker) of every object the planner sees, the puck first."""
        yield PUCK, self.tracker
        yield from self.neighbour_trackers.items()

    def settle(self, seconds):
        """Run the clock for ``seconds`` with no goal change."""
        end = self.t + seconds
        while self.t < end:
            self.step()

    def run_goal(self, x, y, theta, timeout=120.0, subject=PUCK) -> GoalOutcome:
        """
        Send a goal for ``subject`` (the puck or a neighbour) and run until it ends.

        Or until ``timeout`` simulated seconds pass.  The errors are the subject's true ones;
        ``displaced`` is the largest move of any other object.
        """
        self._ids += 1
        refused_before, contacts_before = len(self.refusals), self.unplanned
        names = [PUCK, *self.puck.neighbours]
        before = {n: self.puck.state_of(n)[0] for n in names}
        t0 = self.t
        task = self.goals.on_goal(subject, self.t, str(self._ids), x, y, theta)
        while not task.state.terminal and self.t - t0 < timeout:
            self.step()
        truth = self.puck.state_of(subject)[0]
        goal = task.goal or Pose2D(0.0, 0.0, 0.0)
        moved = max([before[n].distance_to(self.puck.state_of(n)[0]) for n in names
                     if n != subject] + [0.0])
        return GoalOutcome(task.state, task.strikes, task.reason, truth.distance_to(goal),
                           truth.angle_error(goal), self.t - t0,
                           len(self.refusals) - refused_before,
                           self.unplanned - contacts_before, moved)
