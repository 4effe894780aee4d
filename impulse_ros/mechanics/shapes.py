"""
Planning and error analysis for any :class:`Body`: where the two kinds part ways.

A :class:`SlidingObject` slides straight along its initial velocity (§3), so its plans and
error bounds are proved (§5.3–5.4); a :class:`PlanarObject` (barbell, polygon: the paper's
open problem, §5.1) curves, so its plans come from strike chains and its bounds are sampled.
The planner, the sim, the markers and the tools call these functions and the :class:`Body`
interface and need not know which kind they hold: this module is the one place that does.
World frame REP-103/105; the strike's ``heading`` is the yaw of the inward contact normal.
"""
from __future__ import annotations

import functools
import math

import numpy as np

from .body import Body, Trajectory
from .errors import error_bounds, monte_carlo
from .geometry import Pose2D, rotate
from .planar.chain import strike_table
from .planar.errors import planar_error_bounds, planar_monte_carlo, planar_performability
from .planar.object import PlanarObject
from .planar.plan import plan_planar_strike, plan_planar_strikes
from .planning import GoalPlan, plan_goal
from .policy import policy_constants
from .symmetric.strategy import plan_strike, StrikePlan

__all__ = ['plan_goal_for', 'prepare_plans', 'execute_for', 'world_path', 'strike_outcome',
           'progress_trajectory', 'error_bounds_for', 'monte_carlo_for', 'body_twist',
           'single_strike_for']


def body_twist(plan: StrikePlan):
    """(vx, vy, ω) of the plan in the body frame of its start pose."""
    vx, vy = rotate((plan.v0 * math.cos(plan.heading), plan.v0 * math.sin(plan.heading)),
                    -plan.start.theta)
    return vx, vy, plan.omega0


def _as_strike_plan(obj, leg):
    """Express a planar leg as a :class:`StrikePlan` (heading = direction of CoM velocity)."""
    vx, vy = leg.velocity
    return StrikePlan(leg.start, leg.predicted, leg.predicted.theta - leg.start.theta, 0,
                      math.hypot(vx, vy), leg.omega, math.atan2(vy, vx), leg.strike, leg.energy,
                      leg.duration)


def plan_goal_for(obj, striker, start: Pose2D, goal: Pose2D, model, *, position_tolerance,
                  angle_tolerance, max_strikes) -> GoalPlan:
    """
    Plan like :func:`plan_goal` for either kind of object.

    For a planar object the strikes come from :func:`plan_planar_strikes`, the bounds of
    the first from :func:`planar_error_bounds` (sampled) and the verdict from
    :func:`planar_performability`; either way the report is deferred (:class:`GoalPlan`).
    """
    if not isinstance(obj, PlanarObject):
        return plan_goal(obj, striker, start, goal, model, position_tolerance=position_tolerance,
                         angle_tolerance=angle_tolerance, max_strikes=max_strikes)
    plans = [_as_strike_plan(obj, leg)
             for leg in plan_planar_strikes(obj, striker, start, goal, max_strikes,
                                            (position_tolerance, angle_tolerance))]
    single = plans[0] if len(plans) == 1 else None
    report = functools.partial(_planar_report, obj, striker, plans, model, goal,
                               position_tolerance, angle_tolerance)
    return GoalPlan(plans, single, '' if single else 'no single strike reaches the goal',
                    report=report)


def _planar_report(obj, striker, plans, model, goal, position_tolerance, angle_tolerance):
    """Return the report of a planar plan: (bounds of the first strike, verdict)."""
    single = plans[0] if len(plans) == 1 else None
    # A single strike may be planned to land near the goal (within a fraction of the
    # tolerance) rather than on it: its bounds are then measured from the goal itself.
    bounds = planar_error_bounds(obj, striker, plans[0], model, target=goal if single else None)
    verdict = planar_performability(obj, striker, plans, model, bounds=bounds,
                                    position_tolerance=position_tolerance,
                                    angle_tolerance=angle_tolerance)
    return bounds, verdict


