"""
The goals of every object on one table: kept per object, placed one at a time, in an order.

A table holds the first object (``puck``) and its neighbours, each with a
:class:`GoalLogic` of its own (its rest detector, its tasks) and, typically, one
shared :class:`TableEstimator` (the surface and the striker are the table's).
:class:`TableGoals` routes each object's poses to its own logic and, as a
neighbour's pose, into the world every other logic plans in.  A goal for an object
replaces that object's goal (``preempted by goal <id>``) and is kept beside the goals
of the others: one striker, so one goal has the *turn* at a time, until it ends; the
others wait (``queued behind goal <id> for <name>``).  The next turn goes by
:func:`~..mechanics.scene.order.placement_order`: an object whose way to its goal crosses
another's goal, or whose approach another's goal would block, goes first; one whose way
crosses an object still to move waits for it.  An object placed at its goal is one no
later plan may move (``World.placed``: every strike keeps clear of it, no carom strikes
it); should one be displaced all the same while a strike is in flight, its goal is struck
again (``restoring <name>``).  One moved while nothing is struck was moved by a hand: it is
left where it was put (a striker that struck back at a hand would be a hazard).  The goals
still to be reached are part of the world too (``World.goals``): a carom's cue may not come
to rest on another object's goal, and a cue with a goal of its own must rest within reach.
No logic plans while another object is seen sliding, since the world it would plan in is
not yet known.  An object whose pose stream is silent for longer than ``pose_timeout``
counts as lying where it was last seen (or where it was configured to start).
"""
from __future__ import annotations

from dataclasses import replace
import functools
import math

from .logic import GoalLogic
from .states import GoalState
from ..mechanics.scene.order import Placement, placement_order

__all__ = ['TableGoals']


