"""The nodes on a table with cushions and a neighbour: strikes keep clear, or goals are refused."""
import math

from geometry_msgs.msg import Pose2D as Pose2DMsg
from impulse_ros.mechanics import Pose2D
from nav_msgs.msg import Odometry
import pytest
from rclpy.exceptions import InvalidParameterValueException
from rclpy.parameter import Parameter
from ros_harness import Loop

pytestmark = pytest.mark.usefixtures('ros')

TABLE = {'table.bounds': [-0.98, -0.52, 0.98, 0.52], 'object.radius': 0.03165,
         'neighbours.names': ['ring'], 'neighbours.ring.radius': 0.03165,
         'neighbours.ring.initial_x': 0.3, 'neighbours.ring.initial_y': 0.0}


@pytest.fixture
def loop():
    lp = Loop(**TABLE, **{'planner.learn': False})
    yield lp
    lp.close()


def test_a_goal_behind_the_neighbour_is_reached_without_moving_it(loop):
    seen, odom = [], []
    loop.client.create_subscription(Pose2DMsg, 'neighbours/ring/pose', seen.append, 10)
    loop.client.create_subscription(Odometry, 'neighbours/ring/odom', odom.append, 10)
    loop.wait_connected()
    out = loop.goal(0.6, 0.0, 0.5)
    assert out['state'] == 'succeeded', out
    assert float(out['position_error']) <= 0.005
    assert loop.spin_until(lambda: seen and odom, 5.0)
    ring = odom[-1].pose.pose.position
    assert math.hypot(ring.x - 0.3, ring.y) < 1e-9 and odom[-1].child_frame_id == 'ring'
    assert math.hypot(seen[-1].x - 0.3, seen[-1].y) < 1e-9
    assert loop.planner.logic.world.neighbours['ring'][1].x == pytest.approx(0.3)


def test_a_neighbour_goal_moves_that_neighbour_and_its_status_names_it(loop):
    loop.wait_connected()
    out = loop.goal(0.5, 0.25, 1.0, subject='ring')
    assert out['state'] == 'succeeded' and out['object'] == 'ring', out
    ring = loop.sim.puck.state_of('ring')[0]
    assert math.hypot(ring.x - 0.5, ring.y - 0.25) <= 0.005
    assert loop.sim.puck.pose == Pose2D(0.0, 0.0, 0.0)   # the puck stayed where it started
    assert loop.sim.puck.contacts == []


def test_goals_for_the_neighbour_and_the_puck_are_both_kept_and_reached(loop):
    loop.wait_connected()
    loop.client.send(0.6, -0.3, 0.0, 'ring')
    assert loop.spin_until(lambda: any(s['object'] == 'ring' for s in loop.client.statuses),
                           5.0)
    ring_goal = loop.client.statuses[-1]['goal_id']
    out = loop.goal(-0.4, 0.2, 0.0)
    assert out['state'] == 'succeeded' and out['object'] == 'puck', out
    ends = [s for s in loop.client.statuses if s['goal_id'] == ring_goal and s['state'] in
            ('succeeded', 'failed', 'rejected', 'preempted')]
    assert ends and ends[0]['state'] == 'succeeded', ends     # kept, not preempted
    ring = loop.sim.puck.state_of('ring')[0]
    assert math.hypot(ring.x - 0.6, ring.y + 0.3) <= 0.005
    assert loop.sim.puck.contacts == []


def test_a_goal_on_the_neighbour_is_rejected_naming_it(loop):
    loop.wait_connected()
    out = loop.goal(0.31, 0.0, 0.0)
    assert out['state'] == 'rejected' and out['reason'].startswith('blocked: ')


def test_a_goal_off_the_table_is_rejected(loop):
    loop.wait_connected()
    out = loop.goal(1.2, 0.0, 0.0)
    assert out['state'] == 'rejected' and 'off the table' in out['reason']


def test_a_moved_neighbour_is_where_the_planner_plans_around(loop):
    loop.wait_connected()
    pub = loop.client.create_publisher(Pose2DMsg, 'neighbours/ring/set_pose', 10)
    assert loop.spin_until(lambda: pub.get_subscription_count() > 0, 5.0)
    pub.publish(Pose2DMsg(x=0.0, y=0.3, theta=0.0))
    world = loop.planner.logic.world
    assert loop.spin_until(
        lambda: abs(loop.planner.logic.world.neighbours['ring'][1].y - 0.3) < 1e-9, 5.0), world
    out = loop.goal(0.0, 0.45, 0.0)      # the ring now stands on the way: round it, or bank
    assert out['state'] == 'succeeded', out
    assert all(c.kind == 'cushion' for _, c in loop.sim.puck.contacts)
    assert loop.sim.puck.state_of('ring')[0].distance_to(Pose2D(0.0, 0.3, 0.0)) < 1e-9


