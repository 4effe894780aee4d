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
the outcome has a kink), each played through the planar Routh impact and the exact slide;
μ and the speed enter only through k = s²/f, so the box is the plane (k, δ), and every
extreme is then refined by local search and widened by a small margin, and the angle bound is
π wherever the rotation's range over the box holds the antipode of the goal's
(:func:`planar_error_bounds`).  The tests check the bounds against Monte Carlo over the
same box.

The verdicts follow §5.4 as for a symmetric object: single strike *yes* when the bounds fit
the tolerances and the errors are bounded, *maybe (a)* when they do not, *maybe (b)* when the
striker speed the model may need straddles the striker's limit.  No strike bound is proved
for the re-planning of a non-symmetric object (the proof of :mod:`.policy` rests on the
symmetric scaling), so several strikes are *yes* only for an exact model.
"""
from __future__ import annotations

import math

import numpy as np
from scipy.optimize import minimize_scalar

from .impact import planar_impact_at
from .object import PlanarObject
from .. import validate as check
from ..errors import ErrorBounds, ErrorModel
from ..geometry import Pose2D, rotate, wrap
from ..striker import Striker
from ..symmetric.strategy import StrikePlan
from ..verdict import Performability, single_strike_verdict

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
    return surface.rest_pose(plan.start, hit[0])


def _surface(obj, friction_factor):
    """Return the object on a surface of μ̂ × ``friction_factor``."""
    return obj if friction_factor == 1.0 else obj.with_friction(obj.friction * friction_factor)


def _check(obj, striker, plan, model):
    check.instance('obj', obj, PlanarObject)
    check.instance('striker', striker, Striker)
    check.instance('plan', plan, StrikePlan)
    check.instance('model', model, ErrorModel)


def _switches(out, deltas):
    """Direction offsets either side of each stick/slip switch of the impact along δ."""
    def sticks(x):
        hit = out.twist(x)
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
    return extra


class _Outcomes:
    """
    Rest poses over the error box in the plane (k, δ), k = (speed factor)² / (μ/μ̂).

    The impact ignores μ and is homogeneous of degree one in the striker speed, and a rest
    pose depends on the twist and μ g only through v²/(μ g) and ω/v (the scaling of
    :meth:`StrikeTable.speed_factor`), so a draw (μ/μ̂ = f, speed factor s, δ) rests where the
    twist √(s²/f) × twist(δ) does on μ̂: the box is two-dimensional.  Memoised per point.
    """

    def __init__(self, obj, striker, plan):
        self.obj, self.striker, self.plan = obj, striker, plan
        self.twists, self.poses = {}, {}

    def twist(self, delta):
        """Return the impact of the strike turned by δ at the plan's speed (:func:`_twist`)."""
        if delta not in self.twists:
            self.twists[delta] = _twist(self.obj, self.striker, self.plan, 1.0, delta)
        return self.twists[delta]

    def pose(self, k, delta):
        """World rest pose at (k, δ), the start on a miss."""
        key = (k, delta)
        if key not in self.poses:
            hit = self.twist(delta)
            start = self.plan.start
            if hit is None:
                self.poses[key] = start
            else:
                root = math.sqrt(k)
                self.poses[key] = self.obj.rest_pose(start, [root * v for v in hit[0]])
        return self.poses[key]

    def hit(self, delta):
        """Whether the strike turned by δ meets the object."""
        return self.twist(delta) is not None


def _refine(value, grid_d, best):
    """
    Largest ``value(k, δ)`` found by a local search along δ from the grid point ``best``.

    A bounded Brent search within the two direction cells next to the best δ, at its k:
    an extremum between direction samples (a kink of the impact, a barbell struck at its
    end) is found, not only the grid's largest sample.  Along k (a ±(2s + f) band of the
    energy) the outcome is smooth and nearly linear, its extremes at the corners of the
    band; the curvature that is left is in ``MARGIN``.
    """
    k, d = best
    top = value(k, d)
    i = int(np.searchsorted(grid_d, d))
    lo, hi = grid_d[max(i - 1, 0)], grid_d[min(i + 1, len(grid_d) - 1)]
    if hi <= lo:
        return top
    res = minimize_scalar(lambda x: -value(k, x), bounds=(lo, hi), method='bounded',
                          options={'xatol': 1e-2 * (hi - lo)})
    return max(top, -res.fun)


