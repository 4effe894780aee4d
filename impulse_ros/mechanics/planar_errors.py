"""
Error bounds and performability (paper §5.3–5.4) for non-symmetric planar objects.

For a symmetric object the rest pose scales exactly as (1 + s)² μ̂/μ, so the friction and
speed errors collapse into one factor whose extremes are the ends of its interval
(:mod:`.errors`).  A non-symmetric object breaks that: the Coriolis term ω ẑ × v makes the
rest pose depend on the energy itself, not only on the twist's direction, and the path curves
(§5.1).  So the bounds here are *sampled*, not proved: the error box of the model
(:meth:`ErrorModel.box`, ±3σ for a normal model) is visited at every combination of
μ ∈ μ̂ {1 − f, 1, 1 + f}, striker speed factor {1 − s, 1, 1 + s} and direction offsets
δ ∈ [−d, d] (a uniform grid, refined where the contact switches between stick and slip, where
the outcome has a kink), each played through the planar Routh impact and the exact slide.  The
tests check the bounds against Monte Carlo over the same box.

The verdicts follow §5.4 as for a symmetric object: single strike *yes* when the bounds fit
the tolerances and the errors are bounded, *maybe (a)* when they do not, *maybe (b)* when the
striker speed the model may need straddles the striker's limit.  No strike bound is proved
for the re-planning of a non-symmetric object (the proof of :mod:`.policy` rests on the
symmetric scaling), so several strikes are *yes* only for an exact model.
"""
from __future__ import annotations

import math

import numpy as np

from . import validate as check
from .errors import ErrorBounds, ErrorModel, Performability
from .geometry import Pose2D, rotate
from .impact import Striker
from .planar import PlanarObject
from .planar_impact import planar_impact_at
from .strategy import StrikePlan

__all__ = ['planar_error_bounds', 'planar_monte_carlo', 'planar_performability']


def _twist(obj, striker, plan: StrikePlan, speed_factor, delta):
    """Body twist and sticking flag of the plan's strike, turned by δ and scaled; None: miss."""
    strike = plan.strike
    vx, vy = rotate(strike.velocity, delta)
    try:
        tw = planar_impact_at(obj, striker, plan.start, strike.contact, strike.heading,
                              (speed_factor * vx, speed_factor * vy))
    except ValueError:
        return None             # the turned striker no longer approaches the contact
    return tw[:3], tw[4]


def _rest(surface, striker, plan: StrikePlan, speed_factor, delta):
    """
    World rest pose of the plan's strike under one error draw (the start on a miss).

    ``surface``: the object on the drawn surface μ (the impact depends on the striker only).
    """
    hit = _twist(surface, striker, plan, speed_factor, delta)
    if hit is None:
        return plan.start
    x, y, theta = surface.slide(*hit[0])
    start = plan.start
    wx, wy = rotate((x, y), start.theta)
    return Pose2D(start.x + wx, start.y + wy, start.theta + theta)


def _surface(obj, friction_factor):
    """Return the object on a surface of μ̂ × ``friction_factor``."""
    return obj if friction_factor == 1.0 else obj.with_friction(obj.friction * friction_factor)


def _check(obj, striker, plan, model):
    check.instance('obj', obj, PlanarObject)
    check.instance('striker', striker, Striker)
    check.instance('plan', plan, StrikePlan)
    check.instance('model', model, ErrorModel)


