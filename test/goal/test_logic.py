"""The goal state machine on a fake clock: every goal ends, never a strike at a moving puck."""
import math

from impulse_ros import config
from impulse_ros.goal import GoalConfig, GoalLogic, GoalState
from impulse_ros.goal import logic as logic_module
from impulse_ros.goal.logic import REPORT_WAIT
from impulse_ros.mechanics import Pose2D, SlidingObject, Striker
from impulse_ros.mechanics.planning import GoalPlan
from impulse_ros.mechanics.shapes import plan_goal_for
from impulse_ros.virtual_table import AT_ONCE, VirtualTable
import pytest

DEFAULTS = {s.name: s.default for s in config.OBJECT + config.PLANNER + config.SIM}
NOISY = {'sim.pose_noise.position': 5e-4, 'sim.pose_noise.angle': 5e-3, 'sim.pose_dropout': 0.1,
         'sim.pose_outliers': 0.01, 'sim.pose_latency': 0.03}
TABLE = {'surface.friction': 0.32, 'striker.restitution': 0.35, 'striker.friction': 0.42}


class Recorder:
    """A GoalLogic with callbacks that record, and a hand-driven clock."""

    def __init__(self, **cfg):
        self.strikes, self.statuses = [], []
        self.reports = []   #: (state, verdict, bounds) of each status
        self.logic = GoalLogic(SlidingObject(0.17, 0.038, support='ring'), Striker(),
                               GoalConfig(**cfg), self.strikes.append, self._status)

    def _status(self, task):
        self.statuses.append((task.id, task.state, task.reason))
        self.reports.append((task.state, task.verdict, task.bounds))

    def still(self, t0, t1, pose=Pose2D(0.0, 0.0, 0.0), rate=50.0):
        t = t0
        while t < t1:
            self.logic.on_pose(t, pose)
            t += 1.0 / rate
        return t


def test_goal_with_no_pose_fails_after_the_pose_timeout():
    r = Recorder(pose_timeout=1.0)
    task = r.logic.on_goal(0.0, 'a', 0.3, 0.0, 0.0)
    assert task.state is GoalState.PLANNING and 'waiting for the puck pose' in task.reason
    for k in range(1, 19):                  # the planner's 20 Hz timer
        r.logic.tick(0.05 * k)
    assert task.state is GoalState.PLANNING
    r.logic.tick(0.95)
    r.logic.tick(1.05)
    assert task.state is GoalState.FAILED and 'puck/pose' in task.reason and not r.strikes


def test_a_busy_planner_does_not_blame_the_pose_stream():
    r = Recorder(pose_timeout=1.0)
    task = r.logic.on_goal(0.0, 'a', 0.3, 0.0, 0.0)
    r.logic.tick(1.5)                        # the planner itself stalled for 1.5 s ...
    for k in range(1, 20):                   # ... the queued poses get pose_timeout again
        r.logic.tick(1.5 + 0.05 * k)
        assert task.state is GoalState.PLANNING
    r.logic.tick(2.55)
    assert task.state is GoalState.FAILED


def test_pose_stream_falling_silent_mid_slide_fails_the_goal():
    r = Recorder(pose_timeout=0.5, learn=False)
    t = r.still(0.0, 1.5)
    task = r.logic.on_goal(t, 'a', 0.3, 0.0, 0.0)
    assert task.state is GoalState.STRIKING and len(r.strikes) == 1
    for k in range(1, 6):                                 # moving...
        r.logic.on_pose(t + 0.02 * k, Pose2D(0.01 * k, 0.0, 0.0))
    t += 0.08
    assert task.state is GoalState.SLIDING
    for k in range(1, 11):                                # ...and then nothing
        r.logic.tick(t + 0.05 * k)
        assert task.state is GoalState.SLIDING
    for k in range(11, 13):
        r.logic.tick(t + 0.05 * k)
    assert task.state is GoalState.FAILED and 'fell silent' in task.reason


def test_strike_that_moves_nothing_is_reported_and_planned_again():
    r = Recorder(strike_timeout=0.5, max_strikes=2, learn=False)
    t = r.still(0.0, 1.0)
    task = r.logic.on_goal(t, 'a', 0.3, 0.0, 0.0)
    t = r.still(t, t + 2.0)                 # the striker never acts: the puck stays
    reasons = [s[2] for s in r.statuses if s[0] == 'a']
    assert any('moved nothing' in x and 'planner.strike_timeout' in x for x in reasons)
    assert len(r.strikes) == 2               # planned again ...
    t = r.still(t, t + 2.0)
    assert task.state is GoalState.FAILED    # ... until the strikes ran out
    assert 'after 2 strikes' in task.reason


