"""
One planning step for a goal: strikes, error bounds and the performability verdict.

Shared by the planner node (re-planning after every strike) and the
``impulse-plan`` command line, so both answer the same question the same way.
"""

from __future__ import annotations

from dataclasses import dataclass

from .errors import error_bounds, ErrorBounds, ErrorModel, Performability, performability
from .geometry import Pose2D
from .impact import InfeasibleStrike, Striker
from .strategy import plan_strike, plan_strikes, StrikePlan

__all__ = ['GoalPlan', 'plan_goal']


@dataclass(frozen=True)
class GoalPlan:
    """What the planner decided for one goal, from one start pose."""

    strikes: list  #: [StrikePlan], executed in order (re-plan after each)
    single_strike: StrikePlan  #: the best single strike, or None
    single_strike_reason: str  #: why there is no single strike ('' when there is)
    bounds: ErrorBounds  #: error bounds of the first strike
    verdict: Performability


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

    When the single strike's error bound exceeds the tolerance, the plan ends
    with a short approach strike sized so that its own bound fits (errors scale
    with the energy transferred, §5.3).  Each strike's error bounds are
    computed once and shared by the approach sizing and the verdict.
    """
    try:
        single, reason = plan_strike(obj, striker, start, goal), ''
    except InfeasibleStrike as exc:
        single, reason = None, str(exc)
    single_bounds = error_bounds(obj, striker, single, model) if single is not None else None
    final_distance = None
    if single_bounds is not None and not single_bounds.within(position_tolerance, angle_tolerance):
        shrink = min(
            position_tolerance / max(single_bounds.position, 1e-300),
            angle_tolerance / max(single_bounds.angle, 1e-300),
        )
        final_distance = 0.5 * shrink * single.distance
    strikes = plan_strikes(obj, striker, start, goal, max_strikes, final_distance)
    if strikes == [single]:
        sequence_bounds = [single_bounds]
    else:
        sequence_bounds = [error_bounds(obj, striker, p, model) for p in strikes]
    verdict = performability(
        obj,
        striker,
        single,
        model,
        position_tolerance=position_tolerance,
        angle_tolerance=angle_tolerance,
        bounds=single_bounds,
        infeasible_reason=reason or None,
        sequence=strikes,
        sequence_bounds=sequence_bounds,
    )
    return GoalPlan(strikes, single, reason, sequence_bounds[0], verdict)
