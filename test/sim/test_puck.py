"""
The simulated puck builds its tables before it plays: no first strike blocks (issue 15).

A barbell's or a polygon's first strike used to build the far-field wrench table and the
equivalent disc (0.1–0.7 s here, more on a busy machine) while the sim's timers waited, so
the planner saw its pose stream fall silent.  The tests count what a strike builds (the
classes behind those tables, wrapped to count their constructions): nothing, after warm-up.
"""
import math

from impulse_ros.mechanics import ErrorModel, PlanarObject, Pose2D, SlidingObject, Striker
from impulse_ros.mechanics.planar import object as planar_object, support
from impulse_ros.mechanics.scene import Table
from impulse_ros.mechanics.symmetric import slide_table
from impulse_ros.sim import SimulatedPuck
import pytest
from rclpy.parameter import Parameter

STRIKER = Striker(0.3, 0.5, 3.0)
BOX = [(-0.06, -0.02), (0.06, -0.02), (0.06, 0.02), (-0.06, 0.02)]
SLIDE_TABLE = 'SlideTable'   #: the symmetric tables' class (an equivalent disc's among them)


def barbell():
    return PlanarObject.barbell(0.2, 0.12, mass_ratio=0.3, end_radius=0.02, friction=0.36)


def box(vertices=BOX):
    return PlanarObject.polygon(vertices, 0.2, friction=0.36)


@pytest.fixture
def builds(monkeypatch):
    """Count constructions of what is built lazily: wrench tables, equivalent discs, tables."""
    counts = {'wrench': 0, 'disc': 0, 'slide': 0}

    def counted(cls, key):
        class Counted(cls):
            def __init__(self, *args, **kwargs):
                counts[key] += 1
                super().__init__(*args, **kwargs)
        return Counted
    monkeypatch.setattr(support, 'WrenchTable', counted(support.WrenchTable, 'wrench'))
    monkeypatch.setattr(planar_object, 'SlidingObject',
                        counted(planar_object.SlidingObject, 'disc'))
    monkeypatch.setattr(slide_table, SLIDE_TABLE, counted(getattr(slide_table, SLIDE_TABLE),
                                                          'slide'))
    return counts


def strike_several(puck, n=4):
    """Strike the puck at rest at the origin ``n`` times, each on a slightly other contact."""
    obj = puck.obj
    for k in range(n):
        puck.teleport(Pose2D(0.0, 0.0, 0.0))
        contact, _ = obj.boundary_point(Pose2D(0.0, 0.0, 0.0), (-obj.radius, 0.002 * k),
                                        obj.radius)
        puck.strike(0.0, contact, (0.8, 0.1))


@pytest.mark.parametrize('make', [barbell, box], ids=['barbell', 'polygon'])
def test_the_first_strike_builds_nothing(make, builds):
    puck = SimulatedPuck(make(), STRIKER, Pose2D(0.0, 0.0, 0.0))
    assert builds['disc'] == 1   # the warm-up built the equivalent disc, once
    before = dict(builds)
    strike_several(puck)
    assert builds == before


@pytest.mark.parametrize('make', [barbell, box], ids=['barbell', 'polygon'])
def test_a_new_object_is_warmed_up_when_configured(make, builds):
    puck = SimulatedPuck(make(), STRIKER, Pose2D(0.0, 0.0, 0.0))
    puck.configure(make(), STRIKER)                # a new object, as a parameter set makes
    before = dict(builds)
    strike_several(puck)
    assert builds == before


def test_friction_noise_shares_the_tables_instead_of_building_them_per_strike(builds):
    puck = SimulatedPuck(box(), STRIKER, Pose2D(0.0, 0.0, 0.0),
                         noise=ErrorModel(friction_spread=0.2), seed=3)
    obj = puck.obj
    for mu in (0.3, 0.41, 0.5):                    # what the noise makes per strike
        surface = obj.with_friction(mu)
        assert surface.table is obj.table
        assert surface.equivalent_disc().table is obj.equivalent_disc().table
    before = dict(builds)
    strike_several(puck, 6)
    assert builds == before


def test_configuring_the_same_object_keeps_it():
    obj = box()
    puck = SimulatedPuck(obj, STRIKER, Pose2D(0.0, 0.0, 0.0))
    puck.configure(obj, Striker(0.4, 0.3, 2.0), ErrorModel(friction_spread=0.1))
    assert puck.obj is obj and puck.striker.restitution == 0.3
    assert puck.noise.friction_spread == 0.1