def test_slide_that_never_rests_fails_with_a_bound_from_the_plan():
    r = Recorder(learn=False)
    t = r.still(0.0, 1.0)
    task = r.logic.on_goal(t, 'a', 0.3, 0.0, 0.0)
    bound = task.deadline - task.strike_time
    assert bound > 3 * task.plan.duration
    x = 0.0
    while task.state is not GoalState.FAILED and t < 60.0:
        t += 0.02
        x += 0.005                           # creeping forever (someone pushes it)
        r.logic.on_pose(t, Pose2D(x, 0.0, 0.0))
    assert 'did not come to rest' in task.reason and t <= task.deadline + 0.05
    assert len(r.strikes) == 1


@pytest.mark.parametrize('goal, state, text', [
    ((0.3, 0.0, 7.0), GoalState.STRIKING, ''),
    ((0.3, 0.0, 1e300), GoalState.REJECTED, 'too large to wrap'),
    ((0.3, 0.0, float('nan')), GoalState.REJECTED, 'must be finite'),
    ((5e3, 0.0, 0.0), GoalState.REJECTED, 'outside the workspace'),
])
def test_goals_are_wrapped_or_refused_on_arrival(goal, state, text):
    r = Recorder(learn=False)
    t = r.still(0.0, 1.0)
    task = r.logic.on_goal(t, 'g', *goal)
    assert task.state is state and text in task.reason
    if state is GoalState.STRIKING:
        assert task.goal.theta == pytest.approx(7.0 - 2 * math.pi)
    else:
        assert not r.strikes


def test_a_new_goal_preempts_and_the_old_one_ends():
    r = Recorder(learn=False)
    t = r.still(0.0, 1.0)
    first = r.logic.on_goal(t, 'a', 0.3, 0.0, 0.0)
    second = r.logic.on_goal(t + 0.01, 'b', -0.3, 0.0, 0.0)
    assert first.state is GoalState.PREEMPTED and 'goal b' in first.reason
    assert not second.state.terminal


@pytest.mark.slow
def test_noisy_mismatched_table_every_goal_reached_no_strike_at_a_moving_puck():
    vt = VirtualTable(dict(DEFAULTS), dict(DEFAULTS, **TABLE, **NOISY))
    vt.settle(0.5)
    goals = [(0.4, 0.1, 1.0), (0.0, 0.3, -2.0), (-0.3, -0.2, 0.5), (0.2, -0.4, 3.0),
             (0.25, -0.35, 2.0), (0.0, 0.0, 0.0)]
    outcomes = [vt.run_goal(*g) for g in goals]
    assert all(o.state is GoalState.SUCCEEDED for o in outcomes), [o.reason for o in outcomes]
    assert all(o.position_error <= 0.005 and o.angle_error <= 0.05 for o in outcomes)
    assert vt.refusals == []
    est = vt.logic.estimator.estimate()
    assert est.friction == pytest.approx(0.32, rel=0.03) and est.updates >= len(goals)


def test_planner_stall_strikes_once_per_motion():
    """Regression: commands reach the striker 0.1 s late while still poses keep arriving."""
    vt = VirtualTable(dict(DEFAULTS, **{'planner.learn': False}), dict(DEFAULTS, **NOISY),
                      command_delay=0.1)
    vt.settle(0.5)
    for goal in ((0.3, 0.1, 0.5), (0.31, 0.1, 2.5), (0.0, 0.0, 0.0)):
        out = vt.run_goal(*goal)
        assert out.state is GoalState.SUCCEEDED, out.reason
    assert vt.refusals == []                  # no strike ever met a sliding puck
    assert vt.puck.strikes == vt.gate.counts['accepted']


def test_learning_off_keeps_the_configured_model():
    vt = VirtualTable(dict(DEFAULTS, **{'planner.learn': False}), dict(DEFAULTS, **TABLE))
    vt.settle(0.5)
    vt.run_goal(0.3, 0.0, 0.5)
    assert vt.logic.estimator.updates == 0 and vt.logic.obj.friction == 0.25


@pytest.mark.parametrize('shape', [
    {'object.support': 'polygon'},
    {'object.support': 'barbell', 'object.length': 0.12, 'object.mass_ratio': 0.3}])
