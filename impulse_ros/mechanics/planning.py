"""One planning step for a goal: strikes, error bounds and the performability verdict.

Shared by the planner node (re-planning after every strike) and the
``impulse-plan`` command line, so both answer the same question the same way.
"""
from __future__ import annotations

from dataclasses import dataclass

from .errors import ErrorBounds, ErrorModel, Performability, error_bounds, performability
from .impact import InfeasibleStrike, Striker
from .strategy import Pose2D, StrikePlan, plan_strike, plan_strikes

__all__ = ['GoalPlan', 'plan_goal']


@dataclass(frozen=True)
class GoalPlan:
    strikes: list                 #: [StrikePlan], executed in order (re-plan after each)
    single: StrikePlan            #: the best single strike, or None
    single_reason: str            #: why there is no single strike ('' when there is)
    bounds: ErrorBounds           #: error bounds of the first strike
    verdict: Performability


def plan_goal(obj, striker: Striker, start: Pose2D, goal: Pose2D, model: ErrorModel,
              position_tolerance, angle_tolerance, max_strikes) -> GoalPlan:
    """Plan from ``start`` to ``goal``; raises :class:`InfeasibleStrike` when unreachable.

    When the single strike's error bound exceeds the tolerance, the plan ends
    with a short approach strike sized so that its own bound fits (errors scale
    with the energy transferred, §5.3).
    """
    try:
        single, reason = plan_strike(obj, striker, start, goal), ''
    except InfeasibleStrike as exc:
        single, reason = None, str(exc)
    bounds = error_bounds(obj, striker, single, model) if single is not None else None
    final_distance = None
    if bounds is not None and not bounds.within(position_tolerance, angle_tolerance):
        shrink = min(position_tolerance / max(bounds.position, 1e-300), angle_tolerance / max(bounds.angle, 1e-300))
        final_distance = 0.5 * shrink * single.distance
    strikes = plan_strikes(obj, striker, start, goal, max_strikes, final_distance)
    if len(strikes) > 1 or bounds is None:
        bounds = error_bounds(obj, striker, strikes[0], model)
    verdict = performability(obj, striker, single, model, position_tolerance, angle_tolerance,
                             bounds if single is not None and len(strikes) == 1 else None, reason or None,
                             sequence=strikes)
    return GoalPlan(strikes, single, reason, bounds, verdict)
