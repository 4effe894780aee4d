"""
Sampled error bounds of planar strikes contain every Monte Carlo outcome (issue 15).

Two reported cases: a thin rectangle spun ~21.7 rad, whose wrapped angle error reaches π
inside the error box (the bound said 2.848 rad), and a barbell struck perpendicular at its
end, whose position error peaks between the grid points (the bound was 0.089 % short).
"""
import math

from impulse_ros.mechanics import ErrorModel, Pose2D
from impulse_ros.mechanics.planar.errors import planar_error_bounds, planar_monte_carlo
from impulse_ros.mechanics.planar.impact import planar_impact
from impulse_ros.mechanics.planar.object import PlanarObject
from impulse_ros.mechanics.striker import Strike, Striker
from impulse_ros.mechanics.symmetric.strategy import StrikePlan
import numpy as np
import pytest

STRIKER = Striker(0.3, 0.5, 5.0)
START = Pose2D(0.1, -0.2, 0.4)
THIN = [(-0.1, -0.005), (0.1, -0.005), (0.1, 0.005), (-0.1, 0.005)]


def _plan(obj, contact, normal, velocity):
    """Plan a body-frame strike on the object at START: its StrikePlan (exact outcome)."""
    c, n, vel = (np.array(v, dtype=float) for v in (contact, normal, velocity))
    vx, vy, om, _, _ = planar_impact(obj, STRIKER, c, n, vel)
    rest = obj.slide_full(vx, vy, om)
    cs, sn = math.cos(START.theta), math.sin(START.theta)

    def world(v):
        return cs * v[0] - sn * v[1], sn * v[0] + cs * v[1]
    wx, wy = world((rest.x, rest.y))
    goal = Pose2D(START.x + wx, START.y + wy, START.theta + rest.theta)
    cw = world(c)
    strike = Strike((START.x + cw[0], START.y + cw[1]), math.atan2(*world(n)[::-1]), world(vel))
    wv = world((vx, vy))
    energy = 0.5 * obj.mass * (vx * vx + vy * vy) + 0.5 * obj.inertia * om * om
    return StrikePlan(START, goal, rest.theta, 0, math.hypot(vx, vy), om,
                      math.atan2(wv[1], wv[0]), strike, energy, rest.duration)


def _cases():
    bar = PlanarObject.barbell(0.17, 0.12, 0.5, end_radius=0.038)
    thin = PlanarObject.polygon(THIN, 0.2)
    end = bar.points[1] + np.array([0.0, -0.038])
    return {
        'barbell perpendicular at its end': (bar, _plan(bar, end, (0, 1), (0.0, 1.0))),
        'barbell end, oblique': (bar, _plan(bar, end, (0, 1), (0.15, 1.6))),
        'thin rectangle spun ~21.7 rad': (thin, _plan(thin, (0.095, -0.005), (0, 1),
                                                      (0.0, 3.23))),
        'thin rectangle, slow': (thin, _plan(thin, (0.06, -0.005), (0, 1), (0.1, 1.0))),
    }


CASES = _cases()
MODELS = {'mixed': ErrorModel(0.05, 0.03, 0.02), 'wide': ErrorModel(0.1, 0.05, 0.05),
          'direction': ErrorModel(0.0, 0.0, 0.05)}
END = 'barbell perpendicular at its end'
RUNS = [(END, 'mixed'), (END, 'wide'), (END, 'direction'), ('barbell end, oblique', 'wide'),
        ('thin rectangle spun ~21.7 rad', 'wide'), ('thin rectangle, slow', 'mixed')]


@pytest.mark.parametrize('name,model', RUNS)
@pytest.mark.slow
def test_monte_carlo_never_exceeds_the_bounds(name, model):
    obj, plan = CASES[name]
    model = MODELS[model]
    b = planar_error_bounds(obj, STRIKER, plan, model)
    mc = planar_monte_carlo(obj, STRIKER, plan, model, n=500, seed=len(name))
    pos = np.hypot(mc[:, 0] - plan.goal.x, mc[:, 1] - plan.goal.y)
    ang = np.abs(np.remainder(mc[:, 2] - plan.goal.theta + math.pi, 2.0 * math.pi) - math.pi)
    dist = np.hypot(mc[:, 0] - START.x, mc[:, 1] - START.y)
    rot = mc[:, 2] - START.theta
    assert pos.max() <= b.position and ang.max() <= b.angle
    assert b.distance_range[0] <= dist.min() and dist.max() <= b.distance_range[1]
    assert b.rotation_range[0] <= rot.min() and rot.max() <= b.rotation_range[1]
    # Tight: Monte Carlo comes close to the bound (500 draws in a 3-D box).
    assert pos.max() > 0.7 * b.position
    assert ang.max() > 0.7 * b.angle
    # The rest region along × across the path holds every sample.
    h = math.atan2(plan.goal.y - START.y, plan.goal.x - START.x)
    along = (mc[:, 0] - plan.goal.x) * math.cos(h) + (mc[:, 1] - plan.goal.y) * math.sin(h)
    across = (mc[:, 1] - plan.goal.y) * math.cos(h) - (mc[:, 0] - plan.goal.x) * math.sin(h)
    assert b.along[0] <= along.min() and along.max() <= b.along[1]
    assert b.across[0] <= across.min() and across.max() <= b.across[1]


@pytest.mark.slow
def test_a_rotation_that_can_wrap_bounds_the_angle_by_pi():
    # The spread of the rotation over the wide box holds the antipode of the goal's: the
    # wrapped angle error reaches π (the old bound said 2.54 rad, Monte Carlo 3.135).
    obj, plan = CASES['thin rectangle spun ~21.7 rad']
    assert plan.rotation == pytest.approx(21.7, abs=0.3)
    b = planar_error_bounds(obj, STRIKER, plan, MODELS['wide'])
    g = plan.goal.theta - START.theta
    lo, hi = b.rotation_range
    j = math.ceil((lo - g - math.pi) / (2.0 * math.pi))
    assert g + math.pi + 2.0 * math.pi * j <= hi
    assert b.angle == math.pi
    # Where the spread stays short of the antipodes, the bound is not π.
    narrow = planar_error_bounds(obj, STRIKER, plan, ErrorModel(0.01, 0.005, 0.005))
    assert narrow.angle < 1.0 and narrow.rotation_range[1] - narrow.rotation_range[0] < math.pi