def planar_error_bounds(obj, striker, plan: StrikePlan, model: ErrorModel,
                        samples=5, target: Pose2D = None) -> ErrorBounds:
    """
    Bound the rest pose of a planar ``plan`` under ``model`` by sampling (module docstring).

    ``samples`` ≥ 3 is the direction grid (odd counts include δ = 0); a stick/slip switch
    between neighbours is located by bisection and both sides are played.  Distances [m] in
    ``distance_range`` are from the start position; rotations [rad] are θ − θ_start.  A draw
    in which the turned striker misses counts as the object not moving.  Deviations are
    measured from ``target`` (default the plan's predicted rest; the goal itself for a last
    strike that was planned to land near it, not on it).
    """
    _check(obj, striker, plan, model)
    samples = check.count('samples', samples, low=3)
    box = model.box()
    f, s, d = box.friction_spread, box.speed_error, box.direction_error
    frictions = sorted({1.0 - f, 1.0, 1.0 + f})
    speeds = sorted({1.0 - s, 1.0, 1.0 + s})
    deltas = list(np.linspace(-d, d, samples)) if d > 0.0 else [0.0]
    # Stick/slip switches along δ: the impact ignores μ and is homogeneous in the striker
    # speed, so they are the same for every draw.

    def sticks(x):
        hit = _twist(obj, striker, plan, 1.0, x)
        return None if hit is None else hit[1]
    flags = [sticks(x) for x in deltas]
    extra = []
    for i in range(len(deltas) - 1):
        if flags[i] != flags[i + 1]:
            lo, hi = float(deltas[i]), float(deltas[i + 1])
            for _ in range(40):
                mid = 0.5 * (lo + hi)
                if sticks(mid) == flags[i]:
                    lo = mid
                else:
                    hi = mid
            extra += [lo, hi]
    goal, start = plan.goal if target is None else target, plan.start
    pos = ang = 0.0
    dists, rots = [], []
    surfaces = [_surface(obj, ff) for ff in frictions]
    for delta in sorted(deltas + extra):
        for surface in surfaces:
            for sf in speeds:
                pose = _rest(surface, striker, plan, sf, float(delta))
                pos = max(pos, math.hypot(pose.x - goal.x, pose.y - goal.y))
                ang = max(ang, abs(math.remainder(pose.theta - goal.theta, 2.0 * math.pi)))
                dists.append(start.distance_to(pose))
                rots.append(pose.theta - start.theta)
    return ErrorBounds(pos, ang, (min(dists), max(dists)), (min(rots), max(rots)))


def planar_monte_carlo(obj, striker, plan: StrikePlan, model: ErrorModel, n=200, seed=0):
    """Sample rest poses (n × 3: x [m], y [m], θ [rad]) of ``plan`` with errors from ``model``."""
    _check(obj, striker, plan, model)
    n = check.count('n', n, low=1)
    rng = np.random.default_rng(seed)
    out = np.empty((n, 3))
    for i in range(n):
        friction_factor, speed_factor, delta = model.sample(rng)
        pose = _rest(_surface(obj, friction_factor), striker, plan, speed_factor, delta)
        out[i] = (pose.x, pose.y, pose.theta)
    return out


def planar_performability(obj, striker, plans, model: ErrorModel, *, position_tolerance,
                          angle_tolerance, bounds: ErrorBounds = None):
    """
    §5.4 verdicts for the planar ``plans`` (a list of StrikePlan; one strike = single).

    ``bounds`` are those of the first strike (computed when None and it is the only one).
    Tolerances: position [m] > 0, angle [rad] > 0.
    """
    check.instance('model', model, ErrorModel)
    tol_p = check.positive('position_tolerance', position_tolerance, 'm')
    tol_a = check.positive('angle_tolerance', angle_tolerance, 'rad')
    plans = list(plans)
    case = ''
    if len(plans) != 1:
        single, reason = 'no', 'no single strike reaches the goal'
    else:
        plan = plans[0]
        bounds = bounds or planar_error_bounds(obj, striker, plan, model)
        box = model.box()
        # The striker speed the model may need: the slide's energy goes about as μ.
        hi = plan.strike.speed * math.sqrt(1.0 + box.friction_spread) / (1.0 - box.speed_error)
        if hi > striker.max_speed:
            single, case = 'maybe', 'b'
            reason = (f'maybe (b): the model may need a strike speed up to {hi:.3g} m/s, above '
                      f'the striker speed limit {striker.max_speed:g} m/s')
        elif not bounds.within(tol_p, tol_a):
            single, case = 'maybe', 'a'
            reason = (f'maybe (a): sampled error bound ({bounds.position:.3g} m, '
                      f'{bounds.angle:.3g} rad) exceeds tolerance ({tol_p:.3g} m, '
                      f'{tol_a:.3g} rad)')
        elif not model.bounded:
            single, case = 'maybe', 'a'
            reason = ('maybe (a): normal errors are unbounded; the sampled ±3σ error bound is '
                      'within tolerance')
        else:
            single, reason = 'yes', 'sampled error bound within tolerance'
    if model.is_exact:
        return Performability(single, 'yes', len(plans), reason + '; an exact model',
                              single_case=case)
    if single == 'yes':
        return Performability(single, 'yes', 1, reason, single_case=case)
    return Performability(single, 'maybe', 0, reason + '; no strike bound is proved for the '
                          're-planning of a non-symmetric object', single_case=case)
