"""Planning in a world with edges and neighbours: clearance verdicts and routes around them."""
import math

from impulse_ros.mechanics import ErrorModel, PlanarObject, Pose2D, SlidingObject, Striker
from impulse_ros.mechanics.scene import Blocked, check_strike, plan_goal_in_world, Scene
from impulse_ros.mechanics.scene import Table, World
from impulse_ros.mechanics.scene.clearance import densify, error_paths
from impulse_ros.mechanics.shapes import execute_for, single_strike_for
import numpy as np
import pytest

PUCK = SlidingObject(0.17, 0.03165, support='ring', friction=0.25)
BOX = PlanarObject.polygon([(-0.07, -0.03), (0.07, -0.03), (0.07, 0.03), (-0.07, 0.03)], 0.2)
TABLE = Table((-0.98, -0.52, 0.98, 0.52), 0.8, 0.2)
STRIKER = Striker()
EXACT = ErrorModel()
NOISY = ErrorModel(friction_spread=0.1, speed_error=0.05, direction_error=0.02)
START = Pose2D(0.0, 0.0, 0.0)
TOL = {'position_tolerance': 0.005, 'angle_tolerance': 0.05, 'max_strikes': 6}


def world(neighbours=None, reach=None):
    return World(TABLE, neighbours or {}, 0.02, reach, 0.005)


def play(obj, plan, w):
    """Play one strike on the table with the world's neighbours: the scene's contacts."""
    scene = Scene(w.table, 0.9, 0.1)
    scene.add('me', obj, plan.start)
    for name, (body, pose) in w.neighbours.items():
        scene.add(name, body, pose)
    hit = obj.strike(STRIKER, plan.start, plan.strike.contact, plan.strike.heading,
                     plan.strike.velocity).hit
    return scene.simulate({'me': (*hit.velocity, hit.omega)})


def test_a_strike_through_a_neighbour_is_blocked_by_it():
    w = world({'ring': (PUCK, Pose2D(0.3, 0.0, 0.0))})
    plan = single_strike_for(PUCK, STRIKER, START, Pose2D(0.6, 0.0, 0.0))
    verdict = check_strike(PUCK, STRIKER, plan, EXACT, w)
    assert not verdict.clear and verdict.reason == 'blocked by ring' and verdict.blocker == 'ring'
    assert [e.names for e in play(PUCK, plan, w).events][:1] == [('me', 'ring')]


def test_a_clear_strike_is_clear_and_touches_nothing():
    w = world({'ring': (PUCK, Pose2D(0.3, 0.2, 0.0))})
    plan = single_strike_for(PUCK, STRIKER, START, Pose2D(0.5, -0.1, 1.0))
    verdict = check_strike(PUCK, STRIKER, plan, NOISY, w)
    assert verdict.clear and verdict.clearance > w.margin
    assert play(PUCK, plan, w).events == []


def test_the_error_region_not_only_the_nominal_path_must_stay_on_the_table():
    # 5 cm from the cushion at the goal: the nominal rest is on the table, the error
    # region (μ ± 10 %, speed ± 5 %: up to 22 % further) is not.
    plan = single_strike_for(PUCK, STRIKER, START, Pose2D(0.88, 0.0, 0.0))
    assert check_strike(PUCK, STRIKER, plan, EXACT, world()).clear
    verdict = check_strike(PUCK, STRIKER, plan, NOISY, world())
    assert not verdict.clear and verdict.reason == 'leaves the table at x_max'


def test_the_error_paths_bound_the_monte_carlo_rests():
    plan = single_strike_for(PUCK, STRIKER, START, Pose2D(0.4, 0.1, 0.5))
    paths = error_paths(PUCK, STRIKER, plan, NOISY)
    ends = np.array([p[-1, :2] for p in paths])
    rng = np.random.default_rng(4)
    lo, hi = ends.min(axis=0), ends.max(axis=0)
    for _ in range(200):   # every draw of the box rests within the corners' hull (a box here)
        f, s, d = NOISY.sample(rng)
        vx, vy = plan.strike.velocity
        c, sn = math.cos(d), math.sin(d)
        hit = PUCK.strike(STRIKER, START, plan.strike.contact, plan.strike.heading,
                          (s * (c * vx - sn * vy), s * (sn * vx + c * vy)))
        rest = PUCK.with_friction(PUCK.friction * f).rest_pose(START, hit.twist)
        assert np.all([rest.x, rest.y] >= lo - 1e-3) and np.all([rest.x, rest.y] <= hi + 1e-3)