@pytest.mark.usefixtures('ros')
@pytest.mark.ros
def test_the_sim_node_warms_its_object_at_start_and_at_a_set(builds):
    from impulse_ros.nodes.sim_puck_node import SimPuckNode
    node = SimPuckNode(parameter_overrides=[Parameter('object.support', value='polygon'),
                                            Parameter('object.mass', value=0.2)])
    try:
        before = dict(builds)
        strike_several(node.puck)
        assert builds == before
        before = node.puck.obj
        (res,) = node.set_parameters([Parameter('sim.publish_rate', value=40.0)])
        assert res.successful and node.puck.obj is before   # no new object: no new tables
        wider = [-0.05, -0.03, 0.05, -0.03, 0.05, 0.03, -0.05, 0.03]
        (res,) = node.set_parameters([Parameter('object.vertices', value=wider)])
        assert res.successful, res.reason
        assert node.puck.obj is not before
        assert node.puck.obj.radius == pytest.approx(0.0583, abs=1e-4)
        before = dict(builds)
        strike_several(node.puck)
        assert builds == before
    finally:
        node.destroy_node()


def test_a_strike_plays_the_whole_scene_every_contact_and_cushion():
    ring = SlidingObject(0.17, 0.03165, support='ring')
    sim = SimulatedPuck(ring, Striker(), Pose2D(0.0, 0.0, 0.0))
    sim.set_surroundings(Table((-0.98, -0.52, 0.98, 0.52)), {'other': (ring,
                                                                       Pose2D(0.4, 0.0, 0.0))})
    sim.strike(0.0, (-0.03165, 0.0), (2.0, 0.0))
    t = 0.0
    while sim.sliding:
        t += 0.01
        sim.advance(t)
    kinds = [(c.kind, c.names) for _, c in sim.contacts]
    assert kinds[0] == ('object', ('puck', 'other'))     # head on: the other takes the blow
    assert ('cushion', ('other', 'x_max')) in kinds       # and bounces off the far cushion
    assert sim.neighbours['other'][1].x < 0.98 - 0.03165 + 1e-9
    assert sim.pose.x > 0.0


def test_surroundings_that_overlap_are_refused():
    ring = SlidingObject(0.17, 0.03165, support='ring')
    sim = SimulatedPuck(ring, Striker(), Pose2D(0.0, 0.0, 0.0))
    with pytest.raises(ValueError, match='overlaps'):
        sim.set_surroundings(None, {'other': (ring, Pose2D(0.05, 0.0, 0.0))})


def test_a_teleport_off_the_table_or_onto_another_object_is_refused_and_moves_nothing():
    # Both were taken, and the next strike failed over something else.
    ring = SlidingObject(0.17, 0.03165, support='ring')
    sim = SimulatedPuck(ring, Striker(), Pose2D(0.0, 0.0, 0.0))
    sim.set_surroundings(Table((-0.98, -0.52, 0.98, 0.52)), {'other': (ring,
                                                                       Pose2D(0.4, 0.0, 0.0))})
    with pytest.raises(ValueError, match="'other' overlaps 'puck'"):
        sim.teleport(Pose2D(0.4, 0.01, 0.0))
    with pytest.raises(ValueError, match="'other' at .* beyond the table edge x_max"):
        sim.teleport(Pose2D(5.0, 0.0, 0.0), 'other')
    assert sim.pose == Pose2D(0.0, 0.0, 0.0) and sim.neighbours['other'][1].x == 0.4
    sim.teleport(Pose2D(0.98 - 0.03165, 0.0, 0.0), 'other')      # touching the cushion
    assert sim.neighbours['other'][1].x == 0.98 - 0.03165


