"""
Error analysis and performability (paper §5.3–5.4).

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
is refined around its maximum and at the stick/slip switch.
"""

from __future__ import annotations

from dataclasses import dataclass
import math

import numpy as np
from scipy import optimize

from . import validate as check
from .geometry import pose_after_slide, rotate
from .striker import Striker
from .symmetric.impact import routh_impact
from .symmetric.strategy import StrikePlan

__all__ = [
    'ErrorModel',
    'ErrorBounds',
    'error_bounds',
    'monte_carlo',
    'Performability',
    'performability',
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
        return routh_impact(obj, striker, (plan.start.x, plan.start.y), plan.strike.contact,
                            (scale * vx, scale * vy), 1e-6 * obj.radius + 1e-9)
    except ValueError:
        return None


def _pose_errors(obj, striker, plan, delta, ks):
    dx, dy, th, _ = _outcome(obj, striker, plan, delta)
    gx, gy = plan.distance * math.cos(plan.heading), plan.distance * math.sin(plan.heading)
    pos = max(math.hypot(k * dx - gx, k * dy - gy) for k in ks)
    ang = max(abs(k * th - plan.rotation) for k in ks)
    return pos, ang, [k * math.hypot(dx, dy) for k in ks], [k * th for k in ks]


def _check_common(obj, striker, plan, model):
    if not hasattr(obj, 'table'):
        raise TypeError(f'obj must be a SlidingObject; got {type(obj).__name__}')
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


@dataclass(frozen=True)
class Performability:
    """
    The paper's answers (§5.4) for one strike and for a sequence of strikes.

    ``single`` is 'no' | 'maybe' | 'yes'; for 'maybe', ``single_case`` says which
    of the paper's cases: 'a' (the error bound exceeds the tolerance) or 'b'
    (the velocities needed over the model's range straddle what the striker can
    do).  ``multi`` is 'maybe' | 'eventually' | 'yes': 'yes' with
    ``strikes_bound``, the worst case over every realisation of bounded errors
    of the re-planning policy of :func:`.planning.plan_goal`; 'eventually'
    (unbounded, normal errors) with ``expected_strikes`` and ``strikes_p99``,
    upper bounds on the mean and on the 99th percentile of the number of
    strikes (:func:`.policy.strike_count_distribution`).
    """

    single: str  #: 'no' | 'maybe' | 'yes'
    multi: str  #: 'maybe' | 'eventually' | 'yes'
    strikes_bound: int  #: multi 'yes': strikes that suffice in the worst case (else 0)
    reason: str
    expected_strikes: float = None  #: multi 'eventually': bound on the mean number of strikes
    strikes_p99: int = None  #: multi 'eventually': bound on the 99th percentile
    single_case: str = ''  #: single 'maybe': 'a' or 'b'


def _speed_range(model, speed):
    """Striker speeds [m/s] needed over the model's μ and speed errors for a nominal ``speed``."""
    box = model.box()
    return (
        speed * math.sqrt(1.0 - box.friction_spread) / (1.0 + box.speed_error),
        speed * math.sqrt(1.0 + box.friction_spread) / (1.0 - box.speed_error),
    )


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
    needed_speed=None,
):
    """
    §5.4 verdicts for a goal (tolerances: position [m] > 0, angle [rad] > 0).

    ``plan`` is its single strike (``None`` if there is none) with its
    ``bounds``; ``sequence`` the strikes the policy plans (the start and goal of
    the residual are taken from them); ``needed_speed`` [m/s] the striker speed
    the single strike would need when the speed limit alone forbids it.
    ``sequence_bounds`` is accepted for compatibility and not needed.

    Single strike: *no* (unreachable by one strike for every μ in the model),
    *maybe (a)* (error bound above the tolerance, or errors unbounded),
    *maybe (b)* (the needed striker speed straddles the speed limit over the
    model's range of μ and speed), *yes* (bound within tolerance, bounded model).
    Several strikes: see :class:`Performability` and
    :func:`.policy.strike_count_distribution` (the proof of the bound).
    """
    from .policy import MAX_COUNT, policy_constants, residual, strike_count_distribution

    if not hasattr(obj, 'table'):
        raise TypeError(f'obj must be a SlidingObject; got {type(obj).__name__}')
    check.instance('striker', striker, Striker)
    check.instance('model', model, ErrorModel)
    tol_p = check.positive('position_tolerance', position_tolerance, 'm')
    tol_a = check.positive('angle_tolerance', angle_tolerance, 'rad')
    if plan is not None:
        check.instance('plan', plan, StrikePlan)
    plans = list(sequence or [])
    for p in plans:
        check.instance('sequence item', p, StrikePlan)
    case = ''
    if plan is None:
        single, reason = 'no', infeasible_reason or 'no single strike reaches the goal'
        if needed_speed is not None:
            lo, hi = _speed_range(model, check.positive('needed_speed', needed_speed, 'm/s'))
            if lo <= striker.max_speed:
                single, case = 'maybe', 'b'
                reason = (
                    f'maybe (b): the needed strike speed {lo:.3g}–{hi:.3g} m/s over the model '
                    f'straddles the striker speed limit {striker.max_speed:g} m/s'
                )
    else:
        bounds = bounds or error_bounds(obj, striker, plan, model)
        lo, hi = _speed_range(model, plan.strike.speed)
        if hi > striker.max_speed:
            single, case = 'maybe', 'b'
            reason = (
                f'maybe (b): the needed strike speed {lo:.3g}–{hi:.3g} m/s over the model '
                f'straddles the striker speed limit {striker.max_speed:g} m/s'
            )
        elif not bounds.within(tol_p, tol_a):
            single, case = 'maybe', 'a'
            reason = (
                f'maybe (a): error bound ({bounds.position:.3g} m, {bounds.angle:.3g} rad) '
                f'exceeds tolerance ({tol_p:.3g} m, {tol_a:.3g} rad)'
            )
        elif not model.bounded:
            single, case = 'maybe', 'a'
            reason = (
                'maybe (a): normal errors are unbounded; the ±3σ error bound is within '
                'tolerance'
            )
        else:
            single, reason = 'yes', 'error bound within tolerance'
        if not plans:
            plans = [plan]
    if not plans:
        return Performability(
            single, 'maybe', 0, reason + '; no multi-strike plan either', single_case=case
        )
    start, goal = plans[0].start, plans[-1].goal
    if model.is_exact:
        return Performability(single, 'yes', len(plans), reason, single_case=case)
    if single == 'yes':  # the policy strikes at the goal and lands within tolerance
        return Performability(single, 'yes', 1, reason, single_case=case)
    consts = policy_constants(obj, striker, model)
    size, ratio = residual(obj, start, goal)
    dist = strike_count_distribution(
        consts, size, ratio, tol_p, tol_a, obj.radius, striker.max_speed
    )
    reached = np.nonzero(dist >= 0.99)[0]
    if model.bounded:
        if dist[-1] >= 1.0:
            n = int(np.argmax(dist >= 1.0))
            return Performability(single, 'yes', n, reason, single_case=case)
        why = (
            'errors do not contract under re-planning'
            if consts.margin is None or size <= 1e3 * tol_p
            else 'the bound is not proved when the strikes reach the speed limit'
        )
        return Performability(single, 'maybe', 0, reason + '; ' + why, single_case=case)
    if dist[-1] >= 0.999 and reached.size:
        expected = float(np.sum(1.0 - dist[:-1]))
        return Performability(
            single,
            'eventually',
            0,
            reason + f'; normal errors: ≤ {expected:.2f} strikes on average',
            expected_strikes=expected,
            strikes_p99=int(reached[0]),
            single_case=case,
        )
    return Performability(
        single,
        'maybe',
        0,
        reason + f'; normal errors: success within {MAX_COUNT} strikes is not assured',
        single_case=case,
    )
