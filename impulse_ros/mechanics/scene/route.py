"""
Planning in a world with edges and neighbours: strikes that keep clear, or a way around.

:func:`plan_goal_in_world` plans as :func:`~..shapes.plan_goal_for` does, then holds every
strike of the plan to :func:`.clearance.check_strike`.  A plan that is not clear (or a goal
no direct strike reaches: the friction cone, the speed limit) is replaced, in this order, by
a bank shot whose error bounds are within the tolerances (one strike does it,
:mod:`.shots`), by a route through a waypoint (a first strike to it, then the plan from it,
each checked the same way; the least energy of the first few clear routes, nearest detours
first), by any clear bank shot, and by a carom (a neighbour struck into the object: it moves
the neighbour, so it comes last); where none is clear the goal is refused with what blocks
it (:class:`Blocked`), unless ``probe``
allows a *probe*: while the table is still being learnt the error model is wide (μ known
to some tens of percent, so every slide's region is long) and nothing far is provably clear;
a short strike whose whole region is clear, toward the goal where possible, then teaches
the model what the next plan needs.  The goal logic re-plans after every strike, so only
the first strike is ever executed as planned.
"""
from __future__ import annotations

import functools
import math

import numpy as np

from .clearance import check_start, check_strike, World
from .scene import OVERLAP
from .shots import plan_bank_shots, plan_caroms, ShotRefused
from ..errors import ErrorModel
from ..geometry import Pose2D, segment_distance
from ..planning import GoalPlan
from ..shapes import error_bounds_for, plan_goal_for, single_strike_for
from ..striker import Infeasibility, InfeasibleStrike
from ..verdict import Performability

__all__ = ['Blocked', 'plan_goal_in_world', 'probe_strike', 'waypoints']

#: Waypoints tried at most per goal (nearest detours first).
MAX_WAYPOINTS = 16
#: Clear routes compared for the least energy before the search stops.
ROUTES = 3
#: [m] probe lengths tried (longest first: a longer slide teaches more), and directions.
PROBE_LENGTHS = (0.12, 0.08, 0.05, 0.03)
PROBE_DIRECTIONS = 16


class Blocked(InfeasibleStrike):
    """No clear plan: ``blocker`` names what is in the way (a neighbour, a cushion, 'reach')."""

    def __init__(self, message, blocker=''):
        super().__init__(message, Infeasibility.NO_SINGLE)
        self.blocker = blocker


def _chain_verdict(obj, striker, strikes, model, world, first_included=True):
    """
    Return the :class:`Verdict` of the first strike that is not clear, or None.

    The first strike is held to its whole error region under ``model``; the later ones to
    their nominal paths: they are planned again, each from where the one before ended and
    with what it taught, before they are struck.
    """
    for k, plan in enumerate(strikes):
        exact = k > 0 or not first_included
        verdict = check_strike(obj, striker, plan, ErrorModel() if exact else model, world)
        if not verdict.clear:
            return verdict
    return None


def _check_ends(obj, start, goal, world):
    """Refuse a goal (or a start) that overlaps a neighbour or the cushions."""
    if world.table is not None:
        x0, y0, x1, y1 = world.table.bounds
        if not (x0 <= goal.x <= x1 and y0 <= goal.y <= y1):
            raise Blocked('the goal is off the table', 'table')
    # Touching is allowed, to the scene's own tolerance (a goal against a cushion: −4e-17 m).
    if check_start(obj, goal, world) < -OVERLAP:
        raise Blocked('the goal overlaps a neighbour or a cushion', 'goal')