@pytest.mark.slow
def test_a_non_symmetric_object_learns_the_table_and_reaches_goals(shape):
    # The tracked pose is off by the tracker's noise, so the striker meets the true boundary
    # a hair away from the commanded contact; the planar object learns μ, e and μ_s.
    vt = VirtualTable(dict(DEFAULTS, **shape), dict(DEFAULTS, **shape, **TABLE, **NOISY))
    vt.settle(0.5)
    goals = [(0.35, 0.1, 1.0), (0.05, 0.35, -2.0), (-0.25, 0.1, 0.5), (0.0, -0.2, 2.5)]
    outcomes = [vt.run_goal(*g) for g in goals]
    assert all(o.state is GoalState.SUCCEEDED for o in outcomes), [o.reason for o in outcomes]
    assert vt.refusals == []
    est = vt.logic.estimator.estimate()
    assert est.friction == pytest.approx(0.32, rel=0.03)
    assert est.restitution == pytest.approx(0.35, abs=0.03)
    assert est.updates >= len(goals)


def test_a_new_model_prepares_its_policy_constants_before_the_next_goal(monkeypatch):
    # The policy constants of a learnt model take ~0.1 s; computed while the object lies
    # still after the update, the next goal's first strike does not wait for them.
    from impulse_ros.goal import logic
    from impulse_ros.mechanics import policy
    vt = VirtualTable(dict(DEFAULTS), dict(DEFAULTS, **TABLE), preparer=AT_ONCE)
    vt.settle(0.5)
    assert vt.run_goal(0.4, 0.1, 1.0).state is GoalState.SUCCEEDED
    assert vt.logic.estimator.updates >= 1
    computed, planning = [], []
    real = policy._compute
    monkeypatch.setattr(policy, '_compute', lambda *a: computed.append(a) or real(*a))
    plan = logic.plan_goal_in_world   # what the goal logic plans with

    def spy(*a, **k):
        before = len(computed)
        out = plan(*a, **k)
        planning.append(len(computed) - before)
        return out
    monkeypatch.setattr(logic, 'plan_goal_in_world', spy)
    vt.run_goal(0.0, 0.3, -1.0)
    assert planning and planning[0] == 0     # the first plan found its constants ready
    assert computed                          # (and the update after its strike made more)


def test_a_plan_slower_than_the_strike_timeout_gets_every_outcome_right():
    # The strike's clock starts when it is sent, not when the pose it was planned from
    # arrived: a 3 s plan (strike_timeout 2 s) is not "moved nothing", poses queued
    # while the planner was busy are not the strike's outcome, and every strike is learnt.
    vt = VirtualTable(dict(DEFAULTS), dict(DEFAULTS, **TABLE, **NOISY), plan_latency=3.0)
    vt.settle(0.5)
    outcomes = [vt.run_goal(*g) for g in ((0.4, 0.1, 1.0), (0.0, 0.3, -2.0), (-0.2, 0.0, 0.5))]
    assert all(o.state is GoalState.SUCCEEDED for o in outcomes), [o.reason for o in outcomes]
    assert vt.refusals == []                   # never a strike at a sliding puck
    est = vt.logic.estimator
    assert est.updates == vt.puck.strikes and not est.rejected
    assert not [s for s in vt.statuses if 'moved nothing' in s.reason]


def test_an_exception_in_planning_ends_the_goal_and_the_logic_serves_on(monkeypatch):
    from impulse_ros.goal import logic
    real, calls = logic.plan_goal_in_world, []

    def flaky(*a, **k):
        calls.append(1)
        if len(calls) == 1:
            raise RuntimeError('slide did not settle')
        return real(*a, **k)
    monkeypatch.setattr(logic, 'plan_goal_in_world', flaky)
    r = Recorder(learn=False)
    t = r.still(0.0, 1.0)
    first = r.logic.on_goal(t, 'a', 0.3, 0.0, 0.0)
    assert first.state is GoalState.FAILED
    assert 'internal error: RuntimeError: slide did not settle' in first.reason
    second = r.logic.on_goal(t + 0.1, 'b', 0.3, 0.0, 0.0)
    assert second.state is GoalState.STRIKING and len(r.strikes) == 1


