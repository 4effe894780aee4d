"""
Bank shots and caroms: the inverse through a cushion or another object, checked by brute force.

Each shot planned by :mod:`impulse_ros.mechanics.scene.shots` is struck (the strike found,
through the body's own impact model) and played by the independent small-step reference
(``test/scene_brute_force.py``): the target must rest on its goal within 1e-6 m, playing the
planned contacts and nothing else.
"""
from dataclasses import replace
import math

from impulse_ros.mechanics import ErrorModel, PlanarObject, Pose2D, SlidingObject, Striker
from impulse_ros.mechanics.geometry import rotate, wrap_angle
from impulse_ros.mechanics.scene import Contact, plan_goal_in_world, Table, World
from impulse_ros.mechanics.scene import shots
import numpy as np
import pytest
import scene_brute_force as bf

PUCK = SlidingObject(0.03, 0.03165, support='ring', friction=0.2).warm_up()
RING = SlidingObject(0.03, 0.03165, support='ring', friction=0.2).warm_up()
POST = SlidingObject(0.05, 0.02, support='disc', friction=0.2).warm_up()
BOX_VERTICES = [(-0.06, -0.02), (0.06, -0.02), (0.06, 0.02), (-0.06, 0.02)]
BOX = PlanarObject.polygon(BOX_VERTICES, 0.2, friction=0.25).warm_up()
BOUNDS = (-0.98, -0.52, 0.98, 0.52)
TABLE = Table(BOUNDS, 0.8, 0.2)
STRIKER = Striker()
EXACT = ErrorModel()
NOISY = ErrorModel(friction_spread=0.02, speed_error=0.01, direction_error=0.005)
START = Pose2D(0.0, 0.0, 0.0)
GOAL = Pose2D(0.5, 0.1, 0.4)
LAND = 1e-6


def world(neighbours=None, reach=None):
    return World(TABLE, neighbours or {}, 0.02, reach, 0.005, 0.9, 0.1)


def shapes_of(body):
    """Return the contact geometry of a test body, written out here (body frame)."""
    if body is BOX:
        return [bf.polygon(BOX_VERTICES)]
    return [bf.circle(0.0, 0.0, body.radius)]


def brute_force(shot, bodies, neighbours=()):
    """Strike the shot's strike and play it with the reference; return its outcome."""
    body, start = bodies[shot.struck]
    strike = shot.plan.strike
    twist = body.strike(STRIKER, start, strike.contact, strike.heading, strike.velocity).twist
    velocity = (*rotate(twist[:2], start.theta), twist[2])
    items = [(n, b, p, shapes_of(b)) for n, (b, p) in {**bodies, **dict(neighbours)}.items()]
    return bf.simulate(items, {shot.struck: velocity}, 0.9, 0.1, (BOUNDS, 0.8, 0.2))


def assert_lands(shot, ref, goal):
    x, y, th = ref.poses[shot.target]
    assert math.hypot(x - goal.x, y - goal.y) < LAND, (x, y, goal)
    assert abs(wrap_angle(th - goal.theta)) < 1e-5
    met = [e['names'][1] if e['names'][0] == shot.struck else e['names'][0] for e in ref.events]
    assert tuple(dict.fromkeys(met)) == tuple(dict.fromkeys(shot.contacts))


SLOW_CUSHIONS = (('y_min',), ('x_max',), ('y_max',), ('x_min', 'x_max'))


@pytest.mark.parametrize('cushions', [('x_min',), ('y_max', 'y_min'),
                                      *(pytest.param(c, marks=pytest.mark.slow)
                                        for c in SLOW_CUSHIONS)])
def test_a_bank_shot_lands_on_its_goal_by_brute_force(cushions):
    shot = shots.bank_shot(PUCK, STRIKER, START, GOAL, world(), cushions, angle_tolerance=1e-6)
    assert shot.mode == 'bank' and shot.contacts == cushions and shot.residual[0] < 1e-9
    assert_lands(shot, brute_force(shot, {'object': (PUCK, START)}), GOAL)


