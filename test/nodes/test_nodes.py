import json
import math
import os
import subprocess
import sys
import time

from geometry_msgs.msg import Pose2D as Pose2DMsg
from geometry_msgs.msg import PoseStamped, TwistStamped
from impulse_ros import config
from impulse_ros.nodes.planner_node import PlannerNode
from impulse_ros.nodes.sim_puck_node import SimPuckNode
from nav_msgs.msg import Odometry
import numpy as np
import pytest
from rclpy.exceptions import InvalidParameterValueException
from rclpy.parameter import Parameter
from rogue import NS, Rig
from ros_harness import Loop


pytestmark = pytest.mark.usefixtures('ros')


@pytest.fixture
def loop(request):
    lp = Loop(**getattr(request, 'param', {}))
    yield lp
    lp.close()


OBJECTS = {
    'ring': {'object.support': 'ring'},
    'disc': {'object.support': 'disc', 'object.mass': 0.1, 'object.radius': 0.05},
    'annulus': {
        'object.support': 'annulus',
        'object.support_inner_radius': 0.025,
        'object.radius': 0.04,
        'object.inertia': 0.2 * 0.04**2 * 0.6,
        'object.mass': 0.2,
    },
}


def _check(out, tol_p=0.005, tol_a=0.05):
    assert out['state'] == 'succeeded', out
    assert float(out['position_error']) <= tol_p and float(out['angle_error']) <= tol_a


@pytest.mark.parametrize('loop', list(OBJECTS.values()), ids=list(OBJECTS), indirect=True)
def test_goals_reached_for_each_support(loop):
    loop.wait_connected()
    _check(loop.goal(0.4, 0.1, 0.8))
    two = loop.goal(0.41, 0.1, 2.8)  # turning 2 rad over 1 cm: outside the friction cone
    _check(two)
    assert int(two['strike']) == 2
    _check(loop.goal(-0.2, -0.3, -1.0))
    assert loop.max_command_speed() <= 3.0


@pytest.mark.parametrize(
    'loop',
    [
        {
            'sim.noise.friction_spread': 0.05,
            'sim.noise.speed': 0.02,
            'sim.noise.direction': 0.01,
            'sim.noise.seed': 7,
            'planner.error.friction_spread': 0.05,
            'planner.error.speed': 0.02,
            'planner.error.direction': 0.01,
            'planner.max_strikes': 10,
            'planner.learn': False,   # the configured error model alone sets the verdicts
        }
    ],
    indirect=True,
)
def test_noisy_closed_loop_converges(loop):
    loop.wait_connected()
    for goal in ((0.6, 0.2, 1.0), (0.1, -0.2, -2.0)):
        out = loop.goal(*goal, timeout=60)
        _check(out)
        first = next(s for s in loop.client.history() if s['state'] == 'striking')
        # The proved worst case (issue 8) holds for the strikes actually made.
        assert first['performability_multi'] == 'yes'
        assert int(out['strike']) <= int(first['strikes_bound'])
    statuses = [s for s in loop.client.statuses if s['state'] == 'striking']
    assert all(float(s['error_bound_position']) > 0 for s in statuses)
    assert {'no', 'maybe', 'yes'} >= {s['performability_single'] for s in statuses}
    # The first, long strike cannot promise 5 mm under these errors: the paper's "maybe" (a).
    assert statuses[0]['performability_single'] == 'maybe'
    assert statuses[0]['performability_single_case'] == 'a'


def test_errors_that_do_not_contract_get_maybe():
    """Under large errors no strike count can be promised: several strikes say 'maybe'."""
    from impulse_ros.mechanics import ErrorModel, plan_goal, Pose2D
    values = {s.name: s.default for s in config.OBJECT + config.PLANNER + config.SIM}
    goal_plan = plan_goal(config.make_object(values), config.make_striker(values),
                          Pose2D(0.0, 0.0, 0.0), Pose2D(0.6, 0.2, 1.0),
                          ErrorModel(0.05, 0.05, 0.03), position_tolerance=0.005,
                          angle_tolerance=0.05, max_strikes=10)
    assert goal_plan.verdict.multi == 'maybe' and 'do not contract' in goal_plan.verdict.reason


