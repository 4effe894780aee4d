"""Planning for either kind of object (impulse_ros.mechanics.shapes), on a puck, barbell, box."""
import math

from impulse_ros.mechanics import ErrorModel, InfeasibleStrike, PlanarObject, Pose2D
from impulse_ros.mechanics import policy, shapes, Strike, Striker
import numpy as np
import pytest

BOX = [(-0.06, -0.02), (0.06, -0.02), (0.06, 0.02), (-0.06, 0.02)]
START = Pose2D(0.1, -0.1, 0.4)
POS_TOL, ANG_TOL = 0.01, 0.1
#: Goals per kind: one a single strike reaches and one that needs two (for the planar kinds).
GOALS = {
    'puck': [Pose2D(0.4, 0.1, 1.2), Pose2D(-0.2, 0.3, -0.5)],
    'barbell': [Pose2D(0.15, -0.05, 0.4)],
    'box': [Pose2D(0.4, 0.1, 1.2), Pose2D(-0.2, 0.3, -0.5)],
}
CASES = [(kind, k) for kind, goals in GOALS.items() for k in range(len(goals))]
NOISY = ErrorModel(friction_spread=0.1, speed_error=0.05, direction_error=0.02)

_OBJECTS, _PLANS = {}, {}


@pytest.fixture(scope='module')
def objects(puck):
    """Return the objects by kind, built once."""
    if not _OBJECTS:
        _OBJECTS['puck'] = puck
        _OBJECTS['barbell'] = PlanarObject.barbell(0.2, 0.12, 0.3, end_radius=0.02)
        _OBJECTS['box'] = PlanarObject.polygon(BOX, 0.2)
    return _OBJECTS


@pytest.fixture(scope='module', params=CASES, ids=[f'{k}-{i}' for k, i in CASES])
def case(request, objects, striker):
    """Return (object, goal, GoalPlan) for one case, planned once with the exact model."""
    kind, k = request.param
    if request.param not in _PLANS:
        _PLANS[request.param] = shapes.plan_goal_for(
            objects[kind], striker, START, GOALS[kind][k], ErrorModel(),
            position_tolerance=POS_TOL, angle_tolerance=ANG_TOL, max_strikes=3)
    return objects[kind], GOALS[kind][k], _PLANS[request.param]


def _first(kind, objects, striker):
    """Return (object, first strike plan) of the first goal of ``kind``."""
    obj = objects[kind]
    key = (kind, 0)
    if key not in _PLANS:
        _PLANS[key] = shapes.plan_goal_for(
            obj, striker, START, GOALS[kind][0], ErrorModel(),
            position_tolerance=POS_TOL, angle_tolerance=ANG_TOL, max_strikes=3)
    return obj, _PLANS[key].strikes[0]


def _angle_diff(a, b):
    return abs(math.remainder(a - b, 2.0 * math.pi))


# -- plans and their execution -----------------------------------------------------------------
def test_a_plan_executed_with_the_nominal_models_lands_within_the_tolerance(case, striker):
    obj, goal, plan = case
    assert 1 <= len(plan.strikes) <= 3
    rests = shapes.execute_for(obj, striker, START, plan.strikes)
    assert len(rests) == len(plan.strikes)
    final = rests[-1]
    assert math.hypot(final.x - goal.x, final.y - goal.y) <= POS_TOL
    assert _angle_diff(final.theta, goal.theta) <= ANG_TOL


def test_every_strike_of_a_plan_rests_where_it_predicts(case, striker):
    obj, goal, plan = case
    rests = shapes.execute_for(obj, striker, START, plan.strikes)
    pose = START
    for p, rest in zip(plan.strikes, rests):
        # Each strike starts where the previous one came to rest and lands on its prediction.
        assert (p.start.x, p.start.y, p.start.theta) == pytest.approx(
            (pose.x, pose.y, pose.theta), abs=1e-9)
        assert (rest.x, rest.y, rest.theta) == pytest.approx(
            (p.goal.x, p.goal.y, p.goal.theta), abs=1e-8)
        pose = rest