def waypoints(obj, start, goal, world, blocker=''):
    """
    Return the candidate via points, shortest detour first (each a :class:`Pose2D`).

    Around the blocking neighbour (a ring at 1.5, 2.2 and 3 times the sum of the two bounding
    radii) and across the straight route (offsets of 2 to 6 object radii either side of its
    middle); each on the table and clear of everything by the margin.
    """
    mid = ((start.x + goal.x) / 2, (start.y + goal.y) / 2)
    d = math.hypot(goal.x - start.x, goal.y - start.y) or 1.0
    nx, ny = -(goal.y - start.y) / d, (goal.x - start.x) / d
    # Short of the goal on the straight route, the furthest first (an approach strike whose
    # error region is small enough near an edge; under a wide model, while the table is
    # still being learnt, a short probe strike), then across the route, then round the
    # blocker.
    pts = [(start.x + f * (goal.x - start.x), start.y + f * (goal.y - start.y))
           for f in (0.85, 0.7, 0.5, 0.3, 0.15, 0.08, 0.04)]
    for k in (2.0, 3.0, 4.5, 6.0, 9.0):
        for side in (-1, 1):
            pts.append((mid[0] + side * k * obj.radius * nx, mid[1] + side * k * obj.radius * ny))
    if blocker in (world.neighbours or {}):
        body, pose = world.neighbours[blocker]
        for scale in (1.5, 2.2, 3.0):
            r = scale * (body.radius + obj.radius)
            for a in np.linspace(0.0, 2.0 * math.pi, 12, endpoint=False):
                pts.append((pose.x + r * math.cos(a), pose.y + r * math.sin(a)))
    out = []
    for x, y in pts:
        first, second = math.hypot(x - start.x, y - start.y), math.hypot(goal.x - x, goal.y - y)
        f = first / (first + second) if first + second > 0.0 else 0.5
        # Turning on the way, or not at all (a pure translation needs no spin: every kind
        # can be struck through its centre of mass; the last leg turns it).
        for yaw in (start.toward(goal, f).theta, start.theta):
            w = Pose2D(x, y, yaw)
            if _legs_pass_clear(obj, (start, w, goal), world) and \
                    check_start(obj, w, world) >= 2.0 * world.margin:
                out.append((first + second, len(out), w))
    return [w for _, _, w in sorted(out)][:MAX_WAYPOINTS]


def _legs_pass_clear(obj, poses, world):
    """Whether the straight legs through ``poses`` keep the bounding discs apart (a prefilter)."""
    for body, pose in (world.neighbours or {}).values():
        room = body.radius + obj.radius + world.margin
        for a, b in zip(poses, poses[1:]):
            if segment_distance((pose.x, pose.y), (a.x, a.y), (b.x, b.y)) < room:
                return False
    return True


def plan_goal_in_world(obj, striker, start: Pose2D, goal: Pose2D, model, world: World, *,
                       position_tolerance, angle_tolerance, max_strikes,
                       probe=False, explore=False, name='object') -> GoalPlan:
    """
    Return a :class:`~..planning.GoalPlan` whose strikes keep clear of ``world``.

    Raises :class:`Blocked` naming what is in the way when no clear plan exists within
    ``max_strikes`` (``blocked by ring``, ``out of reach``, ``against the cushion``, …), and
    :class:`~..striker.InfeasibleStrike` when the goal cannot be planned at all.  With
    ``probe`` (the caller learns from every strike) a blocked goal gets a clear probe
    strike instead where one exists (:func:`probe_strike`); with ``explore`` (it learns the
    cushions) a clear bank shot is preferred to a route.  An empty world (no table, no
    neighbours, no reach) has nothing to keep clear of: the plan is :func:`plan_goal_for`'s.
    ``name`` is the object's in the plans' contacts (:attr:`StrikePlan.contacts`).
    """
    tol = {'position_tolerance': position_tolerance, 'angle_tolerance': angle_tolerance}
    if world.empty:
        return plan_goal_for(obj, striker, start, goal, model, max_strikes=max_strikes, **tol)
    _check_ends(obj, start, goal, world)

    refusals = []

    def shot(why, kind):
        found = _shot_plan(obj, striker, start, goal, model, world, tol, why, kind, name)
        if isinstance(found, str):
            refusals.append(found)
            return None
        return found
    try:
        direct = plan_goal_for(obj, striker, start, goal, model, max_strikes=max_strikes, **tol)
    except InfeasibleStrike as exc:       # the cone or the speed limit: a shot may do
        found = shot(str(exc), 'bank') or shot(str(exc), 'bank twice') \
            or shot(str(exc), 'carom')
        if found is None:
            raise
        return found
    blocked = _chain_verdict(obj, striker, direct.strikes, model, world)
    if blocked is None:
        return direct
    bank = shot(blocked.reason, 'bank')
    if bank is not None and (bank.verdict.single == 'yes' or explore):
        # One strike does it, and no route can do better; or the caller learns the cushions,
        # and a strike nearer the goal than a route's first teaches them.
        return bank
    routes = []
    if max_strikes >= 2:
        for w in waypoints(obj, start, goal, world, blocked.blocker):
            route = _via(obj, striker, start, w, goal, model, world, max_strikes, tol)
            if route is not None:
                routes.append(route)
                if len(routes) == ROUTES:
                    break
    if not routes:
        found = bank or shot(blocked.reason, 'bank twice') or shot(blocked.reason, 'carom')
        if found is not None:
            return found
        why = '; '.join([f'{blocked.reason}; no clear route within {max_strikes} strikes',
                         *refusals])
        found = probe_strike(obj, striker, start, goal, model, world) \
            if probe and max_strikes >= 2 else None
        if found is None:
            raise Blocked(why, blocked.blocker)
        verdict = Performability('no', 'maybe', 0, f'{why} under the model as learnt so far: '
                                 'a probe strike to learn from')
        return GoalPlan([found], None, why, mode='probe', report=functools.partial(
            _first_bounds, verdict, obj, striker, found, model))
    _, w, strikes = min(routes, key=lambda r: r[0])
    reason = f'the direct strike is {blocked.reason}'
    verdict = Performability('no', 'maybe', 0, f'{reason}; routed through ({w.x:.3f}, '
                             f'{w.y:.3f}) m: no strike bound is proved for a route')
    return GoalPlan(strikes, None, reason, mode='routed', report=functools.partial(
        _first_bounds, verdict, obj, striker, strikes[0], model))


