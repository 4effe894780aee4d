"""GoalPlan: a plan whose report (the first strike's bounds, the verdict) may come later."""
import threading

from impulse_ros.mechanics import ErrorModel, Pose2D, SlidingObject, Striker
from impulse_ros.mechanics.errors import error_bounds
from impulse_ros.mechanics.planning import GoalPlan, plan_goal
from impulse_ros.mechanics.verdict import performability

PUCK = SlidingObject(0.17, 0.038, support='ring')
MODEL = ErrorModel(0.02, 0.01, 0.004)
TOL = {'position_tolerance': 0.005, 'angle_tolerance': 0.05}


def _plan(goal=Pose2D(0.3, 0.1, 0.5)):
    return plan_goal(PUCK, Striker(), Pose2D(0.0, 0.0, 0.0), goal, MODEL, max_strikes=4, **TOL)


def test_plan_goal_defers_its_report_and_computes_it_once():
    plan = _plan()
    assert not plan.reported and len(plan.strikes) == 2   # the error bound asks an approach
    verdict, bounds = plan.verdict, plan.bounds
    assert plan.reported and plan.verdict is verdict and plan.bounds is bounds
    assert plan.resolve() is plan and plan.verdict is verdict


def test_the_deferred_report_is_the_one_computed_at_once():
    plan = _plan()
    single = plan.single_strike
    assert plan.bounds == error_bounds(PUCK, Striker(), plan.strikes[0], MODEL)
    assert plan.verdict == performability(
        PUCK, Striker(), single, MODEL, bounds=error_bounds(PUCK, Striker(), single, MODEL),
        sequence=plan.strikes, **TOL)


def test_threads_racing_for_the_report_all_see_the_same_whole_one():
    plan, seen = _plan(), []
    threads = [threading.Thread(target=lambda: seen.append((plan.bounds, plan.verdict)))
               for _ in range(4)]
    for th in threads:
        th.start()
    for th in threads:
        th.join()
    assert len(seen) == 4 and all(s == (plan.bounds, plan.verdict) for s in seen)


def test_a_plan_given_its_report_is_reported():
    plan = GoalPlan([], None, 'nothing to do', None, 'verdict', mode='direct')
    assert plan.reported and plan.verdict == 'verdict' and plan.bounds is None
    assert 'reported' in repr(plan)
