"""
One planning step for a goal: strikes, error bounds and the performability verdict.

Shared by the planner node (re-planning after every strike) and the
``impulse-plan`` command line, so both answer the same question the same way.
"""

from __future__ import annotations

from dataclasses import dataclass

from . import validate as check
from .errors import error_bounds, ErrorBounds, ErrorModel
from .geometry import Pose2D
from .policy import APPROACH_FRACTION, policy_constants, residual
from .striker import Infeasibility, InfeasibleStrike, Striker
from .symmetric.strategy import plan_strike, plan_strikes, StrikePlan
from .verdict import Performability, performability

__all__ = ['GoalPlan', 'plan_goal']


@dataclass(frozen=True)
class GoalPlan:
    """What the planner decided for one goal, from one start pose."""

    strikes: list  #: [StrikePlan], executed in order (re-plan after each)
    single_strike: StrikePlan  #: the best single strike, or None
    single_strike_reason: str  #: why there is no single strike ('' when there is)
    bounds: ErrorBounds  #: error bounds of the first strike
    verdict: Performability
    #: how the plan gets there: 'direct', 'routed' (through a clear waypoint, scene/route.py),
    #: 'probe' (a first strike to learn from while the model is still wide), 'bank' (off a
    #: cushion) or 'carom' (another object struck into it; scene/shots.py)
    mode: str = 'direct'

    @property
    def slides_free(self):
        """Whether the first strike's object slides without a planned contact (a free slide)."""
        return not self.strikes[0].contacts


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
    computed once and shared by the approach sizing and the verdict.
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
    return GoalPlan(strikes, single, reason, first_bounds,
                    verdict)
