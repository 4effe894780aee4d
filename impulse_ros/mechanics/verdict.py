"""
Performability (paper §5.4): is a task performable, by one strike and by several.

One strike: no, maybe, yes; several: maybe, eventually, yes.

One ladder decides the single-strike verdict for every kind of object
(:func:`single_strike_verdict`); the several-strike verdict of a symmetric object rests on
the proof of :func:`.policy.strike_count_distribution`, while a non-symmetric object's has
no such proof yet (:func:`.planar.errors.planar_performability`).
"""

from __future__ import annotations

from dataclasses import dataclass
import math

import numpy as np

from . import validate as check
from .errors import error_bounds, ErrorBounds, ErrorModel
from .policy import MAX_COUNT, policy_constants, residual, strike_count_distribution
from .striker import Striker
from .symmetric.sliding import SlidingObject
from .symmetric.strategy import StrikePlan

__all__ = ['Performability', 'performability', 'single_strike_verdict', 'speed_range']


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


def speed_range(model: ErrorModel, speed):
    """
    Return the striker speeds [m/s] needed over the model's μ and speed errors.

    The slide's energy goes as μ (eq. 27 scaling, exact for a symmetric object and the
    far-field law of a non-symmetric one), the impulse as the striker speed: a nominal
    ``speed`` becomes speed·√(1 ∓ f)/(1 ± s) over the model's box.
    """
    box = model.box()
    return (
        speed * math.sqrt(1.0 - box.friction_spread) / (1.0 + box.speed_error),
        speed * math.sqrt(1.0 + box.friction_spread) / (1.0 - box.speed_error),
    )


def _straddles(lo, hi, striker):
    return (f'maybe (b): the needed strike speed {lo:.3g}–{hi:.3g} m/s over the model '
            f'straddles the striker speed limit {striker.max_speed:g} m/s')


def single_strike_verdict(speed, bounds: ErrorBounds, model: ErrorModel, striker: Striker,
                          tol_p, tol_a):
    """
    Return the single-strike verdict (single, case, reason) of a strike that exists.

    ``speed`` [m/s] is its nominal striker speed, ``bounds`` its error bounds (proved or
    sampled, as they say), tolerances [m], [rad].  The paper's ladder: *maybe (b)* when the
    speed the model may need exceeds the striker's limit, *maybe (a)* when the bound exceeds
    the tolerance or the errors are unbounded, *yes* otherwise.
    """
    sampled = '' if bounds.proved else 'sampled '
    lo, hi = speed_range(model, speed)
    if hi > striker.max_speed:
        return 'maybe', 'b', _straddles(lo, hi, striker)
    if not bounds.within(tol_p, tol_a):
        return 'maybe', 'a', (f'maybe (a): {sampled}error bound ({bounds.position:.3g} m, '
                              f'{bounds.angle:.3g} rad) exceeds tolerance ({tol_p:.3g} m, '
                              f'{tol_a:.3g} rad)')
    if not model.bounded:
        return 'maybe', 'a', (f'maybe (a): normal errors are unbounded; the {sampled}±3σ '
                              'error bound is within tolerance')
    return 'yes', '', f'{sampled}error bound within tolerance'


def _no_single(model, striker, infeasible_reason, needed_speed):
    """Verdict (single, case, reason) when no single strike exists under the speed limit."""
    reason = infeasible_reason or 'no single strike reaches the goal'
    if needed_speed is not None:
        lo, hi = speed_range(model, check.positive('needed_speed', needed_speed, 'm/s'))
        if lo <= striker.max_speed:
            return 'maybe', 'b', _straddles(lo, hi, striker)
    return 'no', '', reason


def performability(obj, striker, plan, model: ErrorModel, *, position_tolerance,
                   angle_tolerance, bounds: ErrorBounds = None, infeasible_reason=None,
                   sequence=None, sequence_bounds=None, needed_speed=None):
    """
    §5.4 verdicts for a goal of a symmetric object (tolerances: position [m], angle [rad] > 0).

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
    check.instance('obj', obj, SlidingObject)
    check.instance('striker', striker, Striker)
    check.instance('model', model, ErrorModel)
    tol_p = check.positive('position_tolerance', position_tolerance, 'm')
    tol_a = check.positive('angle_tolerance', angle_tolerance, 'rad')
    plans = list(sequence or [])
    for p in plans + ([plan] if plan is not None else []):
        check.instance('plan', p, StrikePlan)
    if plan is None:
        single, case, reason = _no_single(model, striker, infeasible_reason, needed_speed)
    else:
        bounds = bounds or error_bounds(obj, striker, plan, model)
        single, case, reason = single_strike_verdict(plan.strike.speed, bounds, model, striker,
                                                     tol_p, tol_a)
        plans = plans or [plan]
    if not plans:
        return Performability(single, 'maybe', 0, reason + '; no multi-strike plan either',
                              single_case=case)
    if model.is_exact:
        return Performability(single, 'yes', len(plans), reason, single_case=case)
    if single == 'yes':  # the policy strikes at the goal and lands within tolerance
        return Performability(single, 'yes', 1, reason, single_case=case)
    return _several(obj, striker, model, plans, (tol_p, tol_a), (single, case, reason))


def _several(obj, striker, model, plans, tolerance, single_verdict):
    """Return the several-strike verdict of the re-planning policy (§5.4, proof in policy)."""
    single, case, reason = single_verdict
    consts = policy_constants(obj, striker, model)
    size, ratio = residual(obj, plans[0].start, plans[-1].goal)
    dist = strike_count_distribution(consts, size, ratio, *tolerance, obj.radius,
                                     striker.max_speed)
    reached = np.nonzero(dist >= 0.99)[0]
    if model.bounded:
        if dist[-1] >= 1.0:
            return Performability(single, 'yes', int(np.argmax(dist >= 1.0)), reason,
                                  single_case=case)
        why = ('errors do not contract under re-planning'
               if consts.margin is None or size <= 1e3 * tolerance[0]
               else 'the bound is not proved when the strikes reach the speed limit')
        return Performability(single, 'maybe', 0, reason + '; ' + why, single_case=case)
    if dist[-1] >= 0.999 and reached.size:
        expected = float(np.sum(1.0 - dist[:-1]))
        return Performability(single, 'eventually', 0,
                              reason + f'; normal errors: ≤ {expected:.2f} strikes on average',
                              expected_strikes=expected, strikes_p99=int(reached[0]),
                              single_case=case)
    return Performability(single, 'maybe', 0, reason + f'; normal errors: success within '
                          f'{MAX_COUNT} strikes is not assured', single_case=case)
