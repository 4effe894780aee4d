"""
Error analysis and performability (paper §5.3–5.4).

Exact scaling makes most of the analysis closed-form: the rest pose scales as
λ0²/μ, and every impulse is linear in the striker speed, so a relative speed
error ``s`` and a surface friction μ ∈ [μ̂(1 − f), μ̂(1 + f)] multiply the
displacement and the rotation by ``k = (1 + s)² μ̂/μ`` exactly.  A striker
direction error ``δ`` changes the split of the impulse (and may switch
sticking to slipping), so it is swept: the pose error is convex in ``k``, so
its maximum is attained at the ends of the k-interval, and along δ the sweep
is refined around its maximum and at the stick/slip switch.
"""

from __future__ import annotations

from dataclasses import dataclass
import math

import numpy as np
from scipy import optimize

from .geometry import pose_after_slide, rotate
from .impact import impact
from .strategy import StrikePlan

__all__ = ['ErrorModel', 'ErrorBounds', 'error_bounds', 'monte_carlo', 'performability']


@dataclass(frozen=True)
class ErrorModel:
    """
    Bounds on what is not known exactly.

    friction_spread : relative half-width f of the surface μ (μ ∈ μ̂[1 − f, 1 + f]), in [0, 1).
    speed_error : relative half-width s of the striker speed, in [0, 1).
    direction_error : half-width δ of the striker direction [rad], in [0, π/2).
    """

    friction_spread: float = 0.0
    speed_error: float = 0.0
    direction_error: float = 0.0

    def __post_init__(self):
        for name, hi in (
            ('friction_spread', 1.0),
            ('speed_error', 1.0),
            ('direction_error', math.pi / 2),
        ):
            v = getattr(self, name)
            if not (math.isfinite(v) and 0.0 <= v < hi):
                raise ValueError(f'{name} must be in [0, {hi:g}); got {v!r}')

    @property
    def scale_range(self):
        """Range of k = (1 + s)² μ̂/μ."""
        s, f = self.speed_error, self.friction_spread
        return (1.0 - s) ** 2 / (1.0 + f), (1.0 + s) ** 2 / (1.0 - f)

    def sample(self, rng):
        """
        One draw of the errors: (friction factor μ/μ̂, speed factor, direction offset [rad]).

        Uniform over the model's bounds; ``rng`` is a ``numpy.random.Generator``.
        The sim and :func:`monte_carlo` draw from here, so both mean the same.
        """
        return (
            1.0 + rng.uniform(-self.friction_spread, self.friction_spread),
            1.0 + rng.uniform(-self.speed_error, self.speed_error),
            rng.uniform(-self.direction_error, self.direction_error),
        )

    @property
    def is_exact(self):
        return (
            self.friction_spread == 0.0 and self.speed_error == 0.0 and self.direction_error == 0.0
        )


@dataclass(frozen=True)
class ErrorBounds:
    """Worst-case deviation of the rest pose from the plan's prediction."""

    position: float  #: [m] largest distance from the predicted rest position
    angle: float  #: [rad] largest |θ − θ_predicted|
    distance_range: tuple  #: [m] range of x_f
    rotation_range: tuple  #: [rad] range of θ_f

    def within(self, position_tolerance, angle_tolerance):
        return self.position <= position_tolerance and self.angle <= angle_tolerance


def _outcome(obj, striker, plan: StrikePlan, delta):
    """Displacement vector and rotation of one strike with its velocity turned by δ (k = 1)."""
    hit = _perturbed_impact(obj, striker, plan, delta, 1.0)
    if hit is None:
        return 0.0, 0.0, 0.0, None
    d, th = obj.slide(hit.speed, hit.omega)
    h = hit.heading
    return d * math.cos(h), d * math.sin(h), th, hit.sticking


def _perturbed_impact(obj, striker, plan, delta, scale):
    """Impact of the plan's strike turned by δ and scaled; None for a miss (no approach)."""
    vx, vy = rotate(plan.strike.velocity, delta)
    try:
        return impact(
            obj,
            striker,
            (plan.start.x, plan.start.y),
            plan.strike.contact,
            (scale * vx, scale * vy),
            rim_tolerance=1e-6 * obj.radius + 1e-9,
        )
    except ValueError:
        return None


def _pose_errors(obj, striker, plan, delta, ks):
    dx, dy, th, _ = _outcome(obj, striker, plan, delta)
    gx, gy = plan.distance * math.cos(plan.heading), plan.distance * math.sin(plan.heading)
    pos = max(math.hypot(k * dx - gx, k * dy - gy) for k in ks)
    ang = max(abs(k * th - plan.rotation) for k in ks)
    return pos, ang, [k * math.hypot(dx, dy) for k in ks], [k * th for k in ks]


