"""
One planning step for a goal: strikes, error bounds and the performability verdict.

Shared by the planner node (re-planning after every strike) and the
``impulse-plan`` command line, so both answer the same question the same way.
"""

from __future__ import annotations

import functools

from . import validate as check
from .errors import error_bounds, ErrorBounds, ErrorModel
from .geometry import Pose2D
from .policy import APPROACH_FRACTION, policy_constants, residual
from .striker import Infeasibility, InfeasibleStrike, Striker
from .symmetric.strategy import plan_strike, plan_strikes
from .verdict import Performability, performability

__all__ = ['GoalPlan', 'plan_goal']


class GoalPlan:
    """
    What the planner decided for one goal, from one start pose.

    The report (``bounds``, ``verdict``) says how sure the plan is; the strikes do not
    depend on it.  It may be deferred (``report``: a function returning ``(bounds,
    verdict)``), so that a caller strikes first and has it computed after, off the strike's
    path (:meth:`resolve`, on first access otherwise).  A deferred report is computed once;
    threads may race to compute it, never to see half of it.
    """

    def __init__(self, strikes, single_strike, single_strike_reason, bounds=None, verdict=None,
                 mode='direct', *, report=None):
        self.strikes = strikes   #: [StrikePlan], executed in order (re-plan after each)
        self.single_strike = single_strike   #: the best single strike, or None
        self.single_strike_reason = single_strike_reason   #: why there is none ('' if there is)
        #: how the plan gets there: 'direct', 'routed' (through a clear waypoint,
        #: scene/route.py), 'probe' (a first strike to learn from while the model is still
        #: wide), 'bank' (off a cushion) or 'carom' (another object struck into it;
        #: scene/shots.py)
        self.mode = mode
        self._report = (bounds, verdict) if report is None else report

    @property
    def reported(self):
        """Whether the report is computed (:meth:`resolve` then costs nothing)."""
        return isinstance(self._report, tuple)

    def resolve(self):
        """Compute the report if it was deferred; return self."""
        report = self._report
        if not isinstance(report, tuple):
            self._report = tuple(report())
        return self

    @property
    def bounds(self) -> ErrorBounds:
        """Return the error bounds of the first strike (None without strikes)."""
        return self.resolve()._report[0]

    @property
    def verdict(self) -> Performability:
        """Return the performability verdict of the goal (§5.4)."""
        return self.resolve()._report[1]

    @property
    def slides_free(self):
        """Whether the first strike's object slides without a planned contact (a free slide)."""
        return not self.strikes[0].contacts

    def __repr__(self):
        return (f'GoalPlan({len(self.strikes)} strike(s), mode={self.mode!r}, '
                f'{"reported" if self.reported else "report deferred"})')


def plan_goal(
    obj,
    striker: Striker,
    start: Pose2D,
    goal: Pose2D,
    model: ErrorModel,
    *,
    position_tolerance,
    angle_tolerance,
    max_strikes,
) -> GoalPlan:
    """
    Plan from ``start`` to ``goal``; raises :class:`InfeasibleStrike` when unreachable.

    The re-planning policy whose strike count :class:`Performability` bounds
    (:func:`.policy.strike_count_distribution` has the proof): strike at the
    goal when the single strike's own error bound fits the tolerances
    (position [m], angle [rad], both > 0); otherwise, when one strike reaches
    the goal, end with a short approach strike whose residual has size
    ``APPROACH_FRACTION × e_s`` (e_s: the size every shape reaches within
    tolerance; errors scale with the energy transferred, §5.3); when none
    does, two strikes over the bisector with legs at the policy's margin.
    ``max_strikes`` ≥ 1 caps the plan.  Each strike's error bounds are
    computed once and shared by the approach sizing and the verdict; the report (the first
    strike's bounds and the verdict) is deferred (:class:`GoalPlan`).
    """
    check.instance('striker', striker, Striker)
    check.instance('start', start, Pose2D)
    check.instance('goal', goal, Pose2D)
    check.instance('model', model, ErrorModel)
    tol_p = check.positive('position_tolerance', position_tolerance, 'm')
    tol_a = check.positive('angle_tolerance', angle_tolerance, 'rad')
    max_strikes = check.count('max_strikes', max_strikes, low=1)
    needed_speed = None
    try:
        single, reason = plan_strike(obj, striker, start, goal), ''
    except InfeasibleStrike as exc:
        single, reason = None, str(exc)
        if Infeasibility.MAX_SPEED in exc.causes:
            try:
                needed_speed = plan_strike(
                    obj, striker, start, goal, check_speed=False
                ).strike.speed
            except InfeasibleStrike:
                needed_speed = None
    single_bounds = error_bounds(obj, striker, single, model) if single is not None else None
    margin, final_distance = 1.02, None
    if not model.is_exact:
        consts = policy_constants(obj, striker, model)
        margin = consts.margin or margin
        if single is not None and not single_bounds.within(tol_p, tol_a):
            size, _ = residual(obj, start, goal)
            tail = APPROACH_FRACTION * consts.success_size(tol_p, tol_a, obj.radius)
            fraction = tail / size if tail < size else 0.5
            final_distance = fraction * single.distance
    if single is not None and single_bounds.within(tol_p, tol_a):
        strikes = [single]
    else:
        strikes = plan_strikes(obj, striker, start, goal, max_strikes, final_distance, margin)
    report = functools.partial(_report, obj, striker, model, strikes, single, single_bounds,
                               tol_p, tol_a, reason, needed_speed)
    return GoalPlan(strikes, single, reason, report=report)


def _report(obj, striker, model, strikes, single, single_bounds, tol_p, tol_a, reason,
            needed_speed):
    """Return the report of :func:`plan_goal`'s plan: (bounds of the first strike, verdict)."""
    # The bounds of the first strike, the one executed (the policy re-plans after it).
    if strikes == [single]:
        first_bounds = single_bounds
    else:
        first_bounds = error_bounds(obj, striker, strikes[0], model) if strikes else None
    verdict = performability(
        obj,
        striker,
        single,
        model,
        position_tolerance=tol_p,
        angle_tolerance=tol_a,
        bounds=single_bounds,
        infeasible_reason=reason or None,
        sequence=strikes,
        needed_speed=needed_speed,
    )
    return first_bounds, verdict
