"""
Error models and the error bounds of a symmetric object's strike (paper §5.3).

Error models: ``'uniform'`` (bounded: the values are half-widths) or
``'normal'`` (unbounded: the values are standard deviations; bounds and the
policy use the ±3σ box, :data:`NORMAL_BOX_SIGMAS`).

Exact scaling makes most of the analysis closed-form: the rest pose scales as
λ0²/μ, and every impulse is linear in the striker speed, so a relative speed
error ``s`` and a surface friction μ ∈ [μ̂(1 − f), μ̂(1 + f)] multiply the
displacement and the rotation by ``k = (1 + s)² μ̂/μ`` exactly.  A striker
direction error ``δ`` changes the split of the impulse (and may switch
sticking to slipping), so it is swept: the pose error is convex in ``k``, so
its maximum is attained at the ends of the k-interval, and along δ the sweep
is refined around its maximum and at the stick/slip switch.  The verdicts built on the
bounds (§5.4) are in :mod:`.verdict`.
"""

from __future__ import annotations

from dataclasses import dataclass
import math

import numpy as np
from scipy import optimize

from . import validate as check
from .geometry import pose_after_slide
from .striker import Striker
from .symmetric.impact import routh_impact
from .symmetric.sliding import SlidingObject
from .symmetric.strategy import StrikePlan

__all__ = [
    'ErrorModel',
    'ErrorBounds',
    'error_bounds',
    'monte_carlo',
    'NORMAL_BOX_SIGMAS',
]

#: Half-width, in standard deviations, of the error box a 'normal' model is bounded by for
#: :func:`error_bounds`, the single-strike verdict and the re-planning policy.
NORMAL_BOX_SIGMAS = 3.0
_DISTRIBUTIONS = ('uniform', 'normal')


@dataclass(frozen=True)
class ErrorModel:
    """
    What is not known exactly: surface friction, striker speed and direction.

    friction_spread : relative error f of the surface μ, in [0, 1).
    speed_error : relative error s of the striker speed, in [0, 1).
    direction_error : error δ of the striker direction [rad], in [0, π/2).
    distribution : ``'uniform'`` — the values are half-widths (μ ∈ μ̂[1 − f, 1 + f], …),
        errors are bounded; ``'normal'`` — the values are standard deviations,
        errors are unbounded (a friction factor ≤ 0.01 is redrawn: μ stays positive).

    Immutable and cheap to build (the planner makes new ones from learned uncertainties).
    """

    friction_spread: float = 0.0
    speed_error: float = 0.0
    direction_error: float = 0.0
    distribution: str = 'uniform'

    def __post_init__(self):
        for name, hi, unit in (
            ('friction_spread', 1.0, ''),
            ('speed_error', 1.0, ''),
            ('direction_error', math.pi / 2, 'rad'),
        ):
            v = check.real(name, getattr(self, name), unit, 0.0, hi, high_open=True)
            object.__setattr__(self, name, v)
        if not isinstance(self.distribution, str) or self.distribution not in _DISTRIBUTIONS:
            raise ValueError(
                f'distribution must be one of {_DISTRIBUTIONS}; got {self.distribution!r}'
            )

    @property
    def bounded(self):
        """Whether every error has a bound (uniform, or exact)."""
        return self.distribution == 'uniform' or self.is_exact

    def box(self, k=None):
        """
        Return the uniform model of half-widths k × (f, s, δ) (default: itself; ±3σ if normal).

        Raises ``ValueError`` when a half-width leaves its range (k too large).
        """
        if k is None:
            if self.distribution == 'uniform':
                return self
            k = NORMAL_BOX_SIGMAS
        k = check.positive('k', k)
        return ErrorModel(
            k * self.friction_spread, k * self.speed_error, k * self.direction_error, 'uniform'
        )

    @property
    def scale_range(self):
        """Range of k = (1 + s)² μ̂/μ over :meth:`box` (the 3σ box for 'normal')."""
        b = self.box()
        s, f = b.speed_error, b.friction_spread
        return (1.0 - s) ** 2 / (1.0 + f), (1.0 + s) ** 2 / (1.0 - f)

    def sample(self, rng):
        """
        One draw of the errors: (friction factor μ/μ̂, speed factor, direction offset [rad]).

        From the model's distribution; ``rng`` is a ``numpy.random.Generator``.
        The sim and :func:`monte_carlo` draw from here, so both mean the same.
        """
        f, s, d = self.friction_spread, self.speed_error, self.direction_error
        if self.distribution == 'uniform':
            return (
                1.0 + rng.uniform(-f, f),
                1.0 + rng.uniform(-s, s),
                rng.uniform(-d, d),
            )
        friction = 1.0 + f * rng.standard_normal()
        while friction <= 0.01:
            friction = 1.0 + f * rng.standard_normal()
        return friction, 1.0 + s * rng.standard_normal(), d * rng.standard_normal()

    @property
    def is_exact(self):
        """Whether there are no errors at all."""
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
    proved: bool = True  #: a proof (symmetric, §5.3) rather than a sampled search (planar)
    #: [m] (min, max) of the rest position's deviation from the prediction along the path
    #: (the direction from start to predicted rest) and across it (90° counter-clockwise):
    #: the region the rest lies in is this box, much smaller than the disc of ``position``
    along: tuple = (0.0, 0.0)
    across: tuple = (0.0, 0.0)

    def region(self, start, predicted):
        """Return the corners (4 × (x, y)) [m] of the rest region in the world frame."""
        h = math.atan2(predicted.y - start.y, predicted.x - start.x)
        c, s = math.cos(h), math.sin(h)
        return [(predicted.x + a * c - b * s, predicted.y + a * s + b * c)
                for a, b in ((self.along[0], self.across[0]), (self.along[1], self.across[0]),
                             (self.along[1], self.across[1]), (self.along[0], self.across[1]))]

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
    # geometry.rotate written out: its checks cost much of the analysis, on values checked
    c, s = math.cos(delta), math.sin(delta)
    x, y = plan.strike.velocity
    vx, vy = c * x - s * y, s * x + c * y
    try:
        return routh_impact(obj, striker, (plan.start.x, plan.start.y), plan.strike.contact,
                            (scale * vx, scale * vy), 1e-6 * obj.radius + 1e-9)
    except ValueError:
        return None