def error_bounds(obj, striker, plan: StrikePlan, model: ErrorModel, samples=81) -> ErrorBounds:
    """Bounds on the rest pose of ``plan`` under ``model`` (see module docstring)."""
    ks = model.scale_range
    dmax = model.direction_error
    deltas = np.linspace(-dmax, dmax, samples) if dmax > 0 else np.zeros(1)
    sticks = [_outcome(obj, striker, plan, float(x))[3] for x in deltas]
    extra = []
    for i in range(len(deltas) - 1):  # the stick/slip switch is a kink: locate it
        if sticks[i] != sticks[i + 1]:
            lo, hi = float(deltas[i]), float(deltas[i + 1])
            for _ in range(50):
                mid = 0.5 * (lo + hi)
                if _outcome(obj, striker, plan, mid)[3] == sticks[i]:
                    lo = mid
                else:
                    hi = mid
            extra += [lo, hi]
    grid = np.sort(np.concatenate([deltas, extra]))
    rows = [_pose_errors(obj, striker, plan, float(x), ks) for x in grid]
    pos = np.array([r[0] for r in rows])
    ang = np.array([r[1] for r in rows])
    refined = []
    if dmax > 0:
        for arr, idx in ((pos, 0), (ang, 1)):
            i = int(np.argmax(arr))
            lo, hi = float(grid[max(i - 1, 0)]), float(grid[min(i + 1, len(grid) - 1)])
            if hi > lo:
                res = optimize.minimize_scalar(
                    lambda x: -_pose_errors(obj, striker, plan, x, ks)[idx],
                    bounds=(lo, hi),
                    method='bounded',
                    options={'xatol': 1e-12},
                )
                refined.append(_pose_errors(obj, striker, plan, float(res.x), ks))
    rows += refined
    dists = [v for r in rows for v in r[2]]
    rots = [v for r in rows for v in r[3]]
    return ErrorBounds(
        max(r[0] for r in rows),
        max(r[1] for r in rows),
        (min(dists), max(dists)),
        (min(rots), max(rots)),
    )


def monte_carlo(obj, striker, plan: StrikePlan, model: ErrorModel, n=1000, seed=0):
    """Sample rest poses (n × 3 array of x, y, θ) with errors drawn from ``model``."""
    rng = np.random.default_rng(seed)
    out = np.empty((n, 3))
    for i in range(n):
        friction_factor, scale, delta = model.sample(rng)
        hit = _perturbed_impact(obj, striker, plan, delta, scale)
        if hit is None:  # the striker misses: the object stays where it was
            out[i] = (plan.start.x, plan.start.y, plan.start.theta)
            continue
        surface = obj.with_friction(obj.friction * friction_factor)
        rest = pose_after_slide(plan.start, hit.heading, *surface.slide(hit.speed, hit.omega))
        out[i] = (rest.x, rest.y, rest.theta)
    return out


@dataclass(frozen=True)
class Performability:
    """The paper's answers for one strike and for a sequence of strikes."""

    single: str  #: 'no' | 'maybe' | 'yes'
    multi: str  #: 'maybe' | 'yes' (bounded number of strikes)
    strikes_bound: int  #: strikes that suffice in the worst case (0 when unbounded)
    reason: str


def _rim_error(obj, bounds):
    """Worst displacement of any rim point [m]: position bound plus angle bound times R."""
    return max(bounds.position, bounds.angle * obj.radius)


def _contraction(obj, plans, bounds):
    """Largest error-to-size ratio r over ``plans``, and the rim error the last one leaves."""
    r, last = 0.0, 0.0
    for p, b in zip(plans, bounds):
        last = _rim_error(obj, b)
        r = max(r, last / max(p.distance, abs(p.rotation) * obj.radius, 1e-300))
    return r, last


def performability(
    obj,
    striker,
    plan,
    model: ErrorModel,
    *,
    position_tolerance,
    angle_tolerance,
    bounds: ErrorBounds = None,
    infeasible_reason=None,
    sequence=None,
    sequence_bounds=None,
):
    """
    §5.4 verdicts for a goal.

    ``plan`` is its single strike (``None`` if there is none) with its
    ``bounds``; ``sequence`` the multi-strike plan when one strike does not
    suffice, with ``sequence_bounds`` (one :class:`ErrorBounds` per strike;
    computed here when not given).

    Single strike: *no* (unreachable by one strike), *maybe* (error bound above
    the tolerance, or μ's bounds straddle the speed limit), *yes*.  Several
    strikes: a strike's worst-case error is at most ``r`` times its size, so
    re-planning from where the object stops shrinks the remaining error
    geometrically when ``r < 1``: *yes* with a bounded number of strikes
    (``len(sequence)`` error-free, plus ``⌈log(tol/e)/log r⌉`` corrections);
    *maybe* otherwise.
    """
    tol = min(position_tolerance, angle_tolerance * obj.radius)
    if plan is None:
        single, reason = 'no', infeasible_reason or 'no single strike reaches the goal'
        plans = list(sequence or [])
        base = len(plans)
    else:
        bounds = bounds or error_bounds(obj, striker, plan, model)
        # μ above the plan needs a faster strike for the same pose: it may pass the speed limit.
        mu_hi_speed = (
            plan.strike.speed * math.sqrt(1.0 + model.friction_spread) / (1.0 - model.speed_error)
        )
        if bounds.within(position_tolerance, angle_tolerance):
            return Performability('yes', 'yes', 1, 'error bound within tolerance')
        if mu_hi_speed > striker.max_speed:
            single, reason = 'maybe', 'needed strike speed straddles the striker speed limit'
        else:
            single, reason = (
                'maybe',
                (
                    f'error bound ({bounds.position:.3g} m, {bounds.angle:.3g} rad) exceeds '
                    f'tolerance ({position_tolerance:.3g} m, {angle_tolerance:.3g} rad)'
                ),
            )
        plans, base, sequence_bounds = [plan], 1, [bounds]
    if not plans:
        return Performability(single, 'maybe', 0, reason + '; no multi-strike plan either')
    if sequence_bounds is None:
        sequence_bounds = [error_bounds(obj, striker, p, model) for p in plans]
    r, left = _contraction(obj, plans, sequence_bounds)
    if left <= tol:
        return Performability(single, 'yes', base, reason)
    if r < 1.0 and tol > 0.0:
        return Performability(
            single, 'yes', base + math.ceil(math.log(tol / left) / math.log(r)), reason
        )
    return Performability(single, 'maybe', 0, reason + '; errors do not contract')
