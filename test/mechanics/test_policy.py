"""
The strike bound as it is used: closed loop, re-planning after every strike (issue 8).

Each run re-plans with plan_goal from the actual rest pose and executes the first
strike with errors drawn by monte_carlo (ErrorModel.sample); the verdict of the
first plan must bound every run.
"""

import math

from impulse_ros.mechanics import (
    ErrorModel,
    monte_carlo,
    plan_goal,
    plan_strike,
    Pose2D,
    SlidingObject,
    Striker,
)
import numpy as np
import pytest

PUCK = SlidingObject(0.17, 0.038, support='ring', friction=0.25)
STRIKER = Striker(0.3, 0.5, 3.0)
START = Pose2D(0.0, 0.0, 0.0)


def closed_loop(goal, model, tol_p, tol_a, runs, seed, limit=60):
    """Strike counts of ``runs`` re-planned runs, and the first plan's verdict."""
    first = plan_goal(
        PUCK, STRIKER, START, goal, model, position_tolerance=tol_p, angle_tolerance=tol_a,
        max_strikes=limit,
    )
    counts = []
    for run in range(runs):
        pose, n, gp = START, 0, first
        while n < limit:
            if n:
                gp = plan_goal(
                    PUCK, STRIKER, pose, goal, model, position_tolerance=tol_p,
                    angle_tolerance=tol_a, max_strikes=limit,
                )
            row = monte_carlo(PUCK, STRIKER, gp.strikes[0], model, n=1, seed=seed + 997 * run + n)
            pose, n = Pose2D(*row[0]), n + 1
            if pose.distance_to(goal) <= tol_p and pose.angle_error(goal) <= tol_a:
                break
        else:
            n = limit + 1  # never reached: certainly above any bound
        counts.append(n)
    return first.verdict, np.array(counts)


CASES = [
    # The goals: README goal (bound 3 failed in 14 of 60 runs), and 3 mm / 0.02 rad.
    (Pose2D(0.02, 0.0, 1.6), ErrorModel(0.05, 0.02, 0.02), 0.005, 0.05, 60),
    (Pose2D(0.4, -0.2, -1.0), ErrorModel(0.05, 0.02, 0.02), 0.003, 0.02, 50),
    (Pose2D(0.0, 0.0, 1.5), ErrorModel(0.05, 0.02, 0.02), 0.005, 0.05, 40),  # pure rotation
    (Pose2D(0.3, 0.1, 0.5), ErrorModel(0.02, 0.01, 0.01), 0.005, 0.05, 50),
]


@pytest.mark.parametrize(
    'goal, model, tol_p, tol_a, runs', CASES, ids=['readme', 'issue-3mm', 'spin', 'small']
)
def test_bound_holds_closed_loop(goal, model, tol_p, tol_a, runs):
    verdict, counts = closed_loop(goal, model, tol_p, tol_a, runs, seed=11)
    assert verdict.multi == 'yes' and verdict.strikes_bound >= 1
    assert counts.max() <= verdict.strikes_bound, (counts.max(), verdict.strikes_bound)


def test_small_errors_loose_tolerance_is_yes():
    model = ErrorModel(0.01, 0.005, 0.005)
    gp = plan_goal(
        PUCK, STRIKER, START, Pose2D(0.3, 0.1, 0.5), model, position_tolerance=0.01,
        angle_tolerance=0.1, max_strikes=8,
    )
    assert (gp.verdict.single, gp.verdict.multi, gp.verdict.strikes_bound) == ('yes', 'yes', 1)
    # Tighter tolerance: one strike is 'maybe (a)', several strikes a useful bound.
    gp = plan_goal(
        PUCK, STRIKER, START, Pose2D(0.3, 0.1, 0.5), model, position_tolerance=0.003,
        angle_tolerance=0.03, max_strikes=8,
    )
    assert gp.verdict.single == 'maybe' and gp.verdict.single_case == 'a'
    assert gp.verdict.reason.startswith('maybe (a)')
    assert gp.verdict.multi == 'yes' and 2 <= gp.verdict.strikes_bound <= 6


def test_error_free_two_strike_goal_is_exactly_two():
    gp = plan_goal(
        PUCK, STRIKER, START, Pose2D(0.01, 0.0, 2.5), ErrorModel(), position_tolerance=1e-3,
        angle_tolerance=1e-3, max_strikes=8,
    )
    assert (gp.verdict.single, gp.verdict.multi, gp.verdict.strikes_bound) == ('no', 'yes', 2)