#: Margin on the refined extremes, relative to the bound (position) or to the spread (ranges):
#: the local search's tolerance (second order at a smooth extremum: ~1e-4 of the variation
#: across a cell), the curvature along k inside the narrow energy band, and the integrator's
#: (~1e-11), with room to spare.  An exact model keeps zero bounds.
MARGIN = 1e-3


def planar_error_bounds(obj, striker, plan: StrikePlan, model: ErrorModel,
                        samples=5, target: Pose2D = None) -> ErrorBounds:
    """
    Bound the rest pose of a planar ``plan`` under ``model`` by sampling (module docstring).

    ``samples`` ≥ 3 is the direction grid (odd counts include δ = 0); a stick/slip switch
    between neighbours is located by bisection and both sides are played.  The error box is
    visited in (k, δ) (:class:`_Outcomes`) at the k of every corner of (μ, speed) and at the
    directions; then every extreme — largest position error, least and largest distance and
    rotation — is refined by local search around the best grid point (:func:`_refine`: an
    extremum inside a grid cell, e.g. a barbell struck at its end, is found, not only the
    corners) and widened by ``MARGIN``.  Conservative but tight: no derivative bound is
    assumed; the refined extremes are local ones, found where the grid points to them.

    The angle bound: the rotation θ − θ_start is continuous over the box, so it takes every
    value between its extremes; when that interval holds the antipode of the goal's
    rotation (θ_goal − θ_start + π + 2πj: e.g. a rotation that varies by ≥ π over the box)
    the wrapped angle error reaches π inside the box and the bound is π.

    Distances [m] in ``distance_range`` are from the start position; rotations [rad] are
    θ − θ_start.  A draw in which the turned striker misses counts as the object not moving.
    Deviations are measured from ``target`` (default the plan's predicted rest; the goal
    itself for a last strike that was planned to land near it, not on it).
    """
    _check(obj, striker, plan, model)
    samples = check.count('samples', samples, low=3)
    box = model.box()
    f, s, d = box.friction_spread, box.speed_error, box.direction_error
    # The ends and the middle of the energy band k = s²/f: the outcome is smooth in k.
    ks = sorted({(1.0 - s) ** 2 / (1.0 + f), 1.0, (1.0 + s) ** 2 / (1.0 - f)})
    deltas = [float(x) for x in np.linspace(-d, d, samples)] if d > 0.0 else [0.0]
    out = _Outcomes(obj, striker, plan)
    # δ = 0 always: the plan's own strike, which hits.
    deltas = sorted(set(deltas + [0.0] + _switches(out, deltas)))
    goal, start = plan.goal if target is None else target, plan.start
    grid_k = np.array(ks)
    hits = [x for x in deltas if out.hit(x)]
    miss = len(hits) < len(deltas)

    def err(k, x):
        p = out.pose(k, x)
        return math.hypot(p.x - goal.x, p.y - goal.y)

    def dist(k, x):
        return start.distance_to(out.pose(k, x))

    def rot(k, x):
        return out.pose(k, x).theta - start.theta
    pos = (1.0 + MARGIN) * max(_extreme(err, grid_k, hits),
                               math.hypot(start.x - goal.x, start.y - goal.y) if miss else 0.0)
    d_hi = _extreme(dist, grid_k, hits)
    d_lo = -_extreme(lambda k, x: -dist(k, x), grid_k, hits)
    pad = MARGIN * (d_hi - d_lo)
    d_lo, d_hi = d_lo - pad, d_hi + pad
    r_hi = _extreme(rot, grid_k, hits)
    r_lo = -_extreme(lambda k, x: -rot(k, x), grid_k, hits)
    pad = MARGIN * (r_hi - r_lo)
    r_lo, r_hi = r_lo - pad, r_hi + pad
    g_rel = goal.theta - start.theta
    # The antipodes g_rel + π + 2πj: is one inside [r_lo, r_hi]?
    j = math.ceil((r_lo - g_rel - math.pi) / (2.0 * math.pi))
    if g_rel + math.pi + 2.0 * math.pi * j <= r_hi:
        ang = math.pi
    else:
        ang = max(abs(wrap(r - g_rel)) for r in (r_lo, r_hi))
    if miss:
        d_lo = 0.0
        r_lo, r_hi = min(r_lo, 0.0), max(r_hi, 0.0)
        ang = max(ang, abs(wrap(start.theta - goal.theta)))
    fine = sorted(set(hits) | {float(x) for x in np.linspace(-d, d, 2 * samples + 1)
                               if out.hit(float(x))}) if d > 0.0 else hits
    along, across = _region(out, start, goal, grid_k, fine, miss)
    return ErrorBounds(pos, ang, (max(d_lo, 0.0), d_hi), (r_lo, r_hi), proved=False,
                       along=along, across=across)