@pytest.mark.slow
def test_a_box_banks_off_a_cushion_onto_its_goal():
    # A polygon strikes the cushion with one corner, or two one after the other.
    start, goal = Pose2D(0.0, 0.0, 0.3), Pose2D(0.4, 0.1, 0.8)
    shot = shots.bank_shot(BOX, STRIKER, start, goal, world(), ('x_max',), angle_tolerance=1e-6)
    assert_lands(shot, brute_force(shot, {'object': (BOX, start)}), goal)


def test_the_cushion_changes_both_velocity_and_spin():
    shot = shots.bank_shot(PUCK, STRIKER, START, GOAL, world(), ('y_max',), angle_tolerance=1e-6)
    ref = brute_force(shot, {'object': (PUCK, START)})
    hit = ref.events[0]
    assert hit['kind'] == 'cushion' and hit['impulse'][1] != 0.0     # friction: a spin kick
    # Least energy over the rotation branches: no other turn the same way costs less.
    other = shots.bank_shot(PUCK, STRIKER, START, Pose2D(GOAL.x, GOAL.y, GOAL.theta + 2 * math.pi),
                            world(), ('y_max',), angle_tolerance=1e-6)
    assert other.energy == pytest.approx(shot.energy, rel=1e-6)


def test_a_carom_sends_the_target_to_its_goal_and_the_cue_rests_clear():
    cue_start = Pose2D(-0.3, 0.05, 0.0)
    bodies = {'ring': (RING, cue_start), 'object': (PUCK, START)}
    shot = shots.carom(RING, cue_start, PUCK, START, GOAL, STRIKER, world(), angle_tolerance=1e-6,
                       cue_name='ring')
    assert shot.mode == 'carom' and shot.struck == 'ring' and shot.target == 'object'
    ref = brute_force(shot, bodies)
    assert_lands(shot, ref, GOAL)
    assert [e['kind'] for e in ref.events] == ['object']
    verdict, bounds = shots.play_shot(shot, STRIKER, EXACT, world(), bodies)
    assert verdict.clear and bounds.position < 1e-9
    x, y, _ = ref.poses['ring']
    assert math.hypot(x - GOAL.x, y - GOAL.y) > RING.radius + PUCK.radius


def test_a_carom_turns_its_target_only_through_the_contact_friction():
    cue_start = Pose2D(-0.3, 0.0, 0.0)
    turned = Pose2D(0.5, 0.0, 1.0)
    shot = shots.carom(RING, cue_start, PUCK, START, turned, STRIKER, world(),
                       angle_tolerance=1e-6)
    assert_lands(shot, brute_force(shot, {'cue': (RING, cue_start), 'object': (PUCK, START)}),
                 turned)
    frictionless = World(TABLE, {}, 0.02, None, 0.005, 0.9, 0.0)
    with pytest.raises(shots.ShotRefused, match='turns the object at best to 1 rad'):
        shots.carom(RING, cue_start, PUCK, START, turned, STRIKER, frictionless,
                    angle_tolerance=0.05)


def test_a_cue_touching_its_target_is_struck_along_the_line_of_centres():
    # At zero distance the seed had no direction, and the carom was refused as a cut
    # beyond 75° (a head-on one); the goal where the target stands likewise.
    cue_start = Pose2D(-RING.radius - PUCK.radius, 0.0, 0.0)
    bodies = {'cue': (RING, cue_start), 'object': (PUCK, START)}
    goal = Pose2D(0.4, 0.0, 0.0)
    shot = shots.carom(RING, cue_start, PUCK, START, goal, STRIKER, world(), angle_tolerance=0.5)
    assert_lands(shot, brute_force(shot, bodies), goal)
    with pytest.raises(shots.ShotRefused, match='the goal is where the object already is'):
        shots.carom(RING, cue_start, PUCK, START, START, STRIKER, world(), angle_tolerance=0.5)


def test_a_cut_beyond_the_limit_is_refused():
    behind = Pose2D(0.3, 0.0, 0.0)    # the target must go away from where the cue lies
    with pytest.raises(shots.ShotRefused, match='cut beyond'):
        shots.carom(RING, behind, PUCK, START, Pose2D(0.5, 0.0, 0.0), STRIKER, world(),
                    angle_tolerance=1.0)