def test_densified_paths_are_no_coarser_than_asked():
    path = np.array([[0.0, 0.0, 0.0], [0.3, 0.0, 0.2], [0.31, 0.05, 0.3]])
    dense = densify(path, 0.01)
    steps = np.hypot(*np.diff(dense[:, :2], axis=0).T)
    assert steps.max() <= 0.01 + 1e-12 and np.allclose(dense[-1], path[-1])


def test_a_contact_outside_the_reach_is_out_of_reach():
    reach = ((0.2, -0.5), (0.9, -0.5), (0.9, 0.5), (0.2, 0.5))   # only the far part
    plan = single_strike_for(PUCK, STRIKER, START, Pose2D(0.4, 0.0, 0.0))
    verdict = check_strike(PUCK, STRIKER, plan, EXACT, world(reach=reach))
    assert not verdict.clear and verdict.reason == 'out of reach'


def test_a_puck_against_the_cushion_cannot_be_struck_from_the_cushion_side():
    at = Pose2D(0.98 - 0.03165, 0.0, 0.0)           # touching x_max
    plan = single_strike_for(PUCK, STRIKER, at, Pose2D(0.7, 0.1, 0.0))   # pushed from +x
    verdict = check_strike(PUCK, STRIKER, plan, EXACT, world())
    assert not verdict.clear and verdict.reason == 'against the cushion'


@pytest.mark.parametrize('obj', [PUCK, BOX], ids=['puck', 'box'])
@pytest.mark.slow
def test_a_goal_behind_a_neighbour_is_reached_around_it(obj):
    # No cushions to bank off: the way round is a route through a waypoint.
    w = World(None, {'ring': (PUCK, Pose2D(0.3, 0.0, 0.0))}, 0.02, None, 0.005)
    goal = Pose2D(0.6, 0.0, 0.5)
    gp = plan_goal_in_world(obj, STRIKER, START, goal, EXACT, w, **TOL)
    assert 'blocked by ring' in gp.single_strike_reason and len(gp.strikes) >= 2
    rests = execute_for(obj, STRIKER, START, gp.strikes)
    assert rests[-1].distance_to(goal) < TOL['position_tolerance']
    for plan in gp.strikes:     # nothing is touched on the way (the scene says so)
        assert play(obj, plan, w).events == []


def test_a_free_goal_keeps_the_direct_plan():
    w = world({'ring': (PUCK, Pose2D(0.3, 0.3, 0.0))})
    gp = plan_goal_in_world(PUCK, STRIKER, START, Pose2D(0.4, -0.1, 0.3), EXACT, w, **TOL)
    assert gp.single_strike is not None and gp.strikes == [gp.single_strike]


def test_an_enclosed_goal_is_refused_naming_what_blocks_it():
    ring = {f'n{k}': (PUCK, Pose2D(0.5 + 0.085 * math.cos(a), 0.085 * math.sin(a), 0.0))
            for k, a in enumerate(np.linspace(0.0, 2 * math.pi, 8, endpoint=False))}
    with pytest.raises(Blocked) as info:
        plan_goal_in_world(PUCK, STRIKER, START, Pose2D(0.5, 0.0, 0.0), EXACT, world(ring),
                           **TOL)
    assert info.value.blocker.startswith('n') and 'blocked by n' in str(info.value)


@pytest.mark.parametrize('goal, word', [
    (Pose2D(1.2, 0.0, 0.0), 'off the table'),
    (Pose2D(0.3, 0.01, 0.0), 'overlaps'),
])
def test_a_goal_off_the_table_or_on_a_neighbour_is_refused(goal, word):
    with pytest.raises(Blocked, match=word):
        plan_goal_in_world(PUCK, STRIKER, START, goal, EXACT,
                           world({'ring': (PUCK, Pose2D(0.3, 0.0, 0.0))}), **TOL)


