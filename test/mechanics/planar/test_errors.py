"""Sampled error bounds and §5.4 verdicts for non-symmetric objects; friction noise in the sim."""
import math

from impulse_ros.mechanics import ErrorModel, Pose2D
from impulse_ros.mechanics.planar.errors import (
    planar_error_bounds, planar_monte_carlo, planar_performability)
from impulse_ros.mechanics.planar.object import PlanarObject
from impulse_ros.mechanics.planar.plan import plan_planar_strikes
from impulse_ros.mechanics.shapes import plan_goal_for
from impulse_ros.mechanics.striker import Striker
from impulse_ros.sim.puck import SimulatedPuck
import numpy as np
import pytest

BOX = [(-0.06, -0.02), (0.06, -0.02), (0.06, 0.02), (-0.06, 0.02)]
STRIKER = Striker(0.3, 0.5, 3.0)
START = Pose2D(0.1, -0.2, 0.4)


@pytest.fixture(scope='module', params=['box', 'barbell'])
def single(request):
    """(object, its single-strike plan) to a goal one strike reaches."""
    obj = PlanarObject.polygon(BOX, 0.2) if request.param == 'box' else \
        PlanarObject.barbell(0.2, 0.12, 0.3)
    goal = Pose2D(START.x + 0.2, START.y + 0.05, START.theta + 0.6)
    plan = plan_goal_for(obj, STRIKER, START, goal, ErrorModel(), position_tolerance=1e-3,
                         angle_tolerance=1e-2, max_strikes=1)
    assert plan.single_strike is not None
    return obj, plan.single_strike


def test_exact_model_has_zero_bounds(single):
    obj, plan = single
    b = planar_error_bounds(obj, STRIKER, plan, ErrorModel())
    assert b.position < 1e-9 and b.angle < 1e-9
    assert b.distance_range[0] == pytest.approx(plan.distance, abs=1e-9)


def test_bounds_cover_monte_carlo_over_the_same_box(single):
    obj, plan = single
    model = ErrorModel(0.05, 0.03, 0.02)
    b = planar_error_bounds(obj, STRIKER, plan, model)
    mc = planar_monte_carlo(obj, STRIKER, plan, model, n=150, seed=3)
    pos = np.hypot(mc[:, 0] - plan.goal.x, mc[:, 1] - plan.goal.y)
    ang = np.abs(mc[:, 2] - plan.goal.theta)
    # Sampled, not proved: the corners of a smooth map hold the extremes to within a hair.
    assert pos.max() <= 1.01 * b.position and ang.max() <= 1.01 * b.angle
    assert pos.max() > 0.5 * b.position           # and are not loose either
    dist = np.hypot(mc[:, 0] - START.x, mc[:, 1] - START.y)
    assert b.distance_range[0] <= dist.min() and dist.max() <= b.distance_range[1] * 1.001


def test_friction_alone_moves_the_rest_pose(single):
    obj, plan = single
    b = planar_error_bounds(obj, STRIKER, plan, ErrorModel(friction_spread=0.1))
    # About ±10 % of the distance: μ enters the slide, not the impact.
    assert 0.05 * plan.distance < b.position < 0.2 * plan.distance


def test_verdicts_follow_the_tolerances(single):
    obj, plan = single
    model = ErrorModel(0.02, 0.01, 0.005)
    b = planar_error_bounds(obj, STRIKER, plan, model)
    loose = planar_performability(obj, STRIKER, [plan], model, bounds=b,
                                  position_tolerance=2 * b.position, angle_tolerance=2 * b.angle)
    assert (loose.single, loose.multi, loose.strikes_bound) == ('yes', 'yes', 1)
    tight = planar_performability(obj, STRIKER, [plan], model, bounds=b,
                                  position_tolerance=0.5 * b.position, angle_tolerance=1.0)
    assert (tight.single, tight.single_case, tight.multi) == ('maybe', 'a', 'maybe')
    assert 'exceeds tolerance' in tight.reason and 'no strike bound' in tight.reason
    normal = planar_performability(obj, STRIKER, [plan], ErrorModel(0.0, 0.003, 0.0, 'normal'),
                                   position_tolerance=1.0, angle_tolerance=1.0)
    assert (normal.single, normal.single_case) == ('maybe', 'a')
    slow = Striker(0.3, 0.5, plan.strike.speed * 1.01)
    fast = planar_performability(obj, slow, [plan], ErrorModel(0.1, 0.05, 0.0),
                                 position_tolerance=1.0, angle_tolerance=1.0)
    assert (fast.single, fast.single_case) == ('maybe', 'b')