def test_a_bank_shot_needs_a_table():
    with pytest.raises(shots.ShotRefused, match='needs a table'):
        shots.bank_shot(PUCK, STRIKER, START, GOAL, World(), ('x_max',), angle_tolerance=0.1)


def test_a_shot_that_would_touch_a_neighbour_is_refused():
    shot = shots.bank_shot(PUCK, STRIKER, START, GOAL, world(), ('y_max',), angle_tolerance=1e-6)
    # A post on the way back from the cushion, then one beside it within the margin.
    hit = shot.rests['object']
    mid = ((hit.x + 0.35) / 2.0, 0.35)
    for where, word in ((mid, 'meets post'), ((mid[0], mid[1] + 0.056), 'passes within')):
        w = world({'post': (POST, Pose2D(*where, 0.0))})
        verdict, _ = shots.play_shot(shot, STRIKER, EXACT, w, {'object': (PUCK, START)})
        if verdict.clear:
            continue                     # the path does not pass there: nothing to say
        assert word in verdict.reason or 'meets post' in verdict.reason
        assert verdict.blocker == 'post'
    w = world({'post': (POST, Pose2D(*mid, 0.0))})
    assert not shots.play_shot(shot, STRIKER, EXACT, w, {'object': (PUCK, START)})[0].clear


def test_the_error_bounds_grow_through_the_cushion_and_bound_the_draws():
    shot = shots.bank_shot(PUCK, STRIKER, START, GOAL, world(), ('y_max',), angle_tolerance=1e-6)
    bodies = {'object': (PUCK, START)}
    exact = shots.play_shot(shot, STRIKER, EXACT, world(), bodies)[1]
    noisy = shots.play_shot(shot, STRIKER, NOISY, world(), bodies)[1]
    wider = shots.play_shot(shot, STRIKER, ErrorModel(0.04, 0.02, 0.01), world(), bodies)[1]
    assert exact.position < 1e-9 and 0.0 < noisy.position < wider.position
    assert not noisy.proved


def test_what_is_not_known_of_the_cushion_widens_a_bank_shot_s_bounds_and_not_a_carom_s():
    shot = shots.bank_shot(PUCK, STRIKER, START, GOAL, world(), ('y_max',), angle_tolerance=1e-6)
    bodies = {'object': (PUCK, START)}
    cushion = world().with_contacts((0.8, 0.2), (0.9, 0.1), ((0.05, 0.05), (0.0, 0.0)))
    objects = world().with_contacts((0.8, 0.2), (0.9, 0.1), ((0.0, 0.0), (0.05, 0.05)))
    unsure = shots.play_shot(shot, STRIKER, EXACT, cushion, bodies)[1]
    assert unsure.position > 1e-3                   # e ± 0.05 moves the rest by millimetres
    assert shots.play_shot(shot, STRIKER, EXACT, objects, bodies)[1].position < 1e-9
    # Played alone, the cushion's e at its corners: the bounds hold each of them.
    for e in (0.75, 0.85):
        out = shots.play_strike(world().with_contacts((e, 0.2), (0.9, 0.1)), bodies, 'object',
                                STRIKER, shot.plan.strike)
        rest = out.poses['object']
        assert math.hypot(rest.x - GOAL.x, rest.y - GOAL.y) <= unsure.position + 1e-12


def test_the_newton_solve_is_exact_in_position_and_least_squares_in_rotation():
    a = np.array([[1.0, 0.2, 0.0], [0.1, 1.0, 0.3], [0.0, 0.0, 0.0]])

    def forward(xi):                  # the rotation row cannot be moved: no exact solution
        return a @ xi + np.array([0.0, 0.0, 0.5])
    seed = np.array([0.1, 0.1, 0.0])
    xi, r = shots.solve_twist(forward, seed, (0.3, -0.2, 0.0), 0.02, 10.0)
    assert math.hypot(r[0], r[1]) < 1e-10 and r[2] == pytest.approx(0.5)
    b = a + np.array([[0, 0, 0], [0, 0, 0], [0.0, 0.5, 1.0]])
    xi, r = shots.solve_twist(lambda xi: b @ xi, seed, (0.3, -0.2, 0.7), 0.02, 10.0)
    assert np.abs(r).max() < 1e-10
    # The spin stays within |ω| ≤ 10 |v| whatever rotation is asked for.
    for theta in (5.0, 50.0, -500.0):
        xi, r = shots.solve_twist(lambda xi: b @ xi, seed, (0.3, -0.2, theta), 0.02, 10.0)
        assert math.hypot(r[0], r[1]) < 1e-10
        assert abs(xi[2]) <= 10.0 * math.hypot(xi[0], xi[1]) * (1.0 + 1e-12)


