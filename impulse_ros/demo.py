"""Offline plan for the default object and goal, printed readably (``python -m impulse_ros.demo``)."""
from __future__ import annotations

import math
import sys

from .mechanics import (ErrorModel, InfeasibleStrike, Pose2D, SlidingObject, Striker, error_bounds,
                        impact, performability, plan_strike, plan_strikes, rest_pose)


def describe_plan(obj, striker, start, goal, model, pos_tol, ang_tol, out=sys.stdout):
    """Print the strikes that take ``obj`` from ``start`` to ``goal``; returns them."""
    print(f'goal ({goal.x:+.3f} m, {goal.y:+.3f} m, {goal.theta:+.3f} rad) from '
          f'({start.x:+.3f}, {start.y:+.3f}, {start.theta:+.3f})', file=out)
    try:
        single = plan_strike(obj, striker, start, goal)
        reason = None
    except InfeasibleStrike as exc:
        single, reason = None, str(exc)
    plans = plan_strikes(obj, striker, start, goal)
    bounds = error_bounds(obj, striker, single, model) if single else None
    verdict = performability(obj, striker, single, model, pos_tol, ang_tol, bounds, reason)
    pose = start
    for i, p in enumerate(plans, 1):
        hit = impact(obj, striker, (pose.x, pose.y), p.strike.contact, p.strike.velocity)
        pose = rest_pose(obj, pose, hit.heading, hit.speed, hit.omega)
        print(f'  strike {i}/{len(plans)}: α={p.rotation:+.4f} rad (branch {p.branch:+d})  '
              f'v0={p.v0:.4f} m/s  ω0={p.omega0:+.3f} rad/s  '
              f'contact=({p.strike.contact[0]:+.4f}, {p.strike.contact[1]:+.4f}) m  '
              f'striker v=({p.strike.velocity[0]:+.3f}, {p.strike.velocity[1]:+.3f}) m/s  '
              f'→ rest ({pose.x:+.4f}, {pose.y:+.4f}, {pose.theta:+.4f}) after {p.duration:.2f} s', file=out)
    if bounds:
        print(f'  error bounds (single strike): ±{bounds.position * 1000:.1f} mm, ±{bounds.angle:.3f} rad', file=out)
    print(f'  performability: one strike {verdict.single}, several strikes {verdict.multi} ({verdict.reason})',
          file=out)
    return plans


def main(argv=None):
    obj = SlidingObject(0.17, 0.038, support='ring', friction=0.25)
    striker = Striker(friction=0.3, restitution=0.5, max_speed=3.0)
    model = ErrorModel(friction_spread=0.05, speed_error=0.02, direction_error=0.01)
    start = Pose2D(0.0, 0.0, 0.0)
    print(f'object: hockey puck, M={obj.mass} kg, R={obj.radius} m, ring support, μ={obj.friction}')
    for goal in (Pose2D(0.6, 0.2, 1.0), Pose2D(0.02, 0.0, math.pi / 2)):
        describe_plan(obj, striker, start, goal, model, 0.005, 0.05)
    return 0


if __name__ == '__main__':
    sys.exit(main())
