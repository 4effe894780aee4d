import math

from impulse_ros.mechanics import (
    error_bounds,
    ErrorModel,
    execute_strikes,
    impact,
    InfeasibleStrike,
    monte_carlo,
    performability,
    plan_strike,
    plan_strikes,
    Pose2D,
    Striker,
    wrap_angle,
)
import numpy as np
import pytest


def execute(obj, striker, start, plans):
    assert all(p.strike.speed <= striker.max_speed * (1 + 1e-9) for p in plans)
    return execute_strikes(obj, striker, start, plans)[-1][1]


def test_single_strike_reaches_goal(obj, striker):
    start, goal = Pose2D(0.1, -0.2, 0.3), Pose2D(0.5, 0.1, 0.9)
    p = plan_strike(obj, striker, start, goal)
    end = execute(obj, striker, start, [p])
    assert end.distance_to(goal) < 1e-9 and end.angle_error(goal) < 1e-9


def test_branch_is_least_energy_feasible(puck, striker):
    start, goal = Pose2D(0, 0, 0), Pose2D(0.8, 0, 3.0)
    p = plan_strike(puck, striker, start, goal)
    assert p.branch in (0, -1)
    for k in range(-2, 3):
        alpha = 3.0 + 2 * math.pi * k
        try:
            q = plan_strike(puck, striker, start, goal, rotation=alpha)
        except InfeasibleStrike:
            continue
        assert p.energy <= q.energy + 1e-15
    # Near ±π the other spin direction can be cheaper; both reach the goal mod 2π.
    assert abs(wrap_angle(p.rotation - 3.0)) < 1e-12


def test_cone_infeasible_goal_needs_and_gets_two_strikes(obj, striker):
    start, goal = Pose2D(0, 0, 0), Pose2D(0.01, 0.0, 2.5)
    with pytest.raises(InfeasibleStrike):
        plan_strike(obj, striker, start, goal)
    plans = plan_strikes(obj, striker, start, goal)
    assert len(plans) == 2
    end = execute(obj, striker, start, plans)
    assert end.distance_to(goal) < 1e-9 and end.angle_error(goal) < 1e-9


@pytest.mark.parametrize(
    'goal', [Pose2D(0, 0, math.pi), Pose2D(0, 0, -0.3), Pose2D(0.002, 0.001, 3.1)]
)
def test_pure_rotation_goals_take_two_strikes(puck, striker, goal):
    plans = plan_strikes(puck, striker, Pose2D(0, 0, 0), goal)
    assert len(plans) == 2
    end = execute(puck, striker, Pose2D(0, 0, 0), plans)
    assert end.distance_to(goal) < 1e-9 and end.angle_error(goal) < 1e-9


def test_far_goal_is_split_under_the_speed_limit(puck):
    slow = Striker(0.3, 0.5, max_speed=1.0)
    start, goal = Pose2D(0, 0, 0), Pose2D(1.5, 0.0, 0.2)
    with pytest.raises(InfeasibleStrike, match='max_speed'):
        plan_strike(puck, slow, start, goal)
    plans = plan_strikes(puck, slow, start, goal)
    assert len(plans) >= 2
    end = execute(puck, slow, start, plans)
    assert end.distance_to(goal) < 1e-9 and end.angle_error(goal) < 1e-9
    with pytest.raises(InfeasibleStrike, match='strikes'):
        plan_strikes(puck, slow, start, Pose2D(100.0, 0.0, 0.0), max_strikes=3)


def test_final_approach_strike_is_short(puck, striker):
    start, goal = Pose2D(0, 0, 0), Pose2D(0.8, 0.3, 1.0)
    plans = plan_strikes(puck, striker, start, goal, final_distance=0.05)
    assert len(plans) == 2 and plans[-1].distance == pytest.approx(0.05)
    end = execute(puck, striker, start, plans)
    assert end.distance_to(goal) < 1e-9 and end.angle_error(goal) < 1e-9


MODELS = [
    ErrorModel(0.1, 0.0, 0.0),
    ErrorModel(0.0, 0.05, 0.0),
    ErrorModel(0.0, 0.0, 0.05),
    ErrorModel(0.08, 0.03, 0.04),
]