def test_an_exception_in_learning_is_a_rejected_observation(monkeypatch):
    from impulse_ros.goal.estimator import TableEstimator

    def broken(self, *a, **k):
        raise RuntimeError('slide did not settle within 64 slip/stick phases')
    monkeypatch.setattr(TableEstimator, 'predict', broken)
    vt = VirtualTable(dict(DEFAULTS), dict(DEFAULTS, **TABLE))
    vt.settle(0.5)
    out = vt.run_goal(0.3, 0.1, 0.5)
    assert out.state.terminal
    assert vt.logic.estimator.rejected['model_failed'] >= 1
    assert vt.logic.estimator.updates == 0


def test_a_refused_strike_is_planned_again_at_once_and_not_a_third_time():
    r = Recorder(strike_timeout=2.0, max_strikes=6, learn=False)
    t = r.still(0.0, 1.0)
    task = r.logic.on_goal(t, 'a', 0.3, 0.0, 0.0)
    assert len(r.strikes) == 1
    text = 'striker speed 1.2 m/s is above striker.max_speed 1 m/s'
    r.logic.on_refusal(t + 0.01, 'speed', text)
    assert task.state is GoalState.PLANNING and 'refused by the striker (speed)' in task.reason
    t = r.still(t + 0.02, t + 1.5)            # re-found at rest: the same strike, once more
    assert len(r.strikes) == 2
    r.logic.on_refusal(t, 'speed', text)
    r.still(t + 0.01, t + 1.5)
    assert len(r.strikes) == 2                 # never a third identical try
    assert task.state is GoalState.FAILED
    assert 'moved nothing twice' in task.reason and text in task.reason


def test_a_refusal_of_nothing_in_flight_changes_nothing():
    r = Recorder(learn=False)
    t = r.still(0.0, 1.0)
    r.logic.on_refusal(t, 'stale', 'strike_pose stamp is 0.6 s old')
    assert r.logic.task is None and not r.strikes


def test_a_strike_that_only_seemed_to_move_is_not_learnt():
    # Outliers in a row pass for motion; the puck then rests where it started.  That
    # is no zero-distance slide to learn from (it once sent μ to 10.6).
    r = Recorder(strike_timeout=2.0, max_strikes=2)
    t = r.still(0.0, 1.0)
    task = r.logic.on_goal(t, 'a', 0.3, 0.0, 0.0)
    for k in range(6):         # (as many as the rest detector needs to call it motion)
        r.logic.on_pose(t + 0.02 * (k + 1), Pose2D(0.05 * (k % 2), 0.05 * (1 - k % 2), 0.0))
    assert task.state is GoalState.SLIDING
    r.still(t + 0.06, t + 2.0)
    est = r.logic.estimator
    assert est.updates == 0 and est.rejected['moved_nothing'] == 1
    assert est.estimate().friction == 0.25


def test_the_wait_for_a_precise_rest_pose_has_a_deadline():
    from impulse_ros.goal.logic import MAX_REST_WAIT
    import numpy as np
    rng = np.random.default_rng(3)
    # Tolerance 0.1 mm: tolerance/60 is far below what 3 mm noise averages to in 2 s.
    r = Recorder(learn=False, position_tolerance=1e-4)
    t = 0.0
    task = r.logic.on_goal(t, 'a', 0.3, 0.0, 0.0)
    while not r.strikes and t < 10.0:
        t += 0.05
        r.logic.on_pose(t, Pose2D(*rng.normal(0.0, 3e-3, 2), 0.0))
    assert r.strikes and t <= MAX_REST_WAIT + 1.5, t
    assert task.state is GoalState.STRIKING


class Held:
    """A planner executor that runs each plan only when told to (a plan that takes long)."""

    def __init__(self):
        self.jobs = []
        self.woken = 0

    def submit(self, fn):
        from concurrent.futures import Future
        future = Future()
        self.jobs.append((fn, future))
        return future

    def finish(self):
        fn, future = self.jobs.pop(0)
        try:
            future.set_result(fn())
        except Exception as exc:  # noqa: B902 - handed over as the plan's failure
            future.set_exception(exc)

    def wake(self):
        self.woken += 1


def held_recorder():
    held = Held()
    return learning_recorder(held, learn=False), held