def single_strike_for(obj, striker, start: Pose2D, goal: Pose2D) -> StrikePlan:
    """
    Return the least-energy single strike from ``start`` to ``goal`` (no error analysis).

    Raises :class:`~.striker.InfeasibleStrike` when none exists.
    """
    if not isinstance(obj, PlanarObject):
        return plan_strike(obj, striker, start, goal)
    return _as_strike_plan(obj, plan_planar_strike(obj, striker, start, goal))


def prepare_plans(obj, striker, model):
    """
    Build now what planning under ``model`` will need, so the next goal need not wait for it.

    For a symmetric object, the §5.4 policy constants under an inexact model (returned; None
    for an exact one); for a planar one, the chain planner's strike table for the striker's
    μ_s (0.2–0.5 s, once per μ_s; None returned).
    """
    if isinstance(obj, PlanarObject):
        strike_table(obj, striker.friction)
        return None
    if model.is_exact:
        return None
    return policy_constants(obj, striker, model)


def error_bounds_for(obj, striker, plan: StrikePlan, model):
    """Error bounds of ``plan`` under ``model``: proved (symmetric) or sampled (planar)."""
    if not isinstance(obj, PlanarObject):
        return error_bounds(obj, striker, plan, model)
    return planar_error_bounds(obj, striker, plan, model)


def monte_carlo_for(obj, striker, plan: StrikePlan, model, n=None, seed=0):
    """
    Rest poses (n × 3: x [m], y [m], θ [rad]) of ``plan`` with errors drawn from ``model``.

    ``n`` None: as many as the kind's analysis affords in about a second (600 closed-form
    symmetric slides, 200 integrated planar ones).
    """
    if not isinstance(obj, PlanarObject):
        return monte_carlo(obj, striker, plan, model, n=n or 600, seed=seed)
    return planar_monte_carlo(obj, striker, plan, model, n=n or 200, seed=seed)


def strike_outcome(obj: Body, striker, start: Pose2D, strike, rim_tolerance):
    """
    Play a strike on a body at rest at ``start`` (world frame).

    Returns (distance [m] from the start position, rotation [rad], heading [rad] of the
    displacement, duration [s]) — what a tracker sees of a slide, and what the estimator
    predicts.  ``rim_tolerance`` [m] is how far off the boundary the contact may be: the
    body is then struck, as a real striker strikes it, at the boundary point nearest the
    contact, with the normal there.  Raises ValueError when the strike misses.
    """
    found = obj.boundary_point(start, strike.contact, max(rim_tolerance, 1e-6 * obj.radius))
    if found is None:
        raise ValueError(f'the contact is more than {rim_tolerance:.3g} m off the boundary')
    out = obj.strike(striker, start, *found, strike.velocity)
    dx, dy = out.rest.x - start.x, out.rest.y - start.y
    return math.hypot(dx, dy), out.rest.theta - start.theta, math.atan2(dy, dx), out.duration


def progress_trajectory(obj: Body, plan: StrikePlan, n=200) -> Trajectory:
    """
    Return the plan's predicted slide as progress along its chord.

    A :class:`Trajectory` whose ``x`` [m] is the displacement projected on the line from
    start to rest (made non-decreasing: a curved path may back up a hair), ``theta`` [rad]
    the rotation since the strike, ``v`` [m/s] and ``omega`` [rad/s] as sampled.
    """
    path = obj.trajectory_twist(*body_twist(plan), n=n)
    chord = math.hypot(path.x[-1], path.y[-1])
    ux, uy = (path.x[-1] / chord, path.y[-1] / chord) if chord > 0.0 else (1.0, 0.0)
    along = np.maximum.accumulate(ux * path.x + uy * path.y)
    return Trajectory(path.t, along, path.theta, path.v, path.omega)


def execute_for(obj: Body, striker, start: Pose2D, plans):
    """Play ``plans`` through the forward models: the rest pose after each strike."""
    out, pose = [], start
    for p in plans:
        pose = obj.strike(striker, pose, p.strike.contact, p.strike.heading,
                          p.strike.velocity).rest
        out.append(pose)
    return out


def world_path(obj: Body, plan: StrikePlan, n=60):
    """World (t, x, y, θ) arrays of the plan's predicted slide, from strike to rest."""
    return obj.world_path(plan.start, body_twist(plan), n=n)