@pytest.mark.parametrize('model', MODELS, ids=['mu', 'speed', 'direction', 'all'])
def test_error_bounds_contain_monte_carlo(obj, striker, model):
    start, goal = Pose2D(0, 0, 0), Pose2D(0.4, 0.2, 1.2)
    p = plan_strike(obj, striker, start, goal)
    b = error_bounds(obj, striker, p, model)
    mc = monte_carlo(obj, striker, p, model, n=400, seed=3)
    pos = np.hypot(mc[:, 0] - goal.x, mc[:, 1] - goal.y)
    ang = np.abs(mc[:, 2] - p.rotation)
    assert pos.max() <= b.position * (1 + 1e-9) + 1e-12
    assert ang.max() <= b.angle * (1 + 1e-9) + 1e-12
    assert pos.max() >= 0.6 * b.position  # and they are not loose
    d = np.hypot(mc[:, 0], mc[:, 1])
    assert b.distance_range[0] - 1e-12 <= d.min() and d.max() <= b.distance_range[1] + 1e-12
    # The rest region (along × across the path) holds every sample, and tightly.
    h = math.atan2(goal.y - start.y, goal.x - start.x)
    along = (mc[:, 0] - goal.x) * math.cos(h) + (mc[:, 1] - goal.y) * math.sin(h)
    across = (mc[:, 1] - goal.y) * math.cos(h) - (mc[:, 0] - goal.x) * math.sin(h)
    assert b.along[0] - 1e-12 <= along.min() and along.max() <= b.along[1] + 1e-12
    assert b.across[0] - 1e-12 <= across.min() and across.max() <= b.across[1] + 1e-12
    assert np.ptp(along) >= 0.6 * np.ptp(b.along) and np.ptp(across) >= 0.6 * np.ptp(b.across)


def dense_sweep(obj, striker, p, model, n=20001):
    """Return (position, angle) errors' maxima over n direction offsets, strike by strike."""
    box = model.box()
    ks = box.scale_range
    goal = (p.distance * math.cos(p.heading), p.distance * math.sin(p.heading))
    pos = ang = 0.0
    regimes = set()
    for delta in np.linspace(-box.direction_error, box.direction_error, n):
        v = (math.cos(delta) * p.strike.velocity[0] - math.sin(delta) * p.strike.velocity[1],
             math.sin(delta) * p.strike.velocity[0] + math.cos(delta) * p.strike.velocity[1])
        try:
            hit = impact(obj, striker, (p.start.x, p.start.y), p.strike.contact, v, 1e-6)
        except ValueError:            # the striker misses: nothing moves
            dx = dy = th = 0.0
            regimes.add('miss')
        else:
            d, th = obj.slide(hit.speed, hit.omega)
            dx, dy = d * math.cos(hit.heading), d * math.sin(hit.heading)
            regimes.add(hit.sticking)
        for k in ks:
            pos = max(pos, math.hypot(k * dx - goal[0], k * dy - goal[1]))
            ang = max(ang, abs(k * th - p.rotation))
    return pos, ang, regimes


@pytest.mark.parametrize('goal, model, regimes', [
    (Pose2D(0.4, 0.2, 1.2), ErrorModel(0.08, 0.03, 0.04), {True}),
    (Pose2D(0.3, -0.1, 3.0), ErrorModel(0.0, 0.02, 0.3), {True, False}),    # near the cone's edge
    (Pose2D(0.3, -0.1, 2.5), ErrorModel(0.02, 0.0, 1.0), {True, False, 'miss'}),
    (Pose2D(0.3, 0.0, 0.0), ErrorModel(0.0, 0.0, 1.0), {True, False}),   # the angle's: inside
], ids=['inside', 'stick-slip', 'miss', 'interior'])
def test_error_bounds_are_the_maxima_of_a_dense_sweep(puck, striker, goal, model, regimes):
    # An independent sweep of 20001 offsets, each struck through the checked impact: the
    # bounds lie on its maxima (the sweep's resolution aside), across the regime switches,
    # and where a maximum lies between the analysis's own 81 offsets.
    p = plan_strike(puck, striker, Pose2D(0, 0, 0), goal)
    b = error_bounds(puck, striker, p, model)
    pos, ang, seen = dense_sweep(puck, striker, p, model)
    assert seen == regimes
    assert pos * (1 - 1e-12) <= b.position <= pos * (1 + 1e-6)
    assert ang * (1 - 1e-12) <= b.angle <= ang * (1 + 1e-6)


