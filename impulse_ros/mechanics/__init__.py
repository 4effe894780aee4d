"""
ROS-free mechanics of impulsive manipulation (Huang, Krotkov, Mason).

``SlidingObject`` solves the forward and inverse sliding problems (§3),
``impact`` / ``strike_for`` the impact problem (§4), ``error_bounds`` and
``performability`` the error analysis (§5.3–5.4), ``plan_strikes`` the
multi-strike strategy.  ``PlanarObject`` extends all of it to non-symmetric
objects (barbells, polygons: the paper's open problem, §5.1), and
every kind is a :class:`Body` (:mod:`.body`), the one interface the planner, the sim and
the tools use.  SI units, radians,
REP-103 axes.
"""

from .body import Body, Slide, StrikeOutcome, Trajectory
from .errors import error_bounds, ErrorBounds, ErrorModel, monte_carlo
from .geometry import Pose2D, pose_after_slide, rotate, slide_path, wrap_angle
from .planar.impact import planar_impact, strike_for_twist
from .planar.object import PlanarObject
from .planar.plan import plan_planar_strike, plan_planar_strikes
from .planning import GoalPlan, plan_goal
from .scene import Contact, Scene, SceneOutcome, Table
from .striker import ImpactResult, Infeasibility, InfeasibleStrike, Strike, Striker
from .symmetric.baseline import forward_by_integration, paper_bisection
from .symmetric.impact import cone_limit, impact, strike_for
from .symmetric.slide_table import SlideTable
from .symmetric.sliding import integrate_slide, SlideResult, SlidingObject
from .symmetric.strategy import execute_strikes, plan_strike, plan_strikes, rest_pose, StrikePlan
from .symmetric.support import Annulus, Disc, RadialProfile, Ring, ring_factors
from .symmetric.support import SupportDistribution
from .verdict import Performability, performability

__all__ = [
    'Contact',
    'Scene',
    'SceneOutcome',
    'Table',
    'Body',
    'Slide',
    'StrikeOutcome',
    'Infeasibility',
    'Annulus',
    'Disc',
    'RadialProfile',
    'Ring',
    'SupportDistribution',
    'ring_factors',
    'SlideResult',
    'SlideTable',
    'SlidingObject',
    'Trajectory',
    'integrate_slide',
    'ImpactResult',
    'InfeasibleStrike',
    'Strike',
    'Striker',
    'cone_limit',
    'impact',
    'strike_for',
    'ErrorBounds',
    'ErrorModel',
    'Performability',
    'error_bounds',
    'monte_carlo',
    'performability',
    'Pose2D',
    'pose_after_slide',
    'rotate',
    'slide_path',
    'wrap_angle',
    'StrikePlan',
    'execute_strikes',
    'plan_strike',
    'plan_strikes',
    'rest_pose',
    'forward_by_integration',
    'paper_bisection',
    'GoalPlan',
    'plan_goal',
    'PlanarObject',
    'planar_impact',
    'plan_planar_strike',
    'plan_planar_strikes',
    'strike_for_twist',
]
