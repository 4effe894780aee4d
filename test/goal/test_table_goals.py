"""The goals of every object on a table: one at a time, the others kept clear and still."""
import math

from impulse_ros import config
from impulse_ros.goal import GoalLogic, GoalState, TableGoals
from impulse_ros.mechanics import Pose2D
from impulse_ros.virtual_table import VirtualTable
import pytest

DEFAULTS = {s.name: s.default for s in
            config.OBJECT + config.PLANNER + config.SIM + config.SCENE}
R = 0.03165


def scene_values(neighbours, **extra):
    """Return parameter values of an air-hockey table holding ``neighbours`` {name: (x, y)}."""
    values = dict(DEFAULTS, **{'table.bounds': [-0.98, -0.52, 0.98, 0.52],
                               'object.radius': R, 'neighbours.names': list(neighbours),
                               'planner.learn': False})
    values.update(extra)
    for name, (x, y) in neighbours.items():
        for spec in config.neighbour_specs(name):
            values.setdefault(spec.name, spec.default)
        values.update({f'neighbours.{name}.radius': R, f'neighbours.{name}.initial_x': x,
                       f'neighbours.{name}.initial_y': y})
    return values


@pytest.fixture
def table():
    values = scene_values({'ring': (0.3, 0.0), 'post': (-0.2, 0.25)})
    vt = VirtualTable(dict(values), dict(values))
    vt.settle(0.5)
    return vt


def test_each_neighbour_reaches_its_goal_and_nothing_else_moves(table):
    for subject, goal in (('ring', (0.5, 0.3, 0.0)), ('post', (-0.6, -0.3, 1.0)),
                          ('puck', (0.6, 0.0, 0.5)), ('ring', (0.3, 0.0, 0.0))):
        out = table.run_goal(*goal, subject=subject)
        assert out.state is GoalState.SUCCEEDED, (subject, out.reason)
        assert out.position_error <= 0.005 and out.angle_error <= 0.05
        assert out.contacts == 0 and out.displaced == 0.0, subject
    assert table.puck.state_of('post')[0].distance_to(Pose2D(-0.6, -0.3, 1.0)) <= 0.005
    assert {t.subject for t in table.statuses} == {'ring', 'post', 'puck'}


def test_a_neighbour_goal_behind_the_puck_is_reached_touching_nothing(table):
    out = table.run_goal(-0.2, 0.0, 0.0, subject='ring')   # the puck lies at the origin
    assert out.state is GoalState.SUCCEEDED, out.reason
    # Round it, or off a cushion: no contact but those planned, nothing else moved.
    assert out.contacts == 0 and out.displaced == 0.0
    kinds = {e.kind for _, e in table.puck.contacts}
    assert kinds <= {'cushion'}


def test_a_goal_for_another_object_is_kept_and_struck_once_the_first_has_ended(table):
    ring = table.goals.on_goal('ring', table.t, 'a', 0.8, -0.3, 0.0)
    while ring.state is not GoalState.SLIDING:
        table.step()
    puck = table.goals.on_goal('puck', table.t, 'b', -0.4, -0.2, 0.0)
    assert not ring.state.terminal and table.goals.turn == 'ring'
    assert table.goals.active is table.goals.logics['ring']   # the striker's refusals go there
    assert puck.state is GoalState.PLANNING
    assert puck.reason in ('waiting for ring to come to rest', 'queued behind goal a for ring')
    while not puck.state.terminal:
        table.step()
    assert ring.state is GoalState.SUCCEEDED and puck.state is GoalState.SUCCEEDED, puck.reason
    assert table.moving_strikes == 0 and table.refusals == []   # it waited for the ring
    assert table.puck.contacts == []
    assert table.goals.placed() == {'ring', 'puck'}


def test_a_goal_for_the_same_object_replaces_its_goal(table):
    first = table.goals.on_goal('ring', table.t, 'a', 0.8, -0.3, 0.0)
    second = table.goals.on_goal('ring', table.t, 'b', 0.7, 0.3, 0.0)
    assert first.state is GoalState.PREEMPTED and first.reason == 'preempted by goal b'
    assert not second.state.terminal


def test_goals_for_every_object_are_placed_in_an_order_that_blocks_none():
    # The puck's goal lies on the ring's way to its goal: the ring goes first, though its
    # goal came second; then neither is disturbed by the other.
    values = scene_values({'ring': (-0.5, 0.0)})
    vt = VirtualTable(dict(values), dict(values))
    # Both goals arrive before the first poses (a user sending the whole table's goals).
    puck = vt.goals.on_goal('puck', vt.t, 'p', 0.2, 0.0, 0.0)
    ring = vt.goals.on_goal('ring', vt.t, 'r', 0.6, 0.0, 0.0)
    order = []
    while not (puck.state.terminal and ring.state.terminal) and vt.t < 60.0:
        vt.step()
        if vt.goals.turn and vt.goals.turn not in order:
            order.append(vt.goals.turn)
    assert puck.state is GoalState.SUCCEEDED and ring.state is GoalState.SUCCEEDED
    assert order == ['ring', 'puck']
    assert vt.unplanned == 0
    for name, goal in (('puck', Pose2D(0.2, 0.0, 0.0)), ('ring', Pose2D(0.6, 0.0, 0.0))):
        assert vt.puck.state_of(name)[0].distance_to(goal) <= 0.005