def test_goal_within_tolerance_needs_no_strike(loop):
    loop.wait_connected()
    out = loop.goal(0.001, 0.0, 0.01)
    _check(out)
    assert out['strike'] == '0' and loop.commands == []


def test_new_goal_preempts(loop):
    loop.wait_connected()
    loop.client.send(0.5, 0.0, 0.0)
    assert loop.spin_until(lambda: any(s['state'] == 'sliding' for s in loop.client.history()), 10)
    first = loop.client.history()[0]['goal_id']
    out = loop.goal(0.3, 0.3, 1.0)
    _check(out)
    assert any(s['goal_id'] == first and s['state'] == 'preempted' for s in loop.client.statuses)


@pytest.mark.parametrize(
    'loop', [{'striker.max_speed': 0.8, 'planner.max_strikes': 3}], indirect=True
)
def test_bad_goals_are_reported_and_the_node_survives(loop):
    loop.wait_connected()
    out = loop.goal(float('nan'), 0.0, 0.0)
    assert out['state'] == 'rejected' and 'malformed' in out['reason']
    out = loop.goal(0.0, float('inf'), 0.0)
    assert out['state'] == 'rejected'
    out = loop.goal(50.0, 0.0, 0.0)  # beyond 3 strikes at 0.8 m/s
    assert out['state'] == 'rejected' and 'unreachable' in out['reason']
    out = loop.goal(1.7e308, -1.7e308, 0.0)  # distance overflows
    assert out['state'] == 'rejected'
    _check(loop.goal(0.05, 0.02, 0.3))  # and it still works
    assert 0.0 < loop.max_command_speed() <= 0.8


@pytest.mark.parametrize('loop', [{'planner.max_strikes': 1}], indirect=True)
def test_fails_with_reason_when_strikes_run_out(loop):
    loop.wait_connected()
    out = loop.goal(0.03, 0.0, 2.0)  # needs two strikes, only one allowed
    assert out['state'] in ('rejected', 'failed') and out['reason']


@pytest.mark.parametrize('loop', [{'with_sim': False, 'sim.time_scale': 1.0}], indirect=True)
def test_poses_are_timed_by_their_reception_not_by_a_late_executor(loop):
    # puck/pose carries no stamp.  A planner busy with a plan or a report takes its poses
    # late, in a burst: timed when taken, a slide's track would be squeezed and its learnt
    # duration wrong (a planar object's report holds the interpreter ~0.1 s after a strike).
    pub = loop.client.create_publisher(Pose2DMsg, 'puck/pose', 10)
    assert loop.spin_until(lambda: pub.get_subscription_count() >= 1, 10.0)
    track = loop.planner.logic.rest.track
    track.clear()
    sent = []
    for k in range(5):          # published while no executor runs: nothing is taken
        sent.append(time.time())
        pub.publish(Pose2DMsg(x=0.01 * k, y=0.0, theta=0.0))
        time.sleep(0.03)
    assert loop.spin_until(lambda: len(track) >= 5, 5.0)
    times = [row[0] for row in list(track)[-5:]]
    assert np.diff(times) == pytest.approx(np.diff(sent), abs=0.01)
    assert times[-1] <= time.time() - 0.02     # not the time they were taken


@pytest.mark.parametrize('loop', [{'with_sim': False}], indirect=True)
def test_goal_before_any_pose_waits_and_is_reported(loop):
    loop.client.send(0.2, 0.1, 0.5)
    assert loop.spin_until(lambda: loop.client.history(), 5)
    assert loop.client.history()[0]['state'] == 'planning'
    assert 'puck pose' in loop.client.history()[0]['reason']
    loop.add_sim()
    assert loop.spin_until(lambda: loop.client.outcome() is not None, 20)
    _check(loop.client.outcome())