# -- in the planner ------------------------------------------------------------------------------
TOL = {'position_tolerance': 0.02, 'angle_tolerance': 0.2, 'max_strikes': 4}


def test_a_blocked_goal_is_banked_when_the_bank_shot_does_it_in_one_strike():
    w = world({'post': (POST, Pose2D(0.25, 0.05, 0.0))})
    gp = plan_goal_in_world(PUCK, STRIKER, START, GOAL, EXACT, w, **TOL)
    assert gp.mode == 'bank' and gp.verdict.single == 'yes' and not gp.slides_free
    shot, = gp.strikes
    ref = brute_force(shots.Shot('bank', 'object', 'object', shot, (), {}, GOAL, shot.energy),
                      {'object': (PUCK, START)}, w.neighbours)
    x, y, _ = ref.poses['object']
    assert math.hypot(x - GOAL.x, y - GOAL.y) < LAND
    assert all('post' not in e['names'] for e in ref.events)


def test_an_object_out_of_reach_is_moved_by_a_carom():
    reach = ((-0.98, -0.52), (-0.3, -0.52), (-0.3, 0.52), (-0.98, 0.52))
    w = world({'ring': (RING, Pose2D(-0.4, 0.05, 0.0))}, reach=reach)
    gp = plan_goal_in_world(PUCK, STRIKER, START, GOAL, NOISY, w,
                            **{**TOL, 'angle_tolerance': 0.5})
    assert gp.mode == 'carom' and 'out of reach' in gp.verdict.reason
    plan, = gp.strikes
    assert plan.strike.contact[0] < -0.3                     # the ring, inside the reach
    bodies = {'ring': (RING, Pose2D(-0.4, 0.05, 0.0)), 'object': (PUCK, START)}
    ref = brute_force(shots.Shot('carom', 'ring', 'object', plan, ('object',), {}, GOAL,
                                 plan.energy), bodies)
    x, y, _ = ref.poses['object']
    assert math.hypot(x - GOAL.x, y - GOAL.y) < LAND


def test_a_carom_s_cue_rests_off_the_goals_asked_for_and_within_reach_of_its_own():
    reach = ((-0.98, -0.52), (-0.3, -0.52), (-0.3, 0.52), (-0.98, 0.52))
    cue = Pose2D(-0.4, 0.05, 0.0)
    w = world({'ring': (RING, cue)}, reach=reach)
    shot, _ = shots.plan_caroms(PUCK, STRIKER, START, GOAL, EXACT, w, angle_tolerance=0.5)
    rest = shot.rests['ring']
    assert rest.x - RING.radius > -0.3                  # the cue ends beyond the reach
    # Had the user asked a pose of the ring, it could not be struck for: the carom is refused.
    with pytest.raises(shots.ShotRefused, match='ring would come to rest out of reach'):
        shots.plan_caroms(PUCK, STRIKER, START, GOAL, EXACT,
                          replace(w, goals={'ring': Pose2D(-0.7, -0.2, 0.0)}), angle_tolerance=0.5)
    # A third object's goal where the cue would rest refuses it too; one elsewhere does not.
    post = {'ring': (RING, cue), 'post': (POST, Pose2D(-0.8, 0.4, 0.0))}
    on_rest = replace(world(post), goals={'post': rest})
    with pytest.raises(shots.ShotRefused, match="from post's goal"):
        shots.plan_caroms(PUCK, STRIKER, START, GOAL, EXACT, on_rest, angle_tolerance=0.5)
    elsewhere = replace(world(post), goals={'post': Pose2D(-0.8, -0.4, 0.0)})
    other, _ = shots.plan_caroms(PUCK, STRIKER, START, GOAL, EXACT, elsewhere,
                                 angle_tolerance=0.5)
    assert other.energy == pytest.approx(shot.energy, rel=1e-9)