WIDE = ErrorModel(friction_spread=0.9, direction_error=0.12)   #: a table not learnt yet


@pytest.mark.slow
def test_under_a_wide_model_a_blocked_goal_gets_a_clear_probe_or_is_refused():
    w = world({'ring': (PUCK, Pose2D(0.3, 0.0, 0.0)), 'post': (PUCK, Pose2D(-0.25, 0.2, 0.0))})
    goal = Pose2D(0.6, 0.0, 0.5)
    with pytest.raises(Blocked):
        plan_goal_in_world(PUCK, STRIKER, START, goal, WIDE, w, **TOL)
    out = plan_goal_in_world(PUCK, STRIKER, START, goal, WIDE, w, probe=True, **TOL)
    probe, = out.strikes
    assert out.verdict.multi == 'maybe' and 'probe' in out.verdict.reason
    assert check_strike(PUCK, STRIKER, probe, WIDE, w).clear
    moved = math.hypot(probe.goal.x - START.x, probe.goal.y - START.y)
    assert 0.0 < moved <= 0.12 + 1e-9 and probe.goal.theta == START.theta
    # Toward the goal where it can: it ends nearer the goal than it started.
    assert math.hypot(goal.x - probe.goal.x, goal.y - probe.goal.y) < 0.6
    for factor in (0.1, 1.9):   # the model's extremes of μ: the slide ten times as long
        assert play(PUCK.with_friction(PUCK.friction * factor), probe, w).events == []


def test_a_probe_needs_room_for_its_whole_region():
    crowd = {f'n{k}': (PUCK, Pose2D(0.075 * math.cos(a), 0.075 * math.sin(a), 0.0))
             for k, a in enumerate(np.linspace(0.0, 2 * math.pi, 8, endpoint=False))}
    w = world(crowd)
    with pytest.raises(Blocked):
        plan_goal_in_world(PUCK, STRIKER, START, Pose2D(0.6, 0.0, 0.0), WIDE, w, probe=True,
                           **TOL)


@pytest.mark.parametrize('fields, error, text', [
    # A negative margin planned a strike straight through a neighbour; a zero striker radius
    # raised ZeroDivisionError; the rest were AttributeErrors or unpacking errors deep in a plan.
    ({'margin': -1.0}, ValueError, 'margin must be a finite number ≥ 0'),
    ({'margin': math.nan}, ValueError, 'margin'),
    ({'striker_radius': 0.0}, ValueError, 'striker_radius must be a finite number > 0'),
    ({'restitution': 2.0}, ValueError, 'restitution must be in'),
    ({'neighbours': [(PUCK, START)]}, TypeError, 'neighbours must map names'),
    ({'neighbours': {'post': (PUCK, (0.15, 0.0, 0.0))}}, TypeError,
     "pose of neighbour 'post' must be a Pose2D"),
    ({'neighbours': {'post': ('x', START)}}, TypeError, "neighbour 'post' must be a Body"),
    ({'table': (-0.98, -0.52, 0.98, 0.52)}, TypeError, 'table must be a Table'),
    ({'reach': [1, 2, 3]}, TypeError, 'reach vertex 0 must be a pair'),
    ({'contact_errors': (1, 2)}, TypeError, 'contact_errors must be'),
    ({'placed': 'post'}, TypeError, 'placed must be a set of neighbour names'),
    ({'goals': {'post': (0.1, 0.0, 0.0)}}, TypeError, "goal of neighbour 'post'"),
])
def test_a_world_refuses_bad_fields_naming_them(fields, error, text):
    args = {'table': TABLE, 'neighbours': {'post': (PUCK, Pose2D(0.15, 0.0, 0.0))}, **fields}
    with pytest.raises(error, match=text):
        World(**args)


def test_a_goal_touching_a_cushion_is_planned():
    # Its gap to x_max is −4e-17 m by rounding; Scene.add takes the same pose (OVERLAP).
    goal = Pose2D(TABLE.bounds[2] - PUCK.radius, 0.2, 0.0)
    plan = plan_goal_in_world(PUCK, STRIKER, START, goal, EXACT, world(),
                              position_tolerance=0.02, angle_tolerance=0.2, max_strikes=3)
    assert plan.strikes