def test_error_bounds_are_the_maxima_of_a_dense_sweep_on_random_strikes(obj, striker):
    # Random strikes and models (each object's own draw): the same, at 4001 offsets.
    rng = np.random.default_rng(7)
    for _ in range(4):
        d, h, turn = rng.uniform(0.05, 0.6), rng.uniform(-math.pi, math.pi), rng.uniform(-2, 2)
        model = ErrorModel(rng.uniform(0, 0.1), rng.uniform(0, 0.05), 10 ** rng.uniform(-3, 0))
        try:
            p = plan_strike(obj, striker, Pose2D(0, 0, 0),
                            Pose2D(d * math.cos(h), d * math.sin(h), turn))
        except InfeasibleStrike:
            continue
        b = error_bounds(obj, striker, p, model)
        pos, ang, _ = dense_sweep(obj, striker, p, model, n=4001)
        assert pos * (1 - 1e-12) <= b.position <= pos * (1 + 1e-5), model
        assert ang * (1 - 1e-12) <= b.angle <= ang * (1 + 1e-5), model


def test_friction_bound_is_exact_scaling(puck, striker):
    p = plan_strike(puck, striker, Pose2D(0, 0, 0), Pose2D(0.5, 0, 0.5))
    b = error_bounds(puck, striker, p, ErrorModel(friction_spread=0.2))
    assert b.distance_range == pytest.approx((0.5 / 1.2, 0.5 / 0.8), rel=1e-9)
    assert b.rotation_range == pytest.approx((0.5 / 1.2, 0.5 / 0.8), rel=1e-9)


def test_errors_scale_with_energy(puck, striker):
    model = ErrorModel(0.05, 0.02, 0.02)
    near = error_bounds(
        puck, striker, plan_strike(puck, striker, Pose2D(0, 0, 0), Pose2D(0.1, 0, 0.1)), model
    )
    far = error_bounds(
        puck, striker, plan_strike(puck, striker, Pose2D(0, 0, 0), Pose2D(1.0, 0, 1.0)), model
    )
    assert far.position == pytest.approx(10 * near.position, rel=1e-6)


def test_performability_verdicts(puck, striker):
    start = Pose2D(0, 0, 0)
    model = ErrorModel(0.05, 0.02, 0.01)
    p = plan_strike(puck, striker, start, Pose2D(0.5, 0, 0.3))
    assert (
        performability(puck, striker, p, model, position_tolerance=0.5, angle_tolerance=1.0).single
        == 'yes'
    )
    v = performability(puck, striker, p, model, position_tolerance=1e-3, angle_tolerance=1e-3)
    assert v.single == 'maybe' and v.multi == 'yes' and v.strikes_bound >= 2
    assert (
        performability(
            puck,
            striker,
            None,
            model,
            position_tolerance=1e-3,
            angle_tolerance=1e-3,
            infeasible_reason='cone',
        ).single
        == 'no'
    )
    # No single strike, but the two-strike plan: error-free that is "yes" in exactly two (§5.4).
    goal = Pose2D(0.01, 0, 2.5)
    seq = plan_strikes(puck, striker, start, goal)
    v = performability(
        puck,
        striker,
        None,
        ErrorModel(),
        position_tolerance=1e-3,
        angle_tolerance=1e-3,
        infeasible_reason='cone',
        sequence=seq,
    )
    assert (v.single, v.multi, v.strikes_bound) == ('no', 'yes', 2)
    v = performability(
        puck,
        striker,
        None,
        model,
        position_tolerance=1e-3,
        angle_tolerance=1e-3,
        infeasible_reason='cone',
        sequence=seq,
    )
    assert v.single == 'no' and v.multi == 'yes' and v.strikes_bound > 2
    assert (
        performability(
            puck,
            striker,
            p,
            ErrorModel(0.9, 0.5, 0.5),
            position_tolerance=1e-3,
            angle_tolerance=1e-3,
        ).multi
        == 'maybe'
    )


def test_error_model_validation():
    with pytest.raises(ValueError, match='friction_spread'):
        ErrorModel(friction_spread=1.0)
    with pytest.raises(ValueError, match='direction_error'):
        ErrorModel(direction_error=float('nan'))


def test_direction_error_past_the_normal_is_a_miss(puck, striker):
    # The striker velocity is 0.14 rad off the normal here: turned by up to 1.49 rad it can stop
    # approaching, and the bound must cover the miss (the object stays 0.5 m short).
    p = plan_strike(puck, striker, Pose2D(0, 0, 0), Pose2D(0.5, 0.0, 0.8))
    model = ErrorModel(direction_error=1.49)
    b = error_bounds(puck, striker, p, model)
    assert b.position >= 0.5 - 1e-12
    mc = monte_carlo(puck, striker, p, model, n=200, seed=0)
    assert np.hypot(mc[:, 0] - 0.5, mc[:, 1]).max() <= b.position * (1 + 1e-9)
