"""
The goals of every object on one table: one goal at a time, the others kept clear.

A table holds the first object (``puck``) and its neighbours, each with a
:class:`GoalLogic` of its own (its rest detector, its tasks) and, typically, one
shared :class:`TableEstimator` (the surface and the striker are the table's).
:class:`TableGoals` routes each object's poses to its own logic and, as a
neighbour's pose, into the world every other logic plans in; a new goal for any
object preempts the goal of any other (one striker, one goal at a time; the
status names the object, ``GoalTask.subject``); and no logic plans while another
object is seen sliding, since the world it would plan in is not yet known.  An
object whose pose stream is silent for longer than ``pose_timeout`` counts as
lying where it was last seen (or where it was configured to start).
"""
from __future__ import annotations

import functools
import math

from .logic import GoalLogic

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
            logic.elsewhere = functools.partial(self.moving_besides, name)
        self._now = -math.inf   #: [s] latest clock time seen

    @property
    def first(self) -> GoalLogic:
        """Return the first object's logic (``goal_pose``, ``puck/pose``)."""
        return next(iter(self.logics.values()))

    @property
    def active(self) -> GoalLogic:
        """Return the logic whose goal runs, else the one whose goal arrived last."""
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

    def on_goal(self, name, t, goal_id, x, y, theta):
        """
        Take a goal for object ``name``; return its task.

        A goal that is accepted (it becomes its logic's task) preempts every other
        object's running goal, naming the new goal and its object.
        """
        self._now = max(self._now, t)
        logic = self.logics[name]
        task = logic.on_goal(t, goal_id, x, y, theta)
        if logic.task is task:
            for other in self.logics.values():
                if other is not logic:
                    other.preempt(f'preempted by goal {goal_id} for {name}')
        return task

    def tick(self, t):
        """Advance every logic's timeouts (call a few times per second)."""
        self._now = max(self._now, t)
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