def test_the_plans_the_kinds_need_single_or_chained(case):
    obj, goal, plan = case
    if isinstance(obj, PlanarObject) and obj.kind == 'barbell':
        # A barbell's single strikes reach only a thin slab of poses: this goal needs two.
        assert plan.single_strike is None and plan.single_strike_reason
        assert len(plan.strikes) == 2
    else:
        assert plan.single_strike is plan.strikes[0]
        assert plan.single_strike_reason == ''
        assert len(plan.strikes) == 1


def test_a_single_strike_plan_is_refused_for_a_too_strong_strike(objects, striker):
    weak = Striker(striker.friction, striker.restitution, max_speed=0.05)
    for kind in ('puck', 'box'):
        with pytest.raises(InfeasibleStrike):
            shapes.plan_goal_for(objects[kind], weak, START, Pose2D(1.5, 0.0, 0.4),
                                 ErrorModel(), position_tolerance=POS_TOL,
                                 angle_tolerance=ANG_TOL, max_strikes=1)


# -- one strike ----------------------------------------------------------------------------------
def test_strike_outcome_agrees_with_execute_for(case, striker):
    obj, goal, plan = case
    p = plan.strikes[0]
    rest = shapes.execute_for(obj, striker, p.start, [p])[0]
    dist, rot, heading, duration = shapes.strike_outcome(obj, striker, p.start, p.strike, 1e-6)
    dx, dy = rest.x - p.start.x, rest.y - p.start.y
    # strike_outcome strikes at the boundary point nearest the contact: equal to ~1e-12.
    assert dist == pytest.approx(math.hypot(dx, dy), abs=1e-9)
    assert rot == pytest.approx(rest.theta - p.start.theta, abs=1e-9)
    assert _angle_diff(heading, math.atan2(dy, dx)) < 1e-9
    assert duration == pytest.approx(p.duration, rel=1e-9)
    assert dist > 0.01 and duration > 0.0


@pytest.mark.parametrize('kind', ['puck', 'box'])
def test_strike_outcome_snaps_a_contact_within_the_tolerance(kind, objects, striker):
    obj, p = _first(kind, objects, striker)
    exact = shapes.strike_outcome(obj, striker, p.start, p.strike, 1e-6)
    # Moved 0.5 mm out along the approach (against the inward normal): the same boundary point.
    c, h = p.strike.contact, p.strike.heading
    near = Strike((c[0] - 5e-4 * math.cos(h), c[1] - 5e-4 * math.sin(h)), h, p.strike.velocity)
    assert shapes.strike_outcome(obj, striker, p.start, near, 1e-3) == pytest.approx(
        exact, abs=1e-9)
    with pytest.raises(ValueError, match='off the boundary'):
        shapes.strike_outcome(obj, striker, p.start, near, 1e-4)


# -- predicted paths -----------------------------------------------------------------------------
def test_body_twist_is_the_world_velocity_in_the_start_frame(case):
    obj, goal, plan = case
    for p in plan.strikes:
        vx, vy, om = shapes.body_twist(p)
        c, s = math.cos(p.start.theta), math.sin(p.start.theta)
        wx, wy = c * vx - s * vy, s * vx + c * vy
        assert (wx, wy) == pytest.approx(
            (p.v0 * math.cos(p.heading), p.v0 * math.sin(p.heading)), abs=1e-12)
        assert om == p.omega0
        # Slid from the start pose, that twist rests on the plan's prediction.
        r = obj.slide_twist(vx, vy, om)
        assert (p.start.x + c * r.x - s * r.y, p.start.y + s * r.x + c * r.y,
                p.start.theta + r.theta) == pytest.approx(
                    (p.goal.x, p.goal.y, p.goal.theta), abs=1e-8)


def test_progress_trajectory_is_non_decreasing_and_ends_at_the_chord(case):
    obj, goal, plan = case
    for p in plan.strikes:
        tr = shapes.progress_trajectory(obj, p, n=150)
        chord = math.hypot(p.goal.x - p.start.x, p.goal.y - p.start.y)
        assert tr.x[0] == pytest.approx(0.0, abs=1e-15)
        assert np.all(np.diff(tr.x) >= 0.0)
        assert tr.x[-1] == pytest.approx(chord, abs=1e-9)
        assert np.all(tr.x <= chord + 1e-9)
        assert tr.theta[-1] == pytest.approx(p.goal.theta - p.start.theta, abs=1e-8)
        assert tr.t[0] == 0.0 and tr.t[-1] == pytest.approx(p.duration, rel=1e-9)
        assert np.all(np.diff(tr.t) > 0.0)
        np.testing.assert_array_equal(tr.y, 0.0)