def _region(out, start, goal, grid_k, hits, miss):
    """
    Return the (along, across) ranges [m] of the rest's deviation from ``goal``, widened.

    On a finer grid than the other extremes, in k as well as δ (``hits``): a curved path
    swings across its chord as the energy changes, so a projection's extreme can sit inside
    the energy band and between the coarse directions.
    """
    h = math.atan2(goal.y - start.y, goal.x - start.x)
    c, s = math.cos(h), math.sin(h)
    ranges = []
    ks = np.linspace(grid_k[0], grid_k[-1], 7)
    for proj in (lambda p: (p.x - goal.x) * c + (p.y - goal.y) * s,
                 lambda p: (p.y - goal.y) * c - (p.x - goal.x) * s):
        hi = _extreme2d(lambda k, x: proj(out.pose(k, x)), ks, hits)
        lo = -_extreme2d(lambda k, x: -proj(out.pose(k, x)), ks, hits)
        if miss:
            lo, hi = min(lo, proj(start)), max(hi, proj(start))
        pad = MARGIN * (hi - lo)
        ranges.append((lo - pad, hi + pad))
    return tuple(ranges)


def _extreme2d(value, ks, hits):
    """Largest ``value`` over the box: the (k, δ) grid, then Brent along δ and along k."""
    top, k, d = max(((value(k, x), k, x) for k in ks for x in hits))
    best = _refine(value, np.array(hits), (k, d))
    j = int(np.searchsorted(ks, k))
    lo, hi = ks[max(j - 1, 0)], ks[min(j + 1, len(ks) - 1)]
    if hi > lo:
        res = minimize_scalar(lambda y: -value(y, d), bounds=(lo, hi), method='bounded',
                              options={'xatol': 1e-2 * (hi - lo)})
        best = max(best, -res.fun)
    return max(best, top)


def _extreme(value, grid_k, hits):
    """Largest ``value`` over the hitting part of the box: grid, then local refinement."""
    best = max(((value(k, x), k, x) for k in grid_k for x in hits))
    return _refine(value, np.array(hits), best[1:])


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
    if len(plans) != 1:
        single, case, reason = 'no', '', 'no single strike reaches the goal'
    else:
        bounds = bounds or planar_error_bounds(obj, striker, plans[0], model)
        single, case, reason = single_strike_verdict(plans[0].strike.speed, bounds, model,
                                                     striker, tol_p, tol_a)
    if model.is_exact:
        return Performability(single, 'yes', len(plans), reason + '; an exact model',
                              single_case=case)
    if single == 'yes':
        return Performability(single, 'yes', 1, reason, single_case=case)
    return Performability(single, 'maybe', 0, reason + '; no strike bound is proved for the '
                          're-planning of a non-symmetric object', single_case=case)