def test_several_strikes_yes_only_for_an_exact_model():
    bar = PlanarObject.barbell(0.2, 0.12, 0.3)
    goal = Pose2D(0.3, 0.1, 0.5)
    exact = plan_goal_for(bar, STRIKER, Pose2D(0.0, 0.0, 0.0), goal, ErrorModel(),
                          position_tolerance=5e-3, angle_tolerance=0.05, max_strikes=4)
    n = len(exact.strikes)
    assert n >= 2 and (exact.verdict.single, exact.verdict.multi) == ('no', 'yes')
    assert exact.verdict.strikes_bound == n
    noisy = plan_goal_for(bar, STRIKER, Pose2D(0.0, 0.0, 0.0), goal, ErrorModel(0.0, 0.02),
                          position_tolerance=5e-3, angle_tolerance=0.05, max_strikes=4)
    assert noisy.verdict.multi == 'maybe' and noisy.bounds.position > 0.0


def test_with_friction_shares_the_geometry_and_scales_the_slide():
    box = PlanarObject.polygon(BOX, 0.2)
    table = box.table
    rough = box.with_friction(0.5)
    assert rough.table is table and box.friction == 0.25 and rough.friction == 0.5
    tw = (0.8, 0.1, -4.0)
    a, b = box.slide(*tw), rough.slide(*tw)
    # Not exactly half (the Coriolis term makes the pose depend on λ0²/μ itself) but close.
    assert math.hypot(*b[:2]) == pytest.approx(0.5 * math.hypot(*a[:2]), rel=0.1)
    assert math.hypot(*b[:2]) != pytest.approx(0.5 * math.hypot(*a[:2]), rel=1e-9)
    with pytest.raises(ValueError, match='friction'):
        box.with_friction(0.0)


def test_sim_applies_friction_noise_to_a_planar_object(single):
    obj, plan = single
    rests = []
    for seed in range(4):
        puck = SimulatedPuck(obj, STRIKER, START, noise=ErrorModel(friction_spread=0.2),
                             seed=seed)
        _, duration = puck.strike(0.0, plan.strike.contact, plan.strike.velocity)
        puck.advance(duration + 1.0)
        rests.append(puck.pose)
    spread = max(math.hypot(p.x - q.x, p.y - q.y) for p in rests for q in rests)
    assert spread > 0.01 * plan.distance
    # Same draw as the sim's: the rest is the slide on the drawn surface.
    factor = ErrorModel(friction_spread=0.2).sample(np.random.default_rng(0))[0]
    surface = obj.with_friction(obj.friction * factor)
    rest = surface.strike(STRIKER, START, plan.strike.contact, plan.strike.heading,
                          plan.strike.velocity).rest
    got = (rests[0].x, rests[0].y, rests[0].theta)
    assert got == pytest.approx((rest.x, rest.y, rest.theta), abs=1e-9)


@pytest.mark.parametrize('call, exc, name', [
    (lambda o, p: o.with_friction(math.nan), ValueError, 'friction'),
    (lambda o, p: o.with_friction(-0.1), ValueError, 'friction'),
    (lambda o, p: planar_error_bounds(o, STRIKER, p, 'uniform'), TypeError, 'model'),
    (lambda o, p: planar_error_bounds(o, STRIKER, p, ErrorModel(), samples=1), ValueError,
     'samples'),
    (lambda o, p: planar_monte_carlo(o, STRIKER, p, ErrorModel(), n=0), ValueError, 'n'),
    (lambda o, p: planar_performability(o, STRIKER, [p], ErrorModel(), position_tolerance=0.0,
                                        angle_tolerance=0.1), ValueError, 'position_tolerance'),
    (lambda o, p: o.boundary_point(START, (math.nan, 0.0), 1e-3), ValueError, 'contact'),
    (lambda o, p: o.boundary_point(START, (0.0, 0.0), -1.0), ValueError, 'tolerance'),
    (lambda o, p: plan_planar_strikes(o, STRIKER, START, p.goal, 4, (1e-3, -1.0)), ValueError,
     'tolerance'),
    (lambda o, p: plan_planar_strikes(o, STRIKER, START, p.goal, 4, (1e-3, 'x')), TypeError,
     'tolerance'),
    (lambda o, p: plan_planar_strikes(o, STRIKER, START, p.goal, 4, 0.1), TypeError,
     'tolerance'),
])
def test_hostile_input_is_refused_and_named(single, call, exc, name):
    obj, plan = single
    with pytest.raises(exc, match=name):
        call(obj, plan)