def test_a_plan_made_elsewhere_meanwhile_poses_and_ticks_go_on_and_then_it_strikes():
    r, held = held_recorder()
    t = r.still(0.0, 0.5)
    task = r.logic.on_goal(t, 'a', 0.3, 0.1, 0.5)
    assert len(held.jobs) == 1 and not r.strikes and task.state is GoalState.PLANNING
    t = r.still(t, t + 0.5)                      # the plan takes long: nothing waits for it
    assert len(held.jobs) == 1 and not r.strikes   # and no second plan is started
    held.finish()
    assert held.woken == 1                       # the caller is told to step at once
    r.logic.tick(t)
    assert len(r.strikes) == 1 and task.state is GoalState.STRIKING
    assert r.strikes[0].plan.start == Pose2D(0.0, 0.0, 0.0)


def test_a_plan_the_world_has_left_behind_is_made_again():
    r, held = held_recorder()
    t = r.still(0.0, 0.5)
    task = r.logic.on_goal(t, 'a', 0.3, 0.1, 0.5)
    bumped = Pose2D(0.02, -0.01, 0.1)                # moved while the plan was being made
    t = r.still(t, t + 0.2, Pose2D(0.01, 0.0, 0.05))
    t = r.still(t, t + 1.0, bumped)
    held.finish()
    r.logic.tick(t)
    assert not r.strikes and task.state is GoalState.PLANNING   # stale: not struck
    r.still(t, t + 0.5, bumped)
    assert len(held.jobs) == 1                   # planned again, from where it lies now
    held.finish()
    r.still(t + 0.5, t + 0.6, bumped)
    assert len(r.strikes) == 1 and r.strikes[0].plan.start.distance_to(bumped) < 1e-9


def test_a_plan_for_a_goal_since_replaced_is_dropped():
    r, held = held_recorder()
    t = r.still(0.0, 0.5)
    r.logic.on_goal(t, 'a', 0.3, 0.1, 0.5)
    second = r.logic.on_goal(t + 0.01, 'b', -0.3, 0.2, 0.0)
    held.finish()                                # goal a's plan lands after goal b came
    r.logic.tick(t + 0.05)
    assert not r.strikes
    r.still(t + 0.05, t + 0.2)
    held.finish()
    r.still(t + 0.2, t + 0.3)
    assert len(r.strikes) == 1 and r.strikes[0].goal_id == 'b' and \
        second.state is GoalState.STRIKING


def test_a_plan_that_fails_elsewhere_ends_the_goal_with_its_reason():
    r, held = held_recorder()
    t = r.still(0.0, 0.5)
    task = r.logic.on_goal(t, 'a', 200.0, 0.0, 0.0)   # beyond six strikes at full speed
    held.finish()
    r.logic.tick(t + 0.05)
    assert task.state is GoalState.REJECTED and task.reason.startswith('unreachable'), task


def test_the_strike_goes_out_before_its_report_and_is_said_with_it():
    r, held = held_recorder()
    t = r.still(0.0, 0.5)
    task = r.logic.on_goal(t, 'a', 0.3, 0.1, 0.5)
    held.finish()                                # the plan
    r.logic.tick(t)
    assert len(r.strikes) == 1 and task.state is GoalState.STRIKING
    assert len(held.jobs) == 1                   # its report, still being computed ...
    assert GoalState.STRIKING not in [s for _, s, _ in r.statuses]   # ... is said with it
    t = r.still(t, t + 0.3)                      # poses are taken meanwhile
    assert task.state is GoalState.STRIKING and not held.jobs[1:]
    held.finish()
    assert held.woken == 2
    r.logic.tick(t)
    said = [(v, b) for s, v, b in r.reports if s is GoalState.STRIKING]
    cfg = GoalConfig()
    plan = plan_goal_for(r.logic.obj, r.logic.striker, r.strikes[0].plan.start,
                         Pose2D(0.3, 0.1, 0.5), r.logic.model,
                         position_tolerance=cfg.position_tolerance,
                         angle_tolerance=cfg.angle_tolerance, max_strikes=cfg.max_strikes)
    assert said == [(plan.verdict, plan.bounds)] and plan.verdict is not None
    r.still(t, t + 0.1, Pose2D(0.01, 0.0, 0.0))  # it moves: the goal goes on
    assert task.state is GoalState.SLIDING