def _pose_errors(outcome, plan, delta, ks):
    """Return the errors at one offset δ over the k range: pos, ang, dists, rots, along, across."""
    dx, dy, th, _ = outcome(delta)
    c, s = math.cos(plan.heading), math.sin(plan.heading)
    gx, gy = plan.distance * c, plan.distance * s
    pos = max(math.hypot(k * dx - gx, k * dy - gy) for k in ks)
    ang = max(abs(k * th - plan.rotation) for k in ks)
    along = [(k * dx - gx) * c + (k * dy - gy) * s for k in ks]
    across = [(k * dy - gy) * c - (k * dx - gx) * s for k in ks]
    return pos, ang, [k * math.hypot(dx, dy) for k in ks], [k * th for k in ks], along, across


def _check_common(obj, striker, plan, model):
    check.instance('obj', obj, SlidingObject)
    check.instance('striker', striker, Striker)
    check.instance('plan', plan, StrikePlan)
    check.instance('model', model, ErrorModel)


def error_bounds(obj, striker, plan: StrikePlan, model: ErrorModel, samples=81) -> ErrorBounds:
    """
    Bounds on the rest pose of ``plan`` under ``model`` (see module docstring).

    ``samples`` ≥ 3 is the direction-error grid (both ends and the centre are
    always on it).  For a 'normal' model the bounds are those of its ±3σ box.
    """
    _check_common(obj, striker, plan, model)
    samples = check.count('samples', samples, low=3)
    box = model.box()
    ks = box.scale_range
    dmax = box.direction_error
    deltas = (
        np.unique(np.concatenate([np.linspace(-dmax, dmax, samples), [0.0]]))
        if dmax > 0
        else np.zeros(1)
    )
    played = {}

    def outcome(delta):              # each offset is struck once, however often it is asked
        if delta not in played:
            played[delta] = _outcome(obj, striker, plan, delta)
        return played[delta]
    sticks = [outcome(float(x))[3] for x in deltas]
    extra = []
    for i in range(len(deltas) - 1):  # the stick/slip switch is a kink: locate it
        if sticks[i] != sticks[i + 1]:
            lo, hi = float(deltas[i]), float(deltas[i + 1])
            for _ in range(50):
                mid = 0.5 * (lo + hi)
                if outcome(mid)[3] == sticks[i]:
                    lo = mid
                else:
                    hi = mid
            extra += [lo, hi]
    grid = np.sort(np.concatenate([deltas, extra]))
    rows = [_pose_errors(outcome, plan, float(x), ks) for x in grid]
    if dmax > 0:
        rows += _refine_extremes(outcome, plan, ks, grid, rows)
    dists = [v for r in rows for v in r[2]]
    rots = [v for r in rows for v in r[3]]
    return ErrorBounds(
        max(r[0] for r in rows),
        max(r[1] for r in rows),
        (min(dists), max(dists)),
        (min(rots), max(rots)),
        along=_padded_range(rows, 4, len(grid)),
        across=_padded_range(rows, 5, len(grid)),
    )


def _padded_range(rows, index, n_grid):
    """
    Return the (min, max) of a projection over the sweep, widened by half its largest step.

    Along the direction grid the rest point moves smoothly (it is linear in k), so an
    extreme between two grid points exceeds them by at most about half the step between
    them: a pad of half the largest step holds it (the Monte Carlo tests say so) without the
    local searches the radius and the angle need to be tight.
    """
    values = np.array([r[index] for r in rows])           # (grid and refined) × k ends
    steps = np.abs(np.diff(values[:n_grid], axis=0))
    pad = 0.5 * float(np.max(steps)) if len(steps) else 0.0
    return float(np.min(values)) - pad, float(np.max(values)) + pad


def _refine_extremes(outcome, plan, ks, grid, rows):
    """Polish the largest position and angle errors between their grid neighbours (Brent)."""
    measures = [lambda r: r[0], lambda r: r[1]]
    refined = []
    for measure in measures:
        i = int(np.argmax([measure(r) for r in rows]))
        lo, hi = float(grid[max(i - 1, 0)]), float(grid[min(i + 1, len(grid) - 1)])
        if hi > lo:
            res = optimize.minimize_scalar(
                lambda x: -measure(_pose_errors(outcome, plan, x, ks)),
                bounds=(lo, hi), method='bounded', options={'xatol': 1e-12})
            refined.append(_pose_errors(outcome, plan, float(res.x), ks))
    return refined


def monte_carlo(obj, striker, plan: StrikePlan, model: ErrorModel, n=1000, seed=0):
    """
    Sample rest poses (n × 3 array of x [m], y [m], θ [rad]) with errors drawn from ``model``.

    ``n`` ≥ 1 draws by :meth:`ErrorModel.sample` from ``numpy.random.default_rng(seed)``
    (``seed`` a non-negative integer or None).
    """
    _check_common(obj, striker, plan, model)
    n = check.count('n', n, low=1)
    if seed is not None:
        seed = check.count('seed', seed, low=0)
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