@pytest.mark.parametrize('name, pose, says', [
    ('ring', (0.01, 0.0), 'overlaps'),
    ('puck', (5.0, 3.0), 'beyond the table edge'),
    ('puck', (0.28, 0.0), 'overlaps')])
def test_a_teleport_off_the_table_or_onto_another_object_is_ignored(loop, capfd, name,
                                                                    pose, says):
    """As the sim refuses such a scene as parameters, it refuses it as a set_pose."""
    sim = loop.sim
    topic = 'sim/set_pose' if name == 'puck' else f'neighbours/{name}/set_pose'
    before = sim.puck.state_of(name)[0]
    sim._on_set_pose(Pose2DMsg(x=pose[0], y=pose[1], theta=0.0), name)
    out = capfd.readouterr()
    said = [ln for ln in (out.out + out.err).splitlines() if f'{topic} ignored' in ln]
    assert said and says in said[0], out
    assert sim.puck.state_of(name)[0] == before


@pytest.mark.parametrize('name', ['bad name', '1', 'é', 'x²', 'n' * 65, '_x'])
@pytest.mark.parametrize('node', ['planner', 'sim'])
def test_a_neighbour_name_that_is_no_ros_name_is_refused_at_start(name, node):
    """Every name rcl would refuse in neighbours/<name>/… is refused first, as configuration."""
    if node == 'planner':
        from impulse_ros.nodes.planner_node import PlannerNode as Node
    else:
        from impulse_ros.nodes.sim_puck_node import SimPuckNode as Node
    with pytest.raises((ValueError, InvalidParameterValueException), match='neighbours.names'):
        Node(parameter_overrides=[Parameter('neighbours.names', value=[name])])


def test_an_object_out_of_the_striker_s_reach_is_moved_by_a_carom():
    # The striker reaches the left third of the table only: the ring lies in it, the puck not.
    reach = [-0.98, -0.52, -0.327, -0.52, -0.327, 0.52, -0.98, 0.52]
    lp = Loop(**{**TABLE, 'neighbours.ring.initial_x': -0.6, 'neighbours.ring.initial_y': 0.05,
                 'striker.reach': reach, 'planner.learn': False})
    try:
        lp.wait_connected()
        out = lp.goal(0.5, 0.1, 0.3)
        assert out['state'] == 'succeeded', out
        assert float(out['position_error']) <= 0.005
        ring = lp.sim.puck.state_of('ring')[0]
        assert ring.distance_to(Pose2D(-0.6, 0.05, 0.0)) > 0.1      # the cue moved
        assert [c.names for _, c in lp.sim.puck.contacts] == [('puck', 'ring')]
        assert lp.sim.puck.last_struck == 'ring'
    finally:
        lp.close()


def learnt(models):
    """Return the model statuses that say a shot taught the contacts."""
    return [m for m in models if int(m.get('contact_updates', 0)) > 0]


def test_learning_on_an_unknown_table_reaches_the_cushions_over_dds():
    """The real tracker, an unknown surface, striker and cushions: the model names them all."""
    truth = {'sim.pose_noise.position': 5e-4, 'sim.pose_noise.angle': 5e-3,
             'sim.pose_dropout': 0.05, 'surface.friction': 0.32, 'striker.restitution': 0.35,
             'striker.friction': 0.42, 'table.restitution': 0.65, 'table.friction': 0.3}
    lp = Loop(sim_params=truth, **TABLE, **{'sim.time_scale': 5.0, 'sim.publish_rate': 100.0})
    try:
        lp.wait_connected()
        # Behind the ring and back: the first strikes teach the surface, then bank shots.
        for goal in ((0.6, 0.0, 0.5), (-0.1, 0.05, 0.0), (0.65, -0.05, 1.0)):
            out = lp.goal(*goal, timeout=60)
            assert out['state'] == 'succeeded', out
            if lp.spin_until(lambda: learnt(lp.client.models), 2.0):
                break
        assert learnt(lp.client.models), 'no shot was learnt from'
        last = learnt(lp.client.models)[-1]
        for key in ('table.restitution', 'table.friction', 'scene.restitution',
                    'scene.friction'):
            assert float(last[key + '_sigma']) > 0.0
        e_c, sigma = float(last['table.restitution']), float(last['table.restitution_sigma'])
        assert abs(e_c - 0.65) <= 3.0 * sigma + 0.005 and sigma < 0.03
        assert abs(float(last['surface.friction']) - 0.32) < 0.02
    finally:
        lp.close()
