"""The ROS-free loop: refusals reach the planner; bumps and table changes go behind its back."""
import math

from impulse_ros import config
from impulse_ros.goal import GoalState, StrikeCommand
from impulse_ros.mechanics import Pose2D
from impulse_ros.mechanics.striker import Strike
from impulse_ros.mechanics.symmetric.strategy import StrikePlan
from impulse_ros.virtual_table import VirtualTable
import numpy as np
import pytest

DEFAULTS = {s.name: s.default for s in config.OBJECT + config.PLANNER + config.SIM}
R = DEFAULTS['object.radius']


def command(speed, approach=0.0, at=(0.0, 0.0)):
    """Build a strike command along ``approach`` at the rim of a round object at ``at``."""
    c, s = math.cos(approach), math.sin(approach)
    strike = Strike((at[0] - R * c, at[1] - R * s), approach, (speed * c, speed * s))
    start = Pose2D(at[0], at[1], 0.0)
    plan = StrikePlan(start, start, 0.0, 0, speed, 0.0, approach, strike, 0.0, 0.0)
    return StrikeCommand('test', plan)


class Heard:
    """What the planner's ``on_refusal`` hook heard: (t, key, text)."""

    def __init__(self):
        self.calls = []

    def __call__(self, t, key, text):
        self.calls.append((t, key, text))


@pytest.fixture
def vt():
    table = VirtualTable(dict(DEFAULTS), dict(DEFAULTS))
    table.settle(0.2)
    return table


def test_each_refusal_reaches_the_planner_once_with_its_key_and_text(vt):
    heard = vt.logic.on_refusal = Heard()
    vt._on_strike(command(DEFAULTS['striker.max_speed'] + 1.0))
    vt.step()
    assert [key for _, key, _ in heard.calls] == ['speed'] and len(vt.refusals) == 1
    t, _, text = heard.calls[0]
    assert t == vt.t and 'striker.max_speed' in text
    vt.settle(1.0)                            # nothing else: its partner went with it
    assert len(heard.calls) == 1 and vt.gate.counts['unpaired'] == 0


def test_a_strike_at_a_moving_object_is_counted_from_the_truth(vt):
    vt._on_strike(command(1.0))
    vt.step()
    assert vt.puck.sliding and vt.moving_strikes == 0
    vt._on_strike(command(0.5, at=(vt.puck.pose.x, vt.puck.pose.y)))
    vt.step()
    assert vt.moving_strikes == 1 and [r.key for r in vt.refusals] == ['physics']
    vt.settle(5.0)
    assert not vt.puck.sliding
    vt._on_strike(command(0.5, at=(vt.puck.pose.x, vt.puck.pose.y)))
    vt.step()
    assert vt.moving_strikes == 1 and vt.gate.counts['accepted'] == 2


def test_a_bump_teleports_the_object_and_forgets_samples_in_flight():
    vt = VirtualTable(dict(DEFAULTS), dict(DEFAULTS, **{'sim.pose_latency': 0.1}))
    vt.settle(0.5)
    assert vt.tracker._queue                  # samples on their way (0.1 s of latency)
    vt.bump(Pose2D(0.03, -0.02, 1.0))
    assert (vt.puck.pose.x, vt.puck.pose.y, vt.puck.pose.theta) == (0.03, -0.02, 1.0)
    assert [p for _, p in vt.tracker._queue] == [Pose2D(0.03, -0.02, 1.0)]
    assert vt.logic.obj.friction == DEFAULTS['surface.friction']   # the planner was not told


def test_set_table_changes_the_truth_and_not_the_planner(vt):
    planner_obj, planner_striker = vt.logic.obj, vt.logic.striker
    vt.set_table(friction=0.45, restitution=0.28)
    assert vt.puck.obj.friction == 0.45 and vt.puck.striker.restitution == 0.28
    assert vt.puck.striker.friction == DEFAULTS['striker.friction']
    assert vt.logic.obj is planner_obj and vt.logic.striker is planner_striker
    vt.set_table(striker_friction=0.5)
    assert vt.puck.striker.friction == 0.5 and vt.puck.obj.friction == 0.45


def test_a_slide_on_the_changed_table_is_shorter(vt):
    distances = []
    for friction in (None, 0.5):
        vt.set_table(friction=friction)
        start = vt.puck.pose
        vt._on_strike(command(1.0, at=(start.x, start.y)))
        vt.settle(5.0)
        distances.append(vt.puck.pose.distance_to(start))
    assert distances[1] == pytest.approx(distances[0] * DEFAULTS['surface.friction'] / 0.5,
                                         rel=1e-6)