def test_unplanned_counts_the_contacts_no_plan_asked_for():
    def hit(a, b):
        return Contact(0.0, 'cushion', (a, b), (0.0, 0.0), (1.0, 0.0), (0.0, 0.0))
    planned = (('puck', 'y_max'), ('puck', 'x_max'))
    twice = [hit('puck', 'y_max'), hit('puck', 'y_max'), hit('puck', 'x_max')]
    assert shots.unplanned(twice, planned) == 0          # two corners, one cushion
    assert shots.unplanned([hit('puck', 'x_max')], ()) == 1
    assert shots.unplanned(twice + [hit('puck', 'ring')], planned) == 1
    assert shots.unplanned([hit('puck', 'ring'), *twice[1:]], planned) == 1
    # A planned cushion met again after an unplanned contact is no run of the planned one.
    again = [hit('puck', 'y_max'), hit('puck', 'ring'), hit('puck', 'y_max')]
    assert shots.unplanned(again, (('puck', 'y_max'),)) == 2


def test_a_neighbour_a_hair_beyond_the_cushion_does_not_block_every_shot():
    # A tracked pose 0.1 mm into the cushion, far from the play: the shot is still checked
    # against it (its clearance), and found.
    w = world({'ring': (RING, Pose2D(-0.7, -0.52 + RING.radius - 1e-4, 0.0)),
               'post': (POST, Pose2D(0.25, 0.05, 0.0))})
    shot, _ = shots.plan_bank_shots(PUCK, STRIKER, START, GOAL, EXACT, w, angle_tolerance=0.2,
                                    cushions=(1,))
    assert shot.residual[0] < 1e-9


def test_a_striker_without_friction_banks_with_the_spin_it_can_give():
    smooth = Striker(friction=0.0)       # no spin at all: the cushion's friction turns it
    goal = Pose2D(0.5, 0.1, 0.0)
    slick = World(Table(BOUNDS, 0.8, 0.0), {}, 0.02, None, 0.005, 0.9, 0.1)
    for w, tolerance in ((slick, 0.2), (slick, 4.0), (world(), 4.0)):
        shot = shots.bank_shot(PUCK, smooth, START, goal, w, ('y_max',),
                               angle_tolerance=tolerance)
        assert shot.residual[0] < 1e-9 and shot.plan.omega0 == pytest.approx(0.0, abs=1e-9)
    with pytest.raises(shots.ShotRefused, match='turns the object at best to 0.229'):
        shots.bank_shot(PUCK, smooth, START, goal, world(), ('y_max',), angle_tolerance=0.2)


@pytest.mark.parametrize('call, word', [
    (lambda: shots.bank_shot(PUCK, STRIKER, START, GOAL, world(), ('y_max',),
                             angle_tolerance=math.nan), 'angle_tolerance'),
    (lambda: shots.bank_shot(PUCK, STRIKER, START, GOAL, world(), ('nope',),
                             angle_tolerance=0.1), 'cushions must name'),
    (lambda: shots.bank_shot(PUCK, STRIKER, START, GOAL, world(), (), angle_tolerance=0.1),
     'cushions must name'),
    (lambda: shots.plan_bank_shots(PUCK, STRIKER, START, GOAL, EXACT,
                                   world({'object': (POST, Pose2D(0.3, 0.3, 0.0))}),
                                   angle_tolerance=0.1), 'named'),
    (lambda: shots.carom(RING, Pose2D(-0.3, 0.0, 0.0), PUCK, START, GOAL, STRIKER, world(),
                         angle_tolerance=-1.0), 'angle_tolerance'),
])
def test_bad_arguments_are_refused_naming_them(call, word):
    with pytest.raises(ValueError, match=word):
        call()