def _first_bounds(verdict, obj, striker, plan, model):
    """Return the report (bounds of ``plan``, ``verdict``) of a plan whose verdict is known."""
    return error_bounds_for(obj, striker, plan, model), verdict


def _shot_plan(obj, striker, start, goal, model, world, tol, why, kind, name):
    """
    Return the GoalPlan of a clear shot of ``kind``, or why there is none.

    ``kind`` 'bank' (off one cushion), 'bank twice' (off two) or 'carom'; ``why`` says what
    was wrong with the direct strike.  A carom moves a neighbour (the cue), so it is tried
    only once neither the direct strike, a bank shot nor a route does.
    """
    args = (obj, striker, start, goal, model, world)
    try:
        if kind == 'carom':
            shot, bounds = plan_caroms(*args, angle_tolerance=tol['angle_tolerance'], name=name)
        else:
            shot, bounds = plan_bank_shots(*args, angle_tolerance=tol['angle_tolerance'],
                                           name=name, cushions=(1,) if kind == 'bank' else (2,))
    except ShotRefused as exc:
        return str(exc)
    single = 'yes' if bounds.within(tol['position_tolerance'], tol['angle_tolerance']) \
        else 'maybe'
    how = (f'a carom: {shot.struck} struck into it' if kind == 'carom'
           else f'a bank shot off {"/".join(dict.fromkeys(shot.contacts))}')
    verdict = Performability(single, 'maybe', 0, f'the direct strike: {why}; {how} (error '
                             'bounds sampled through the contacts)',
                             single_case='' if single == 'yes' else 'a')
    return GoalPlan([shot.plan], shot.plan, '', bounds, verdict, mode=shot.mode)


def probe_strike(obj, striker, start: Pose2D, goal: Pose2D, model, world: World):
    """
    Return a short strike whose whole error region under ``model`` is clear, or None.

    Translations of ``PROBE_LENGTHS`` in ``PROBE_DIRECTIONS`` directions, the longest first
    (a longer slide teaches the model more) and, of one length, those that end nearest the
    goal first; the first whose :func:`.clearance.check_strike` passes.
    """
    heading = math.atan2(goal.y - start.y, goal.x - start.x)
    turns = np.linspace(0.0, 2.0 * math.pi, PROBE_DIRECTIONS, endpoint=False)
    for length in PROBE_LENGTHS:
        ends = [Pose2D(start.x + length * math.cos(heading + a),
                       start.y + length * math.sin(heading + a), start.theta) for a in turns]
        for end in sorted(ends, key=lambda p: math.hypot(goal.x - p.x, goal.y - p.y)):
            try:
                plan = single_strike_for(obj, striker, start, end)
            except (InfeasibleStrike, ValueError):
                continue
            if check_strike(obj, striker, plan, model, world).clear:
                return plan
    return None


def _via(obj, striker, start, w, goal, model, world, max_strikes, tol):
    """
    Return (energy, waypoint, strikes) of the route through ``w``, or None.

    To the waypoint in one strike where one reaches it (the cheap case), else by a chain
    (a non-symmetric object may need one to reach a pose); then the plan from it.
    """
    try:
        try:
            leg1 = [single_strike_for(obj, striker, start, w)]
        except InfeasibleStrike:
            leg1 = plan_goal_for(obj, striker, start, w, model, **{**tol, 'max_strikes':
                                                                   max_strikes - 1}).strikes
        if _chain_verdict(obj, striker, leg1, model, world) is not None:
            return None
        left = max_strikes - len(leg1)
        if left < 1:
            return None
        leg2 = plan_goal_for(obj, striker, w, goal, model, **{**tol, 'max_strikes': left})
    except (InfeasibleStrike, ValueError):
        return None
    if _chain_verdict(obj, striker, leg2.strikes, model, world, first_included=False):
        return None
    strikes = leg1 + leg2.strikes
    return sum(p.energy for p in strikes), w, strikes
