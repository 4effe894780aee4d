"""
One interface over both kinds of object: rotationally symmetric and non-symmetric.

A :class:`SlidingObject` slides straight along its initial velocity (§3); a
:class:`PlanarObject` (barbell, polygon: the paper's open problem, §5.1)
curves.  The planner, the sim, the markers and the tools call these
functions and need not know which kind they hold.  World frame REP-103/105;
the strike's ``heading`` is the yaw of the inward contact normal.
"""
from __future__ import annotations

import math

import numpy as np

from .errors import error_bounds, monte_carlo
from .geometry import Pose2D, rotate, slide_path
from .planar.errors import planar_error_bounds, planar_monte_carlo, planar_performability
from .planar.impact import plan_planar_strikes, planar_impact_at
from .planar.object import PlanarObject
from .planning import GoalPlan, plan_goal
from .striker import ImpactResult
from .symmetric.impact import impact
from .symmetric.sliding import Trajectory
from .symmetric.strategy import execute_strikes, StrikePlan

__all__ = ['is_planar', 'plan_goal_for', 'planar_outcome', 'execute_for', 'world_path',
           'strike_outcome', 'progress_trajectory', 'error_bounds_for', 'monte_carlo_for']


def is_planar(obj):
    """Whether ``obj`` is a non-symmetric :class:`PlanarObject`."""
    return isinstance(obj, PlanarObject)


def _body_twist(plan: StrikePlan):
    """(vx, vy, ω) of the plan in the body frame of its start pose."""
    vx, vy = rotate((plan.v0 * math.cos(plan.heading), plan.v0 * math.sin(plan.heading)),
                    -plan.start.theta)
    return vx, vy, plan.omega0


def _as_strike_plan(obj, leg):
    """Express a planar leg as a :class:`StrikePlan` (heading = direction of CoM velocity)."""
    vx, vy = leg.velocity
    duration = obj.slide_full(*leg.twist).duration
    return StrikePlan(leg.start, leg.predicted, leg.predicted.theta - leg.start.theta, 0,
                      math.hypot(vx, vy), leg.omega, math.atan2(vy, vx), leg.strike, leg.energy,
                      duration)


def plan_goal_for(obj, striker, start: Pose2D, goal: Pose2D, model, *, position_tolerance,
                  angle_tolerance, max_strikes) -> GoalPlan:
    """
    Plan like :func:`plan_goal` for either kind of object.

    For a planar object the strikes come from :func:`plan_planar_strikes`, the bounds of
    the first from :func:`planar_error_bounds` (sampled) and the verdict from
    :func:`planar_performability`.
    """
    if not is_planar(obj):
        return plan_goal(obj, striker, start, goal, model, position_tolerance=position_tolerance,
                         angle_tolerance=angle_tolerance, max_strikes=max_strikes)
    plans = [_as_strike_plan(obj, leg)
             for leg in plan_planar_strikes(obj, striker, start, goal, max_strikes,
                                            (position_tolerance, angle_tolerance))]
    single = plans[0] if len(plans) == 1 else None
    # A single strike may be planned to land near the goal (within a fraction of the
    # tolerance) rather than on it: its bounds are then measured from the goal itself.
    bounds = planar_error_bounds(obj, striker, plans[0], model, target=goal if single else None)
    verdict = planar_performability(obj, striker, plans, model, bounds=bounds,
                                    position_tolerance=position_tolerance,
                                    angle_tolerance=angle_tolerance)
    return GoalPlan(plans, single, '' if single else 'no single strike reaches the goal', bounds,
                    verdict)


def planar_outcome(obj: PlanarObject, striker, pose: Pose2D, contact, normal_yaw, velocity):
    """
    Strike the planar object at rest at ``pose``: (ImpactResult, body twist, rest pose).

    ``contact`` [m], ``normal_yaw`` [rad] (inward normal) and ``velocity``
    [m/s] are world-frame, and so is the :class:`ImpactResult`; the twist
    (vx, vy, ω) is in the body frame of ``pose``.  Raises ValueError when the
    contact is off the boundary or the striker does not approach.
    """
    hit, twist, rest, _ = _planar_strike(obj, striker, pose, contact, normal_yaw, velocity)
    return hit, twist, rest


def _planar_strike(obj, striker, pose, contact, normal_yaw, velocity):
    """:func:`planar_outcome` and the slide's duration [s]."""
    vx, vy, omega, impulse, sticking = planar_impact_at(obj, striker, pose, contact,
                                                        normal_yaw, velocity)
    r = obj.slide_full(vx, vy, omega)
    wx, wy = rotate((r.x, r.y), pose.theta)
    hit = ImpactResult(rotate((vx, vy), pose.theta), omega, impulse, sticking)
    return (hit, (vx, vy, omega), Pose2D(pose.x + wx, pose.y + wy, pose.theta + r.theta),
            r.duration)