def test_a_goal_preempted_before_its_report_is_in_still_says_its_strike_first():
    r, held = held_recorder()
    t = r.still(0.0, 0.5)
    r.logic.on_goal(t, 'a', 0.3, 0.1, 0.5)
    held.finish()
    r.logic.tick(t)                              # struck; the report is held
    r.logic.on_goal(t + 0.01, 'b', -0.3, 0.2, 0.0)
    said = [(s, reason) for i, s, reason in r.statuses if i == 'a']
    assert [s for s, _ in said[-2:]] == [GoalState.STRIKING, GoalState.PREEMPTED]
    assert 'error report left out: preempted' in said[-2][1]
    striking = [rep for (i, _, _), rep in zip(r.statuses, r.reports)
                if i == 'a' and rep[0] is GoalState.STRIKING]
    assert striking == [(GoalState.STRIKING, None, None)]
    held.finish()                                # the dropped report lands: nothing is said
    r.logic.tick(t + 0.05)
    assert [s for i, s, _ in r.statuses if i == 'a'][-1] is GoalState.PREEMPTED


def test_a_report_not_in_within_its_wait_leaves_the_goal_watched():
    """A many-sided polygon's report takes seconds: the goal must not go unwatched behind it."""
    r, held = held_recorder()
    t = r.still(0.0, 0.5)
    task = r.logic.on_goal(t, 'a', 0.3, 0.1, 0.5)
    held.finish()                                # the plan; its report is held from now on
    r.logic.tick(t)
    sent = task.strike_time
    r.still(t, sent + REPORT_WAIT - 0.05)
    assert GoalState.STRIKING not in [s for _, s, _ in r.statuses]
    r.still(sent + REPORT_WAIT - 0.05, sent + REPORT_WAIT + 0.05)
    said = [reason for _, s, reason in r.statuses if s is GoalState.STRIKING]
    assert len(said) == 1 and f'error report left out: not in within {REPORT_WAIT:g} s' in \
        said[0]
    silent = sent + REPORT_WAIT + 0.05           # no pose from now on: the stream fell silent
    for k in range(1, int((GoalConfig().pose_timeout + 0.2) / 0.05)):   # the 20 Hz timer
        r.logic.tick(silent + 0.05 * k)
    assert task.state is GoalState.FAILED and 'fell silent' in task.reason, task
    held.finish()                                # the report lands late: nothing more is said
    r.logic.tick(silent + GoalConfig().pose_timeout + 0.2)
    assert [s for _, s, _ in r.statuses][-1] is GoalState.FAILED


@pytest.mark.parametrize('preempted', [False, True])
def test_a_report_that_raises_leaves_the_strike_standing_and_says_why(monkeypatch, preempted):
    real = logic_module.plan_goal_in_world

    def broken(*args, **kwargs):
        plan = real(*args, **kwargs)

        def report():
            raise TypeError('a fault of ours')
        return GoalPlan(plan.strikes, plan.single_strike, plan.single_strike_reason,
                        report=report)
    monkeypatch.setattr(logic_module, 'plan_goal_in_world', broken)
    r, held = held_recorder()
    t = r.still(0.0, 0.5)
    task = r.logic.on_goal(t, 'a', 0.3, 0.1, 0.5)
    held.finish()
    r.logic.tick(t)
    held.finish()                                # the report raises in the planner's thread
    if preempted:
        r.logic.on_goal(t + 0.01, 'b', -0.3, 0.2, 0.0)
    else:
        r.logic.tick(t + 0.01)
    said = [reason for i, s, reason in r.statuses if i == 'a' and s is GoalState.STRIKING]
    assert len(said) == 1 and 'no error report: internal error: TypeError' in said[0]
    assert len(r.strikes) == 1 and task.verdict is None
    assert task.state is (GoalState.PREEMPTED if preempted else GoalState.STRIKING)


def test_after_learning_the_next_plan_s_model_is_the_one_prepared(monkeypatch):
    """A noisy tracker: every plan is made under a model prepared before it."""
    events = []
    real_prepare, real_plan = logic_module.prepare_plans, logic_module.plan_goal_in_world

    def prepare(obj, striker, model):
        events.append(('prepared', obj, striker, model))
        return real_prepare(obj, striker, model)

    def plan(obj, striker, start, goal, model, world, **kwargs):
        events.append(('planned', obj, striker, model))
        return real_plan(obj, striker, start, goal, model, world, **kwargs)
    monkeypatch.setattr(logic_module, 'prepare_plans', prepare)
    monkeypatch.setattr(logic_module, 'plan_goal_in_world', plan)
    vt = VirtualTable(dict(DEFAULTS), dict(DEFAULTS, **TABLE, **NOISY), preparer=AT_ONCE)
    for goal in ((0.3, 0.1, 1.0), (0.0, -0.2, -1.0), (-0.3, 0.1, 2.0)):
        assert vt.run_goal(*goal).state is GoalState.SUCCEEDED
    # The first plan included, and however long the object lay still before it (a longer
    # rest has a smaller σ, and so another model).
    plans = [i for i, e in enumerate(events) if e[0] == 'planned']
    assert len(plans) >= 3
    for i in plans:
        assert ('prepared', *events[i][1:]) in events[:i], events[i]