def test_a_placed_object_is_never_struck_as_a_cue():
    reach = [-0.98, -0.52, -0.327, -0.52, -0.327, 0.52, -0.98, 0.52]
    values = scene_values({'ring': (-0.6, 0.05)}, **{'striker.reach': reach})
    vt = VirtualTable(dict(values), dict(values))
    vt.settle(0.5)
    ring = vt.run_goal(-0.7, -0.2, 0.0, subject='ring')    # the ring is placed …
    assert ring.state is GoalState.SUCCEEDED
    out = vt.run_goal(0.5, 0.1, 0.3)                      # … so it is no cue for the puck
    assert out.state is GoalState.REJECTED and 'ring is at its goal' in out.reason
    assert vt.puck.state_of('ring')[0].distance_to(Pose2D(-0.7, -0.2, 0.0)) <= 0.005


#: The striker reaches all the table but a notch at the top cushion, where the puck lies.
NOTCH = [-0.98, -0.52, 0.98, -0.52, 0.98, 0.52, 0.65, 0.52, 0.65, 0.25, 0.35, 0.25, 0.35, 0.52,
         -0.98, 0.52]


def run_together(vt, goals):
    """Send ``goals`` {name: (x, y, θ)} at once; run until all end; return {name: task}."""
    tasks = {n: vt.goals.on_goal(n, vt.t, n, *g) for n, g in goals.items()}
    while not all(t.state.terminal for t in tasks.values()) and vt.t < 120.0:
        vt.step()
    return tasks


def test_a_carom_leaves_its_cue_where_the_cue_s_own_goal_is_still_reached():
    values = scene_values({'ring': (0.2, 0.0)}, **{'striker.reach': NOTCH,
                                                   'sim.initial_x': 0.5, 'sim.initial_y': 0.38})
    vt = VirtualTable(dict(values), dict(values))
    goals = {'ring': (-0.3, -0.2, 0.0), 'puck': (0.75, 0.42, -1.58)}
    tasks = run_together(vt, goals)
    for name, goal in goals.items():
        assert tasks[name].state is GoalState.SUCCEEDED, (name, tasks[name].reason)
        assert vt.puck.state_of(name)[0].distance_to(Pose2D(*goal)) <= 0.005
    assert [c.names for _, c in vt.puck.contacts][0] == ('puck', 'ring')   # the carom


def test_a_carom_that_would_strand_its_cue_away_from_the_cue_s_own_goal_is_refused():
    # Only the left third is reached: a carom would leave the ring beyond it, and the ring's own
    # goal (sent first) with it.  The puck's goal is refused saying so; the ring's is reached.
    reach = [-0.98, -0.52, -0.327, -0.52, -0.327, 0.52, -0.98, 0.52]
    values = scene_values({'ring': (-0.6, 0.05)}, **{'striker.reach': reach})
    vt = VirtualTable(dict(values), dict(values))
    tasks = run_together(vt, {'ring': (-0.7, -0.2, 0.0), 'puck': (0.5, 0.1, 0.3)})
    assert tasks['ring'].state is GoalState.SUCCEEDED, tasks['ring'].reason
    assert tasks['puck'].state is GoalState.REJECTED
    assert 'ring would come to rest out of reach' in tasks['puck'].reason
    assert vt.puck.contacts == [] or all('puck' not in c.names for _, c in vt.puck.contacts)


def test_a_malformed_goal_for_another_object_ends_nothing(table):
    ring = table.goals.on_goal('ring', table.t, 'a', 0.8, -0.3, 0.0)
    bad = table.goals.on_goal('post', table.t, 'b', math.nan, 0.0, 0.0)
    assert bad.state is GoalState.REJECTED and bad.subject == 'post'
    assert not ring.state.terminal


def test_a_goal_names_its_object_when_its_pose_stream_is_silent():
    values = scene_values({'ring': (0.3, 0.0)})
    goals, _ = _bare_goals(values)
    task = goals.on_goal('ring', 0.0, 'g', 0.5, 0.0, 0.0)
    assert task.subject == 'ring' and task.reason == 'waiting for the ring pose'
    for k in range(1, 41):   # the planner's 20 Hz timer
        goals.tick(0.05 * k)
    assert task.state is GoalState.FAILED
    assert task.reason.startswith('no pose ever arrived on neighbours/ring/pose')