def strike_outcome(obj, striker, start: Pose2D, strike, rim_tolerance):
    """
    Play a strike on either kind of object at rest at ``start`` (world frame).

    Returns (distance [m] from the start position, rotation [rad], heading [rad] of the
    displacement, duration [s]) — what a tracker sees of a slide, and what the estimator
    predicts.  ``rim_tolerance`` [m] is how far off the boundary the contact may be: a
    non-symmetric object is then struck, as a real striker strikes it, at the boundary
    point nearest the contact, with the normal there.  Raises ValueError when the strike
    misses.
    """
    if not is_planar(obj):
        hit = impact(obj, striker, (start.x, start.y), strike.contact, strike.velocity,
                     rim_tolerance=rim_tolerance)
        rest = obj.slide_full(hit.speed, hit.omega)
        return rest.distance, rest.rotation, hit.heading, rest.duration
    found = obj.boundary_point(start, strike.contact, max(rim_tolerance, 1e-6 * obj.radius))
    if found is None:
        raise ValueError(f'the contact is more than {rim_tolerance:.3g} m off the boundary')
    _, _, rest, duration = _planar_strike(obj, striker, start, *found, strike.velocity)
    dx, dy = rest.x - start.x, rest.y - start.y
    return math.hypot(dx, dy), rest.theta - start.theta, math.atan2(dy, dx), duration


def progress_trajectory(obj, plan: StrikePlan, n=200) -> Trajectory:
    """
    Return the plan's predicted slide as progress along its chord, for either kind of object.

    A :class:`Trajectory` whose ``x`` [m] is the displacement projected on the line from
    start to rest (made non-decreasing: a curved path may back up a hair), ``theta`` [rad]
    the rotation since the strike, ``v`` [m/s] and ``omega`` [rad/s] as sampled.  For a
    symmetric object this is its own straight trajectory.
    """
    if not is_planar(obj):
        return obj.trajectory(plan.v0, plan.omega0, n=n)
    path = obj.trajectory(*_body_twist(plan), n=n)
    x, y = np.asarray(path['x']), np.asarray(path['y'])
    chord = math.hypot(x[-1], y[-1])
    ux, uy = (x[-1] / chord, y[-1] / chord) if chord > 0.0 else (1.0, 0.0)
    along = np.maximum.accumulate(ux * x + uy * y)
    return Trajectory(np.asarray(path['t']), along, np.asarray(path['theta']),
                      np.hypot(path['vx'], path['vy']), np.asarray(path['omega']))


def execute_for(obj, striker, start: Pose2D, plans):
    """Play ``plans`` through the forward models: the rest pose after each strike."""
    if not is_planar(obj):
        return [rest for _, rest in execute_strikes(obj, striker, start, plans)]
    out, pose = [], start
    for p in plans:
        _, _, pose = planar_outcome(obj, striker, pose, p.strike.contact, p.strike.heading,
                                    p.strike.velocity)
        out.append(pose)
    return out


def world_path(obj, plan: StrikePlan, n=60):
    """World (t, x, y, θ) arrays of the plan's predicted slide, from strike to rest."""
    if not is_planar(obj):
        path = obj.trajectory(plan.v0, plan.omega0, n=n)
        x, y, theta = slide_path(plan.start, plan.heading, path.x, path.theta)
        return path.t, x, y, theta
    path = obj.trajectory(*_body_twist(plan), n=n)
    c, s = math.cos(plan.start.theta), math.sin(plan.start.theta)
    x = plan.start.x + c * np.asarray(path['x']) - s * np.asarray(path['y'])
    y = plan.start.y + s * np.asarray(path['x']) + c * np.asarray(path['y'])
    return np.asarray(path['t']), x, y, plan.start.theta + np.asarray(path['theta'])


def error_bounds_for(obj, striker, plan: StrikePlan, model):
    """Error bounds of ``plan`` under ``model``: proved (symmetric) or sampled (planar)."""
    if not is_planar(obj):
        return error_bounds(obj, striker, plan, model)
    return planar_error_bounds(obj, striker, plan, model)


def monte_carlo_for(obj, striker, plan: StrikePlan, model, n, seed=0):
    """Rest poses (n × 3: x [m], y [m], θ [rad]) of ``plan`` with errors drawn from ``model``."""
    if not is_planar(obj):
        return monte_carlo(obj, striker, plan, model, n=n, seed=seed)
    return planar_monte_carlo(obj, striker, plan, model, n=n, seed=seed)
