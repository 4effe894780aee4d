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
(vectorised) holds the regime edges in closed form (the stick/slip switch, the
miss) and is refined around an inner maximum.  The verdicts built on the
bounds (§5.4) are in :mod:`.verdict`.
"""

from __future__ import annotations

from dataclasses import dataclass
import math

import numpy as np

from . import validate as check
from .geometry import pose_after_slide
from .striker import Striker
from .symmetric.impact import rim_frame, routh_impact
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


def _outcomes(obj, striker, plan: StrikePlan, deltas):
    """
    Play the plan's strike turned by each δ of ``deltas`` [rad] (k = 1): arrays dx, dy, θ.

    (dx, dy) [m] is the displacement, θ [rad] the rotation; a miss (the striker does not
    approach) moves nothing.  Routh's impact (:func:`~.symmetric.impact.routh_impact`),
    sticking or slipping, and the slide, vectorised.
    """
    deltas = np.asarray(deltas, dtype=float)
    n, t, c_stick = _impact_frame(obj, striker, plan)
    if n is None:                      # the contact is off the rim: every strike misses
        zero = np.zeros_like(deltas)
        return zero, zero, zero
    x, y = plan.strike.velocity
    c, s = np.cos(deltas), np.sin(deltas)
    vx, vy = c * x - s * y, s * x + c * y
    un = vx * n[0] + vy * n[1]
    ut = vx * t[0] + vy * t[1]
    hits = un > 0.0
    m, inertia, r = obj.mass, obj.inertia, obj.radius
    pn = np.where(hits, m * (1.0 + striker.restitution) * un, 0.0)
    pt_stick = ut / (1.0 / m + r * r / inertia)
    sticks = np.abs(ut) <= c_stick * un
    pt = np.where(sticks, pt_stick, np.copysign(striker.friction * pn, ut))
    pt = np.where(hits, pt, 0.0)
    px, py = pn * n[0] + pt * t[0], pn * n[1] + pt * t[1]
    omega = -r * pt / inertia
    speed = np.hypot(px, py) / m
    d, th = obj.slide_array_unchecked(speed, omega)
    heading = np.arctan2(py, px)
    return d * np.cos(heading), d * np.sin(heading), th


def _impact_frame(obj, striker, plan):
    """
    Return the contact's (normal, tangent) and the stick limit c of |V·t| ≤ c V·n.

    The impact sticks while |P_t| = |V·t| / (1/M + R²/I) ≤ μ_s P_n = μ_s M (1 + e) V·n.
    None for the frame when the contact lies off the rim.
    """
    r = obj.radius
    try:
        n, t = rim_frame((plan.start.x, plan.start.y), plan.strike.contact, r,
                         1e-6 * r + 1e-9)
    except ValueError:
        return None, None, 0.0
    m, inertia = obj.mass, obj.inertia
    return n, t, striker.friction * m * (1.0 + striker.restitution) * (1.0 / m + r * r / inertia)


def _regime_edges(obj, striker, plan, dmax):
    """
    Return the offsets δ ∈ [−dmax, dmax] [rad] where the impact changes regime.

    Closed-form: with ψ the angle from the contact normal to the striker velocity, the
    striker stops approaching at ψ + δ = ±π/2 and the impact starts to slip at
    |tan(ψ + δ)| = c (:func:`_impact_frame`).  Both are kinks of a continuous outcome,
    so the sweep holds them.
    """
    n, _, c_stick = _impact_frame(obj, striker, plan)
    if n is None:
        return np.zeros(0)
    x, y = plan.strike.velocity
    psi = math.atan2(y, x) - math.atan2(n[1], n[0])
    edges = np.array([math.atan(c_stick), -math.atan(c_stick), 0.5 * math.pi, -0.5 * math.pi])
    offsets = edges - psi
    offsets -= 2.0 * math.pi * np.round(offsets / (2.0 * math.pi))     # into (−π, π]
    return offsets[np.abs(offsets) <= dmax]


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


def _pose_errors(played, plan, ks):
    """
    Return the errors over the k range at each offset of ``played`` (:func:`_outcomes`).

    Rows: position and angle error, the distances and rotations at each k, and the
    deviations along and across the planned path at each k ((n,) and (n, len(ks)) arrays).
    """
    dx, dy, th = played
    k = np.asarray(ks, dtype=float)[None, :]
    c, s = math.cos(plan.heading), math.sin(plan.heading)
    gx, gy = plan.distance * c, plan.distance * s
    ex, ey = k * dx[:, None] - gx, k * dy[:, None] - gy
    pos = np.hypot(ex, ey).max(axis=1)
    ang = np.abs(k * th[:, None] - plan.rotation).max(axis=1)
    along = ex * c + ey * s
    across = ey * c - ex * s
    return pos, ang, k * np.hypot(dx, dy)[:, None], k * th[:, None], along, across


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
    grid = np.unique(np.concatenate([deltas, _regime_edges(obj, striker, plan, dmax)]))
    rows = _pose_errors(_outcomes(obj, striker, plan, grid), plan, ks)
    if dmax > 0:
        rows = _with_extremes(obj, striker, plan, ks, grid, rows)
    return ErrorBounds(
        float(rows[0].max()),
        float(rows[1].max()),
        (float(rows[2].min()), float(rows[2].max())),
        (float(rows[3].min()), float(rows[3].max())),
        along=_padded_range(rows[4], len(grid)),
        across=_padded_range(rows[5], len(grid)),
    )


def _padded_range(values, n_grid):
    """
    Return the (min, max) of a projection over the sweep, widened by half its largest step.

    Along the direction grid the rest point moves smoothly (it is linear in k), so an
    extreme between two grid points exceeds them by at most about half the step between
    them: a pad of half the largest step holds it (the Monte Carlo tests say so) without the
    local searches the radius and the angle need to be tight.  ``values`` holds the grid's
    rows first, then the refined ones.
    """
    steps = np.abs(np.diff(values[:n_grid], axis=0))
    pad = 0.5 * float(np.max(steps)) if len(steps) else 0.0
    return float(np.min(values)) - pad, float(np.max(values)) + pad


#: Points of each zoom of :func:`_with_extremes`, and the bracket it stops at (relative to
#: the sweep's width; Brent's method polished the same maxima to about the same).
_ZOOM_POINTS = 65
_ZOOM_RTOL = 1e-9


def _with_extremes(obj, striker, plan, ks, grid, rows):
    """
    Return ``rows`` with the largest position and angle errors polished between grid points.

    Each maximum is bracketed by its grid neighbours, which are sampled again at
    ``_ZOOM_POINTS`` and narrowed to the best point's neighbours until the bracket is
    ``_ZOOM_RTOL`` of the sweep wide (both maxima at once: one vectorised play per zoom).
    """
    last = len(grid) - 1
    brackets = []
    for measure in (0, 1):
        i = int(np.argmax(rows[measure]))
        if i in (0, last) and _peaks_at_end(grid, rows[measure], i):
            brackets.append((float(grid[i]), float(grid[i])))     # nothing to polish
        else:
            brackets.append((float(grid[max(i - 1, 0)]), float(grid[min(i + 1, last)])))
    width = _ZOOM_RTOL * float(grid[-1] - grid[0])
    best, found = [], rows
    while max(hi - lo for lo, hi in brackets) > width:
        points = np.concatenate([np.linspace(lo, hi, _ZOOM_POINTS) for lo, hi in brackets])
        found = _pose_errors(_outcomes(obj, striker, plan, points), plan, ks)
        best = []
        for measure, (lo, hi) in enumerate(brackets):
            first = measure * _ZOOM_POINTS
            k = int(np.argmax(found[measure][first:first + _ZOOM_POINTS]))
            best.append(first + k)
            step = (hi - lo) / (_ZOOM_POINTS - 1)
            brackets[measure] = (lo + max(k - 1, 0) * step,
                                 lo + min(k + 1, _ZOOM_POINTS - 1) * step)
    return tuple(np.concatenate([r, f[best]]) for r, f in zip(rows, found))


def _peaks_at_end(grid, values, i):
    """
    Whether a maximum found at the sweep's end ``i`` is the maximum of its last interval.

    The parabola through the end and its two neighbours (the sweep is smooth there, and far
    finer than its curvature) peaks inside that interval only when it is concave with its
    vertex there; otherwise the end is the maximum, and a zoom would only confirm it.
    """
    j = [i, i + 1, i + 2] if i == 0 else [i, i - 1, i - 2]
    if len(grid) < 3:
        return True
    x, y = grid[j] - grid[i], values[j]
    # y = a x² + b x + c through the three points (c = y0 at x0 = 0)
    d1, d2 = (y[1] - y[0]) / x[1], (y[2] - y[0]) / x[2]
    a = (d2 - d1) / (x[2] - x[1])
    b = d1 - a * x[1]
    if a >= 0.0:
        return True                              # convex: the larger end is the maximum
    vertex = -b / (2.0 * a)
    return not (min(0.0, x[1]) < vertex < max(0.0, x[1]))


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