def test_errors_that_do_not_contract_are_maybe():
    gp = plan_goal(
        PUCK, STRIKER, START, Pose2D(0.3, 0.0, 0.2), ErrorModel(0.9, 0.5, 0.5),
        position_tolerance=1e-3, angle_tolerance=1e-3, max_strikes=8,
    )
    assert gp.verdict.multi == 'maybe' and gp.verdict.strikes_bound == 0


@pytest.mark.slow
def test_normal_errors_are_eventually_with_mean_and_p99():
    model = ErrorModel(0.015, 0.007, 0.007, distribution='normal')
    verdict, counts = closed_loop(Pose2D(0.02, 0.0, 1.6), model, 0.005, 0.05, 40, seed=5)
    assert verdict.multi == 'eventually' and verdict.strikes_bound == 0
    assert verdict.single == 'no'
    assert 1.0 <= verdict.expected_strikes <= verdict.strikes_p99 <= 60
    # Both are upper bounds: the sampled mean and 99th percentile stay below them.
    assert counts.mean() <= verdict.expected_strikes
    assert np.percentile(counts, 99) <= verdict.strikes_p99


def test_single_strike_maybe_b_when_the_needed_speed_straddles_the_limit():
    goal = Pose2D(0.6, 0.0, 0.3)
    speed = plan_strike(PUCK, STRIKER, START, goal).strike.speed
    model = ErrorModel(0.1, 0.0, 0.0)
    # Feasible at μ̂ but not at μ̂(1 + f): (b), however loose the tolerance.
    tight = Striker(0.3, 0.5, speed * 1.01)
    gp = plan_goal(PUCK, tight, START, goal, model, position_tolerance=1.0, angle_tolerance=3.0,
                   max_strikes=4)
    assert (gp.verdict.single, gp.verdict.single_case) == ('maybe', 'b')
    assert 'straddles' in gp.verdict.reason
    # Infeasible at μ̂ but feasible at μ̂(1 − f): (b), not 'no'.
    short = Striker(0.3, 0.5, speed * 0.99)
    gp = plan_goal(PUCK, short, START, goal, model, position_tolerance=1.0, angle_tolerance=3.0,
                   max_strikes=4)
    assert gp.single_strike is None
    assert (gp.verdict.single, gp.verdict.single_case) == ('maybe', 'b')
    # Far beyond: 'no'.
    gp = plan_goal(PUCK, Striker(0.3, 0.5, speed * 0.5), START, goal, model,
                   position_tolerance=1.0, angle_tolerance=3.0, max_strikes=8)
    assert gp.verdict.single == 'no'


def test_error_model_draws_from_its_distribution():
    rng = np.random.default_rng(0)
    uni = np.array([ErrorModel(0.1, 0.05, 0.02).sample(rng) for _ in range(4000)])
    assert np.all(np.abs(uni[:, 0] - 1) <= 0.1) and np.all(np.abs(uni[:, 2]) <= 0.02)
    assert np.std(uni[:, 1]) == pytest.approx(0.05 / math.sqrt(3), rel=0.05)
    nor = np.array([ErrorModel(0.1, 0.05, 0.02, 'normal').sample(rng) for _ in range(4000)])
    assert np.std(nor[:, 0]) == pytest.approx(0.1, rel=0.05)
    assert np.std(nor[:, 1]) == pytest.approx(0.05, rel=0.05)
    assert np.std(nor[:, 2]) == pytest.approx(0.02, rel=0.05)
    assert np.max(np.abs(nor[:, 2])) > 0.02 * 2.5  # unbounded: beyond any half-width
    assert ErrorModel(0.1, 0.05, 0.02, 'normal').box().friction_spread == pytest.approx(0.3)


def test_policy_speed_constant_follows_the_surface_friction():
    # Ratios are scale-free, but the strike speed per √size goes as √μ: the cache must not
    # hand one surface's constant to another (a learnt μ is a new surface).
    from impulse_ros.mechanics.policy import policy_constants
    model = ErrorModel(0.05, 0.02, 0.01)
    a = policy_constants(PUCK, STRIKER, model)
    b = policy_constants(PUCK.with_friction(0.4), STRIKER, model)
    assert b.speed_per_root == pytest.approx(a.speed_per_root * math.sqrt(0.4 / 0.25), rel=1e-6)
    assert b.p_sup == pytest.approx(a.p_sup, rel=1e-6)