def test_the_striker_hits_whichever_object_the_contact_is_on():
    ring = SlidingObject(0.17, 0.03165, support='ring')
    sim = SimulatedPuck(ring, Striker(), Pose2D(0.0, 0.0, 0.0))
    sim.set_surroundings(Table((-0.98, -0.52, 0.98, 0.52)),
                         {'other': (box(), Pose2D(0.3, 0.2, 0.5))})
    rim = Pose2D(0.3, 0.2, 0.5).apply((-0.06, 0.0))          # the box's −x face
    name, body, (point, normal) = sim.struck(rim)
    assert name == 'other' and math.dist(point, rim) < 1e-12
    assert normal == pytest.approx(0.5) and sim.inward_normal(rim) == pytest.approx(0.5)
    sim.strike(0.0, rim, (0.6 * math.cos(0.5), 0.6 * math.sin(0.5)))
    t = 0.0
    while sim.sliding:
        t += 0.01
        sim.advance(t)
    assert sim.last_struck == 'other' and sim.contacts == []
    assert sim.pose == Pose2D(0.0, 0.0, 0.0)                 # the puck was not touched
    moved = sim.state_of('other')[0]
    assert math.hypot(moved.x - 0.3, moved.y - 0.2) > 0.05
    assert sim.struck((0.6, -0.3)) is None                   # on no object
    with pytest.raises(ValueError, match="on no object's boundary"):
        sim.strike(t, (0.6, -0.3), (0.5, 0.0))


def test_a_slide_passed_over_in_one_step_ends_at_its_rest_unsampled():
    ring = SlidingObject(0.17, 0.038, support='ring', friction=0.25)
    start = Pose2D(0.1, -0.2, 0.4)
    struck = []
    for step in (0.001, 10.0):                       # sampled along the way; passed over
        sim = SimulatedPuck(ring, Striker(), start)
        velocity = (1.2 * math.cos(0.4), 1.2 * math.sin(0.4))
        _, duration = sim.strike(0.0, start.apply((-0.038, 0.01)), velocity)
        slide, t = sim.slide, 0.0
        while sim.sliding:
            t += step
            sim.advance(t)
        struck.append((slide.sampled, sim.pose, sim.velocity, sim.omega))
        assert sim.pose == slide.out.rest and t >= duration
    assert struck[0][0] and not struck[1][0]
    assert struck[0][1:] == struck[1][1:] == (struck[0][1], (0.0, 0.0), 0.0)


def test_ends_at_is_when_the_slide_or_the_scene_comes_to_rest():
    ring = SlidingObject(0.17, 0.03165, support='ring')
    for table, others in ((None, {}), (Table((-0.98, -0.52, 0.98, 0.52)),
                                       {'other': (ring, Pose2D(0.4, 0.0, 0.0))})):
        sim = SimulatedPuck(ring, Striker(), Pose2D(0.0, 0.0, 0.0))
        sim.set_surroundings(table, others)
        assert sim.ends_at is None
        _, duration = sim.strike(2.5, (-0.03165, 0.0), (2.0, 0.0))
        assert sim.ends_at == 2.5 + duration
        assert not sim.advance(math.nextafter(sim.ends_at, 0.0)) and sim.sliding
        assert sim.advance(sim.ends_at) and sim.ends_at is None


def test_a_slide_whose_samples_fail_ends_at_its_rest_and_raises_nothing(monkeypatch):
    ring = SlidingObject(0.17, 0.038, support='ring', friction=0.25)
    start = Pose2D(0.1, -0.2, 0.4)
    sim = SimulatedPuck(ring, Striker(), start)
    velocity = (1.2 * math.cos(0.4), 1.2 * math.sin(0.4))
    sim.strike(0.0, start.apply((-0.038, 0.01)), velocity)

    def fails(*args, **kwargs):
        raise ValueError('no samples')
    monkeypatch.setattr(sim.slide.obj, 'trajectory_twist', fails)
    rest = sim.slide.out.rest
    assert sim.advance(0.01) and sim.pose == rest and not sim.sliding


def test_the_slide_between_samples_is_the_exact_one_to_ten_nanometres():
    ring = SlidingObject(0.17, 0.038, support='ring', friction=0.25)
    sim = SimulatedPuck(ring, Striker(), Pose2D(0.1, -0.2, 0.4))
    hit, duration = sim.strike(0.0, Pose2D(0.1, -0.2, 0.4).apply((-0.038, 0.01)),
                               (1.2 * math.cos(0.4), 1.2 * math.sin(0.4)))
    twist = sim.slide.out.twist
    fine = ring.trajectory_twist(*twist, n=4001)     # an independent, ten times denser sampling
    for k in range(37, 4000, 97):                    # mostly between the sim's 400 samples
        sim.advance(float(fine.t[k]))
        exact = Pose2D(0.1, -0.2, 0.4).compose(Pose2D(fine.x[k], fine.y[k], fine.theta[k]))
        assert sim.pose.distance_to(exact) < 1e-8 and sim.pose.angle_error(exact) < 1e-7
    sim.advance(duration)
    assert not sim.sliding