def test_world_path_runs_from_the_start_to_the_predicted_rest(case):
    obj, goal, plan = case
    for p in plan.strikes:
        t, x, y, th = shapes.world_path(obj, p, n=50)
        assert len(t) == len(x) == len(y) == len(th) >= 50
        start, rest = (p.start.x, p.start.y, p.start.theta), (p.goal.x, p.goal.y, p.goal.theta)
        assert (x[0], y[0], th[0]) == pytest.approx(start, abs=1e-12)
        assert (x[-1], y[-1], th[-1]) == pytest.approx(rest, abs=1e-8)
        assert t[-1] == pytest.approx(p.duration, rel=1e-9)
        # The path leaves the start along the plan's heading.
        k = 3
        assert _angle_diff(math.atan2(y[k] - y[0], x[k] - x[0]), p.heading) < 0.05


# -- error analysis ------------------------------------------------------------------------------
@pytest.mark.parametrize('kind', ['puck', 'box'])
def test_without_errors_the_bounds_are_zero_and_the_samples_land_on_the_plan(
        kind, objects, striker):
    obj, p = _first(kind, objects, striker)
    b = shapes.error_bounds_for(obj, striker, p, ErrorModel())
    assert b.position == pytest.approx(0.0, abs=1e-9)
    assert b.angle == pytest.approx(0.0, abs=1e-9)
    assert b.proved is (kind == 'puck')
    rests = shapes.monte_carlo_for(obj, striker, p, ErrorModel(), n=5, seed=1)
    assert rests.shape == (5, 3)
    np.testing.assert_allclose(rests, np.tile((p.goal.x, p.goal.y, p.goal.theta), (5, 1)),
                               atol=1e-8)


@pytest.mark.parametrize('kind, n', [('puck', 300), ('box', 60)])
def test_monte_carlo_samples_lie_within_the_error_bounds(kind, n, objects, striker):
    obj, p = _first(kind, objects, striker)
    b = shapes.error_bounds_for(obj, striker, p, NOISY)
    rests = shapes.monte_carlo_for(obj, striker, p, NOISY, n=n, seed=3)
    assert rests.shape == (n, 3)
    pos = np.hypot(rests[:, 0] - p.goal.x, rests[:, 1] - p.goal.y)
    ang = np.abs(np.remainder(rests[:, 2] - p.goal.theta + math.pi, 2.0 * math.pi) - math.pi)
    assert np.max(pos) <= b.position * (1.0 + 1e-9)
    assert np.max(ang) <= b.angle * (1.0 + 1e-9)
    # The errors are real and the bounds not vacuous: the samples reach a fair share of them.
    assert np.max(pos) > 0.3 * b.position > 0.0
    assert np.max(ang) > 0.3 * b.angle > 0.0
    d = np.hypot(rests[:, 0] - p.start.x, rests[:, 1] - p.start.y)
    assert b.distance_range[0] - 1e-9 <= np.min(d) and np.max(d) <= b.distance_range[1] + 1e-9


@pytest.mark.parametrize('kind', ['puck', 'box'])
def test_monte_carlo_is_reproducible_per_seed(kind, objects, striker):
    obj, p = _first(kind, objects, striker)
    a = shapes.monte_carlo_for(obj, striker, p, NOISY, n=8, seed=5)
    b = shapes.monte_carlo_for(obj, striker, p, NOISY, n=8, seed=5)
    c = shapes.monte_carlo_for(obj, striker, p, NOISY, n=8, seed=6)
    np.testing.assert_array_equal(a, b)
    assert not np.allclose(a, c)


def test_prepare_plans_builds_the_symmetric_policy_constants_only(objects, striker):
    model = ErrorModel(friction_spread=0.0731, speed_error=0.0313)   # not used elsewhere
    puck = objects['puck']
    assert shapes.prepare_plans(objects['box'], striker, model) is None
    assert shapes.prepare_plans(puck, striker, ErrorModel()) is None   # exact: nothing to do
    prepared = shapes.prepare_plans(puck, striker, model)
    assert prepared == policy.policy_constants(puck, striker, model)
    assert prepared.weights is not None and len(prepared.p_sup) == len(prepared.weights)