@pytest.mark.parametrize('loop', [{'sim.time_scale': 1.0}], indirect=True)
def test_sim_rejects_bad_strikes_and_teleports(loop):
    loop.wait_connected()
    node = loop.client
    pose_pub = node.create_publisher(PoseStamped, 'striker/strike_pose', 10)
    vel_pub = node.create_publisher(TwistStamped, 'striker/cmd_vel', 10)
    set_pub = node.create_publisher(Pose2DMsg, 'sim/set_pose', 10)
    loop.spin_for(0.3)

    def strike(cx, cy, vx, vy):
        # A well-formed command: fresh stamp, the sim's frame, yaw of the inward normal.
        stamp = node.get_clock().now().to_msg()
        ps, tw = PoseStamped(), TwistStamped()
        ps.header.stamp = tw.header.stamp = stamp
        ps.header.frame_id = tw.header.frame_id = 'odom'
        ps.pose.position.x, ps.pose.position.y = cx, cy
        centre = loop.sim.puck.pose
        yaw = math.atan2(centre.y - cy, centre.x - cx)
        ps.pose.orientation.z, ps.pose.orientation.w = math.sin(yaw / 2), math.cos(yaw / 2)
        tw.twist.linear.x, tw.twist.linear.y = vx, vy
        pose_pub.publish(ps)
        vel_pub.publish(tw)
        loop.spin_for(0.3)

    r = loop.sim.setup.obj.radius
    strike(-0.5 * r, 0.0, 1.0, 0.0)  # contact inside the object
    strike(-r, 0.0, -1.0, 0.0)  # moving away from it
    strike(-r, 0.0, 2.9, 0.0)  # just under striker.max_speed: executed
    assert loop.sim.puck.strikes == 1
    assert loop.spin_until(lambda: not loop.sim.puck.sliding, 5.0)   # a 1.8 s slide
    set_pub.publish(Pose2DMsg(x=1.0, y=2.0, theta=math.pi / 2))
    loop.spin_for(0.3)
    assert (loop.sim.puck.pose.x, loop.sim.puck.pose.y) == (1.0, 2.0)
    # A real strike along world +x: in the puck frame (yaw π/2) the odometry twist points along −y.
    odoms = []
    node.create_subscription(Odometry, 'puck/odom', odoms.append, 10)
    strike(1.0 - r, 2.0, 0.3, 0.0)
    assert loop.sim.puck.strikes == 2
    moving = [o for o in odoms if abs(o.twist.twist.linear.y) > 1e-6]
    assert moving and all(
        o.twist.twist.linear.y < 0 and abs(o.twist.twist.linear.x) < 1e-9 for o in moving
    )
    assert all(o.child_frame_id == 'puck' and o.header.frame_id == 'odom' for o in odoms)


def test_sim_publishes_a_slides_rest_when_it_is_due_not_at_the_next_tick():
    # One tick a second at 1000x: each 0.1 s slide is over 0.1 ms after its strike.  Each
    # strike follows the previous rest at once, so a rest published on a tick would come
    # ~1 s after its strike.
    rig = Rig(**{'sim.time_scale': 1000.0, 'sim.rate': 1.0, 'sim.publish_rate': 1.0})
    try:
        for k in range(3):
            stamp = rig.strike(speed=0.3, settle=0.0)
            sent = stamp.sec * NS + stamp.nanosec

            def at_rest():
                return any(o.header.stamp.sec * NS + o.header.stamp.nanosec > sent
                           and o.twist.twist.linear.x == 0.0 and rig.sim.puck.strikes == k + 1
                           and not rig.sim.puck.sliding for o in rig.odoms)
            assert rig.spin_until(at_rest, 0.4), f'strike {k + 1}: no rest within 0.4 s'
            rest = rig.sim.puck.pose
            assert rig.odoms[-1].pose.pose.position.x == rest.x
    finally:
        rig.close()


@pytest.mark.parametrize('node_cls', [PlannerNode, SimPuckNode])
@pytest.mark.parametrize(
    'name, value, text',
    [
        ('object.mass', -1.0, 'object.mass'),
        ('surface.friction', 0.0, '0.001'),
        ('object.support', 'square', 'ring | disc | annulus'),
        ('striker.restitution', 1.5, 'striker.restitution'),
    ],
)
def test_invalid_parameters_rejected_at_declare_time(node_cls, name, value, text):
    with pytest.raises(InvalidParameterValueException) as exc:
        node_cls(parameter_overrides=[Parameter(name, value=value)])
    assert name in str(exc.value) and text.split()[0] in str(exc.value)


