"""ROS-free mechanics of impulsive manipulation (Huang, Krotkov, Mason).

``SlidingObject`` solves the forward and inverse sliding problems (§3),
``impact`` / ``strike_for`` the impact problem (§4), ``error_bounds`` and
``performability`` the error analysis (§5.3–5.4), ``plan_strikes`` the
multi-strike strategy.  SI units, radians, REP-103 axes.
"""
from .baseline import forward_by_integration, paper_bisection
from .errors import ErrorBounds, ErrorModel, Performability, error_bounds, monte_carlo, performability, pose_error
from .friction import Annulus, Disc, RadialProfile, Ring, SupportDistribution, ring_factors
from .impact import ImpactResult, InfeasibleStrike, Strike, Striker, cone_limit, impact, strike_for
from .planning import GoalPlan, plan_goal
from .sliding import SlideResult, SlideTable, SlidingObject, integrate_slide
from .strategy import Pose2D, StrikePlan, execute_strikes, plan_strike, plan_strikes, rest_pose, wrap_angle

__all__ = [
    'Annulus', 'Disc', 'RadialProfile', 'Ring', 'SupportDistribution', 'ring_factors',
    'SlideResult', 'SlideTable', 'SlidingObject', 'integrate_slide',
    'ImpactResult', 'InfeasibleStrike', 'Strike', 'Striker', 'cone_limit', 'impact', 'strike_for',
    'ErrorBounds', 'ErrorModel', 'Performability', 'error_bounds', 'monte_carlo', 'performability', 'pose_error',
    'Pose2D', 'StrikePlan', 'execute_strikes', 'plan_strike', 'plan_strikes', 'rest_pose', 'wrap_angle',
    'forward_by_integration', 'paper_bisection', 'GoalPlan', 'plan_goal',
]