def learning_recorder(planner=None, **cfg):
    """Return a Recorder (learning, unless ``cfg`` says), its plans made by ``planner``."""
    r = Recorder()
    r.logs = []
    r.logic = GoalLogic(SlidingObject(0.17, 0.038, support='ring'), Striker(), GoalConfig(**cfg),
                        r.strikes.append, r._status, log=lambda *m: r.logs.append(m),
                        planner=planner, wake=planner and planner.wake)
    return r


def strike_and_slide(r, held=None, t=0.0):
    """Send a goal, strike it and slide the puck as planned to rest; return the clock."""
    t = r.still(t, t + 0.5)
    r.logic.on_goal(t, f'g{t:.2f}', 0.3, 0.1, 0.5)
    while held is not None and held.jobs:        # the plan, then its report
        held.finish()
        r.logic.tick(t)
    plan = r.strikes[-1].plan
    start, end, duration = plan.start, plan.goal, plan.duration
    for k in range(1, int(duration * 50.0) + 1):   # a constant deceleration, to rest
        s = 1.0 - (1.0 - k / (duration * 50.0)) ** 2
        r.logic.on_pose(t + k / 50.0, Pose2D(start.x + s * (end.x - start.x),
                                             start.y + s * (end.y - start.y),
                                             start.theta + s * (end.theta - start.theta)))
    return r.still(t + duration, t + duration + 1.0, end)


def lessons(estimator):
    """Return how many strikes ``estimator`` took: learnt from or refused."""
    return estimator.updates + sum(estimator.rejected.values())


def test_a_strike_is_learnt_elsewhere_and_the_next_plan_waits_for_the_lesson():
    held = Held()
    r = learning_recorder(held)
    t = strike_and_slide(r, held)
    estimator = r.logic.estimator
    assert len(held.jobs) == 1 and lessons(estimator) == 0   # the lesson, in the planner's hands
    r.logic.on_goal(t, 'next', -0.2, 0.0, 0.0)
    t = r.still(t, t + 0.5, r.strikes[-1].plan.goal)      # poses go on; no plan before it
    assert len(held.jobs) == 1 and len(r.strikes) == 1
    held.finish()
    r.logic.tick(t)
    assert lessons(estimator) == 1 and r.logic.estimator is estimator
    assert len(held.jobs) == 1                           # now the next goal's plan


def test_a_lesson_learnt_elsewhere_teaches_what_one_learnt_at_once_does():
    held = Held()
    threaded, inline = learning_recorder(held), learning_recorder()
    strike_and_slide(threaded, held)
    held.finish()
    threaded.logic.tick(10.0)
    strike_and_slide(inline)
    a, b = threaded.logic.estimator, inline.logic.estimator
    assert lessons(a) == lessons(b) == 1 and a.rejected == b.rejected
    assert (a.mean == b.mean).all() and (a.cov == b.cov).all()


def test_a_lesson_overtaken_by_a_change_of_the_estimator_is_learnt_again():
    held = Held()
    r = learning_recorder(held)
    t = strike_and_slide(r, held)
    estimator = r.logic.estimator
    estimator.reject(logic_module.Rejection.MOVED_NOTHING)   # another object's, meanwhile
    held.finish()
    r.logic.tick(t)
    assert lessons(estimator) == 1 and len(held.jobs) == 1   # stale: learnt again, from now
    held.finish()
    r.logic.tick(t)
    assert lessons(estimator) == 2 and estimator.rejected['moved_nothing'] >= 1


def test_a_lesson_for_an_estimator_that_new_parameters_replaced_is_dropped_and_said():
    held = Held()
    r = learning_recorder(held)
    t = strike_and_slide(r, held)
    fresh = logic_module.TableEstimator(0.25, 0.5, 0.3)
    r.logic.configure(r.logic.base_obj, r.logic.base_striker, r.logic.config, fresh)
    held.finish()
    r.logic.tick(t)
    assert lessons(fresh) == 0 and not held.jobs
    assert any('parameters changed' in text for _, text in r.logs), r.logs