def test_invalid_parameters_rejected_at_set_time():
    node = SimPuckNode()
    try:
        bad = [
            Parameter('surface.friction', value=-0.5),
            Parameter('sim.time_scale', value=0.0),
            Parameter('object.support', value='cube'),
            Parameter('surface.gravity', value=float('nan')),
        ]
        for p in bad:
            res = node.set_parameters([p])[0]
            assert not res.successful and p.name in res.reason
        res = node.set_parameters(
            [
                Parameter('object.support', value='annulus'),
                Parameter('object.support_inner_radius', value=0.05),
            ]
        )
        assert not all(r.successful for r in res)
        assert 'support_inner_radius' in ' '.join(r.reason for r in res)
        assert node.get_parameter('surface.friction').value == 0.25  # nothing changed
        ok = node.set_parameters([Parameter('surface.friction', value=0.4)])[0]
        assert ok.successful and node.puck.obj.friction == 0.4  # and the model follows
    finally:
        node.destroy_node()


def test_executable_exits_nonzero_on_invalid_file(tmp_path):
    bad = tmp_path / 'bad.yaml'
    bad.write_text('/**:\n  ros__parameters:\n    object:\n      mass: -2.0\n')
    for module in ('impulse_ros.nodes.planner_node', 'impulse_ros.nodes.sim_puck_node'):
        proc = subprocess.run(
            [sys.executable, '-m', module, '--ros-args', '--params-file', str(bad)],
            capture_output=True,
            text=True,
            timeout=60,
            env=dict(os.environ),
        )
        lines = [ln for ln in proc.stderr.splitlines() if 'invalid configuration' in ln]
        assert proc.returncode == 1 and 'Traceback' not in proc.stderr, proc.stderr
        assert len(lines) == 1 and 'object.mass' in lines[0], proc.stderr   # one line


TRACKER = {'sim.pose_noise.position': 5e-4, 'sim.pose_noise.angle': 5e-3,
           'sim.pose_dropout': 0.05, 'surface.friction': 0.32, 'striker.restitution': 0.35,
           'striker.friction': 0.42}


def test_noisy_tracker_and_unknown_table_over_dds(tmp_path):
    """The real-table case over topics: the planner learns μ and e and writes its calibration."""
    calibration = tmp_path / 'table.json'
    loop = Loop(sim_params=TRACKER, **{'sim.time_scale': 5.0, 'sim.publish_rate': 100.0,
                                       'planner.calibration_file': str(calibration)})
    try:
        loop.wait_connected()
        for goal in ((0.4, 0.1, 1.0), (0.1, -0.2, -1.5), (-0.2, 0.2, 2.0)):
            _check(loop.goal(*goal, timeout=60))
        models = [m for m in loop.client.models if int(m['updates']) > 0]
        assert models, 'no "impulse_planner: model" status after learning'
        last = models[-1]
        for key in ('surface.friction', 'striker.restitution', 'striker.friction'):
            assert float(last[key + '_sigma']) > 0.0
        assert abs(float(last['surface.friction']) - 0.32) < abs(0.25 - 0.32)
        saved = json.loads(calibration.read_text())
        assert saved['values']['updates'] == int(last['updates'])
    finally:
        loop.close()


def test_corrupt_calibration_file_is_one_line_and_the_configured_values(tmp_path):
    calibration = tmp_path / 'table.json'
    calibration.write_text('{"state": 17}')
    node = PlannerNode(parameter_overrides=[
        Parameter('planner.calibration_file', value=str(calibration))])
    try:
        assert node.logic.estimator.estimate().friction == pytest.approx(0.25)
        assert node.logic.estimator.updates == 0
    finally:
        node.destroy_node()


PLANAR = {
    'box': {'object.support': 'polygon', 'object.mass': 0.2},
    'barbell': {'object.support': 'barbell', 'object.mass': 0.2, 'object.radius': 0.02,
                'object.length': 0.12},
}


@pytest.mark.parametrize('loop', list(PLANAR.values()), ids=list(PLANAR), indirect=True)
def test_non_symmetric_objects_reach_goals_over_topics(loop):
    """§5.1 closed over DDS: the sim plays the planar physics, the planner plans and re-plans."""
    loop.wait_connected()
    for goal in ((0.3, 0.1, 0.5), (0.1, -0.2, -1.0)):
        _check(loop.goal(*goal, timeout=120))
    odom = loop.sim.puck.pose
    assert math.hypot(odom.x - 0.1, odom.y + 0.2) <= 0.005   # the sim's truth agrees
    assert loop.max_command_speed() <= 3.0