def test_the_loop_still_reaches_a_goal_after_a_bump(vt):
    vt.bump(Pose2D(0.02, 0.01, 0.3))
    out = vt.run_goal(0.3, 0.1, 0.5)
    assert out.state is GoalState.SUCCEEDED, out.reason


def test_a_refusal_of_an_older_strike_is_not_the_planner_s(vt):
    heard = vt.logic.on_refusal = Heard()
    vt.command_delay = 0.1
    vt._on_strike(command(DEFAULTS['striker.max_speed'] + 1.0))   # refused when it arrives
    vt.step()
    vt._on_strike(command(0.5))                                    # the planner's latest
    vt.settle(0.2)
    assert [r.key for r in vt.refusals] == ['speed'] and heard.calls == []


def _scene_values(neighbours):
    """Parameter values of an air-hockey table with ring pucks as neighbours."""
    values = {s.name: s.default for s in config.OBJECT + config.PLANNER + config.SIM +
              config.SCENE}
    values.update({'table.bounds': [-0.98, -0.52, 0.98, 0.52], 'object.radius': 0.03165,
                   'planner.learn': False, 'neighbours.names': list(neighbours)})
    for name, (x, y) in neighbours.items():
        for spec in config.neighbour_specs(name):
            values[spec.name] = spec.default
        values.update({f'neighbours.{name}.radius': 0.03165,
                       f'neighbours.{name}.initial_x': x, f'neighbours.{name}.initial_y': y})
    return values


@pytest.mark.slow
def test_goals_on_a_table_with_neighbours_are_reached_without_touching_them():
    values = _scene_values({'ring': (0.3, 0.0), 'post': (-0.2, 0.25)})
    vt = VirtualTable(dict(values), dict(values))
    # Behind the ring, near a cushion, across the table past the post.
    for goal in ((0.6, 0.0, 0.5), (0.0, 0.45, 0.0), (-0.5, 0.3, 1.0), (0.9, 0.0, 0.0)):
        out = vt.run_goal(*goal)
        assert out.state is GoalState.SUCCEEDED, out.reason
        assert out.contacts == 0 and out.displaced == 0.0
    assert vt.puck.neighbours['ring'][1] == Pose2D(0.3, 0.0, 0.0)


def test_a_goal_no_clear_plan_reaches_is_refused_naming_the_blocker():
    ring = {f'n{k}': (0.5 + 0.085 * math.cos(a), 0.085 * math.sin(a))
            for k, a in enumerate(np.linspace(0.0, 2 * math.pi, 8, endpoint=False))}
    values = _scene_values(ring)
    vt = VirtualTable(dict(values), dict(values))
    out = vt.run_goal(0.5, 0.0, 0.0)
    assert out.state is GoalState.REJECTED and out.strikes == 0
    assert out.reason.startswith('blocked: ')


def test_the_sim_plays_a_contact_the_planner_was_not_told_of():
    truth = _scene_values({'ring': (0.3, 0.0)})
    believed = _scene_values({})     # the planner does not know the ring is there
    vt = VirtualTable(believed, truth)
    out = vt.run_goal(0.6, 0.0, 0.0)
    assert out.contacts >= 1 and out.displaced > 0.05    # the sim shows it


@pytest.mark.slow
def test_on_an_unknown_table_bank_shots_teach_the_cushions():
    """The real tracker, an unknown surface, striker and cushions: learning converges."""
    tracker = {'sim.pose_noise.position': 5e-4, 'sim.pose_noise.angle': 5e-3,
               'sim.pose_dropout': 0.05, 'sim.publish_rate': 50.0}
    planner = dict(_scene_values({'ring': (0.3, 0.0)}), **tracker, **{'planner.learn': True})
    truth = dict(planner, **{'surface.friction': 0.32, 'striker.restitution': 0.35,
                             'striker.friction': 0.42, 'table.restitution': 0.65,
                             'table.friction': 0.3})
    vt = VirtualTable(dict(planner), truth)
    # Behind the ring and back: the first strikes teach the surface, then a bank shot.
    for goal in ((0.6, 0.0, 0.5), (-0.1, 0.05, 0.0)):
        out = vt.run_goal(*goal)
        assert out.state is GoalState.SUCCEEDED and out.contacts == 0, out.reason
    estimate = vt.logic.estimator.estimate()
    contacts = estimate.contacts
    assert contacts.updates >= 1
    e_c, sigma = contacts.values[0], contacts.sigmas[0]
    assert abs(e_c - 0.65) <= 3.0 * sigma + 0.005 and sigma < 0.03   # the prior σ is 0.18
    assert abs(estimate.friction - 0.32) < 0.02
    assert vt.puck.neighbours['ring'][1] == Pose2D(0.3, 0.0, 0.0)