class TableGoals:
    """
    The logics of the objects on one table, by name, the first object's first.

    ``logics``: {name: :class:`GoalLogic`}; each logic's ``name`` is its key.
    """

    def __init__(self, logics: dict):
        self.logics = dict(logics)
        for name, logic in self.logics.items():
            if logic.name != name:
                raise ValueError(f'the logic of {name!r} is named {logic.name!r}')
            logic.elsewhere = functools.partial(self.wait_reason, name)
        self._now = -math.inf   #: [s] latest clock time seen
        self.turn = None        #: the name of the object whose goal has the turn
        self._restores = 0
        #: placed objects seen moving while a strike was in flight: ours to restore
        self._displaced = set()

    @property
    def first(self) -> GoalLogic:
        """Return the first object's logic (``goal_pose``, ``puck/pose``)."""
        return next(iter(self.logics.values()))

    @property
    def active(self) -> GoalLogic:
        """Return the logic whose goal has the turn, else the one whose goal arrived last."""
        if self.turn is not None and self._open(self.turn):
            return self.logics[self.turn]
        tasks = [(logic.task, logic) for logic in self.logics.values() if logic.task is not None]
        running = [logic for task, logic in tasks if not task.state.terminal]
        if running:
            return running[0]
        return max(tasks, key=lambda e: e[0].arrival)[1] if tasks else self.first

    # -- inputs ------------------------------------------------------------------
    def on_pose(self, name, t, pose):
        """Take a tracker sample of object ``name`` at clock time ``t`` [s]."""
        self._now = max(self._now, t)
        own = self.logics[name]
        for other, logic in self.logics.items():
            if other != name:
                logic.on_neighbour(name, pose, own.base_obj)
        own.on_pose(t, pose)
        task = own.task
        if task is not None and task.state is GoalState.SUCCEEDED and own.rest.motion_seen \
                and not own.rest.at_rest and self._striking():
            self._displaced.add(name)

    def _striking(self):
        """Whether a strike of ours is in flight (sent, or its object still sliding)."""
        return any(logic.task is not None and logic.task.state in (GoalState.STRIKING,
                                                                   GoalState.SLIDING)
                   for logic in self.logics.values())

    def on_goal(self, name, t, goal_id, x, y, theta):
        """
        Take a goal for object ``name``; return its task.

        It replaces ``name``'s own goal and is kept beside the other objects' goals, placed
        in its turn (see the module).
        """
        if name not in self.logics:
            raise ValueError(f'no object named {name!r} on this table (its objects: '
                             f'{", ".join(self.logics)})')
        self._now = max(self._now, t)
        return self.logics[name].on_goal(t, goal_id, x, y, theta)

    def tick(self, t):
        """Advance every logic's timeouts, and hand on the turn (call a few times per second)."""
        self._now = max(self._now, t)
        if not self.moving_besides(None):
            self._take_turn()          # also when no goal waits: a placed object may be off
        for logic in self.logics.values():
            logic.tick(t)

    def on_refusal(self, t, key, text):
        """Pass the striker's refusal to the logic whose goal runs (the others log it)."""
        self.active.on_refusal(t, key, text)

    def refresh_models(self, besides=None):
        """Have every logic but ``besides`` plan with the shared estimator's new table."""
        for name, logic in self.logics.items():
            if name != besides:
                logic.refresh_models()

    # -- the rest of the table -----------------------------------------------------
    def others(self, name, starts=None):
        """
        Return {other: (body, pose)}: every object but ``name``, for ``name``'s world.

        Each where it was last seen, else at ``starts[other]`` (where it was configured to
        start); an object neither seen nor given a start is left out until it is seen.
        """
        starts = starts or {}
        out = {}
        for other, logic in self.logics.items():
            pose = logic.latest_pose or starts.get(other)
            if other != name and pose is not None:
                out[other] = (logic.base_obj, pose)
        return out

    def moving_besides(self, name):
        """
        Return why an object other than ``name`` may still be sliding, or ''.

        An object counts as still once its own rest detector says so; one never seen, or
        silent for longer than its ``pose_timeout``, lies where it was last seen.
        """
        for other, logic in self.logics.items():
            seen = logic.last_pose_time
            if other == name or seen is None or self._now - seen > logic.config.pose_timeout:
                continue
            if not logic.rest.at_rest:
                return f'waiting for {other} to come to rest'
        return ''

    def wait_reason(self, name):
        """Return why ``name``'s goal may not be planned now ('' when it may): the turn."""
        moving = self.moving_besides(name)
        if moving:
            return moving
        turn = self._take_turn()
        if turn is None or turn == name:
            return ''
        return f'queued behind goal {self.logics[turn].task.id} for {turn}'

    def placed(self, besides=None):
        """Return the names of the objects at the goal they last reached (but ``besides``)."""
        out = set()
        for name, logic in self.logics.items():
            task = logic.task
            if name != besides and task is not None and task.state is GoalState.SUCCEEDED:
                out.add(name)
        return frozenset(out)

    def asked(self, besides=None):
        """Return {name: goal pose} of the objects whose goals are still to be reached."""
        return {name: self.logics[name].task.goal for name in self.logics
                if name != besides and self._open(name)}

    def _open(self, name):
        task = self.logics[name].task
        return task is not None and task.goal is not None and not task.state.terminal

    def _take_turn(self):
        """
        Return whose goal has the turn, handing it on when the last one has ended.

        A goal that has not been struck nor is being planned yet gives way to one a
        later goal must follow (a goal arriving a moment after another is ordered too).
        """
        if self.turn is not None and self._open(self.turn) and self.logics[self.turn].engaged:
            return self.turn                 # struck, or planning: it keeps the turn
        self._restore_displaced()
        waiting = sorted((self.logics[n].task.arrival, k, n)
                         for k, n in enumerate(self.logics) if self._open(n))
        if not waiting:
            self.turn = None
            return None
        order = placement_order([self._placement(n) for _, _, n in waiting],
                                self.first.world.striker_radius, self.first.world.margin)
        self.turn = order[0]
        logic = self.logics[self.turn]
        logic.world = replace(logic.world, placed=self.placed(besides=self.turn),
                              goals=self.asked(besides=self.turn))
        return self.turn

    def _placement(self, name):
        logic = self.logics[name]
        start = logic.latest_pose or logic.task.goal
        return Placement(name, logic.base_obj.radius, start, logic.task.goal)

    def _restore_displaced(self):
        """
        Give an object a strike pushed off the goal it had reached that goal again, saying so.

        Judged by its rest estimate (the tracker's noise averaged), beyond the tolerance by
        three times that estimate's σ: noise alone never sends an object back.  Only an
        object seen moving while a strike was in flight is ours to restore (``on_pose``).
        """
        for name, logic in self.logics.items():
            task = logic.task
            if task is None or task.state is not GoalState.SUCCEEDED or not logic.rest.at_rest:
                continue
            if name not in self._displaced:
                continue
            self._displaced.discard(name)
            rest, cfg = logic.rest.estimate(), logic.config
            off = rest.pose.distance_to(task.goal)
            turned = rest.pose.angle_error(task.goal)
            if off > cfg.position_tolerance + 3.0 * rest.position_sigma or \
                    turned > cfg.angle_tolerance + 3.0 * rest.angle_sigma:
                self._restores += 1
                logic.on_goal(self._now, f'{task.id}-restore{self._restores}',
                              task.goal.x, task.goal.y, task.goal.theta,
                              why=f'restoring {name}: displaced {off * 1000:.1f} mm from its '
                                  f'goal {task.id}')