def test_a_moving_object_holds_plans_until_it_rests_or_falls_silent():
    goals, pc = _bare_goals(scene_values({'ring': (0.3, 0.0)}))
    for k in range(40):   # the ring slides at 0.5 m/s, then its tracker falls silent
        t = 0.01 * k
        goals.on_pose('ring', t, Pose2D(0.3 + 0.5 * t, 0.0, 0.0))
        goals.on_pose('puck', t, Pose2D(0.0, 0.0, 0.0))
    assert goals.moving_besides('puck') == 'waiting for ring to come to rest'
    assert goals.moving_besides('ring') == ''
    goals.tick(0.39 + pc.pose_timeout + 0.01)   # its own stream goes on: not a stall
    assert goals.moving_besides('puck') == ''   # silent: where it was last seen
    ring = goals.logics['puck'].world.neighbours['ring'][1]
    assert ring.x == pytest.approx(0.3 + 0.5 * 0.39)


def test_a_logic_must_carry_its_own_name():
    values = scene_values({})
    logic = _logic(values, 'puck')
    with pytest.raises(ValueError, match="'ring' is named 'puck'"):
        TableGoals({'ring': logic})


def test_what_one_object_s_strike_taught_every_object_plans_with():
    values = scene_values({'ring': (0.3, 0.0)}, **{'planner.learn': True})
    truth = dict(values, **{'surface.friction': 0.8 * DEFAULTS['surface.friction']})
    vt = VirtualTable(dict(values), truth)
    vt.settle(0.5)
    out = vt.run_goal(0.6, 0.3, 0.0, subject='ring')
    estimate = vt.logic.estimator.estimate()
    assert out.strikes >= 1 and estimate.updates >= 1
    learnt = vt.logic.estimator.surface_friction()
    assert learnt != DEFAULTS['surface.friction']
    for logic in vt.goals.logics.values():
        assert logic.obj.friction == pytest.approx(learnt), logic.name


def _logic(values, name):
    return GoalLogic(config.make_object(values), config.make_striker(values),
                     config.make_goal_config(values), lambda c: None, lambda t: None,
                     name=name, pose_source='puck/pose' if name == 'puck'
                     else f'neighbours/{name}/pose')


def _bare_goals(values):
    """Return the puck's and the neighbours' TableGoals, with nothing on the other end."""
    names = ['puck', *values['neighbours.names']]
    logics = {n: _logic(values, n) for n in names}
    return TableGoals(logics), config.make_goal_config(values)


def test_an_object_pushed_off_its_goal_by_a_strike_is_restored_and_the_status_says_so(table):
    placed = table.run_goal(0.5, 0.3, 0.0, subject='ring')
    assert placed.state is GoalState.SUCCEEDED
    task = table.goals.on_goal('puck', table.t, 'p', -0.5, -0.2, 0.0)
    puck = table.goals.logics['puck']
    while puck.task.state is not GoalState.SLIDING and table.t < 30.0:
        table.step()
    table.puck.teleport(Pose2D(0.45, 0.2, 0.0), 'ring')      # pushed while the puck slides
    while not task.state.terminal and table.t < 60.0:
        table.step()
    assert task.state is GoalState.SUCCEEDED
    table.settle(0.2)                 # a tick or two: the turn is handed on, to the ring
    ring = table.goals.logics['ring']
    while not ring.task.state.terminal and table.t < 60.0:
        table.step()
    assert ring.task.id.endswith('-restore1') and ring.task.state is GoalState.SUCCEEDED
    assert any(s.subject == 'ring' and s.reason.startswith('restoring ring: displaced')
               for s in table.status_log)
    assert table.puck.state_of('ring')[0].distance_to(Pose2D(0.5, 0.3, 0.0)) <= 0.005


def test_an_object_a_hand_moves_while_nothing_is_struck_is_left_where_it_was_put(table):
    assert table.run_goal(0.5, 0.3, 0.0, subject='ring').state is GoalState.SUCCEEDED
    strikes = table.puck.strikes
    table.puck.teleport(Pose2D(0.45, 0.2, 0.0), 'ring')      # a hand puts it elsewhere
    table.settle(3.0)
    ring = table.goals.logics['ring']
    assert table.puck.strikes == strikes and not ring.task.id.endswith('-restore1')
    assert table.puck.state_of('ring')[0].distance_to(Pose2D(0.45, 0.2, 0.0)) < 1e-9


def test_a_goal_for_an_object_not_on_the_table_is_refused_naming_them(table):
    with pytest.raises(ValueError, match="no object named 'nope' on this table "
                                         r'\(its objects: puck, ring, post\)'):
        table.goals.on_goal('nope', 1.0, 'g1', 0.5, 0.2, 0.0)
