"""
Adversarial tests of issue 9 on running nodes: rogue commands, dead nodes, hostile parameters.

Everything runs in this process on real DDS (one SingleThreadedExecutor, see
:mod:`rogue`).  Commands are published straight to a running sim_puck with
any stamp, frame, orientation or speed; a refused command must be counted on
"sim_puck: commands" and must never move the puck.  Nodes are destroyed under
a running goal, and parameters are set over the nodes' parameter services as
any user could; every set must get a reply and never kill a node.
"""

import math
import re
import subprocess
import sys
import time

from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticStatus
from geometry_msgs.msg import Pose2D as Pose2DMsg
from geometry_msgs.msg import PoseStamped
from impulse_ros.nodes import params
from impulse_ros.nodes.sim_puck_node import SimPuckNode
from impulse_ros.nodes.throttle import LogThrottle
import pytest
from rclpy.parameter import Parameter
import rogue
from rogue import NS, Rig, stamp_of

SIM, PLANNER = 'sim_puck', 'impulse_planner'
GOAL_ID = re.compile(r'^(\d+)-(\d+)$')


pytestmark = pytest.mark.usefixtures('ros')


@pytest.fixture
def rig(request):
    r = Rig(**getattr(request, 'param', {}))
    yield r
    r.close()


def _at_rest_where_it_was(rig, pose, strikes=0):
    """Assert that the sim never moved: no strike, no slide, the same pose, no odometry motion."""
    sim = rig.sim
    assert sim.puck.strikes == strikes and not sim.puck.sliding
    now = sim.puck.pose
    assert (now.x, now.y, now.theta) == (pose.x, pose.y, pose.theta)
    since = getattr(rig, 'sent_ns', 0)    # odometry published since the rogue command
    for o in rig.odoms:
        if o.header.stamp.sec * NS + o.header.stamp.nanosec < since:
            continue
        p, t = o.pose.pose.position, o.twist.twist
        assert (p.x, p.y) == (pose.x, pose.y)
        assert (t.linear.x, t.linear.y, t.angular.z) == (0.0, 0.0, 0.0)


def _refused(rig, key, settle=0.3):
    """Spin until a refusal of ``key`` is counted; return the status values."""
    assert rig.spin_until(lambda: rig.count(key) >= 1, 3.0), (
        f'no refusal "{key}" counted: {rig.sim_statuses[-3:]}')
    rig.spin_for(settle)
    counts = rig.counts()
    assert counts['accepted'] == 0, counts
    assert counts['refused'] == sum(n for k, n in counts.items() if k.startswith('refused_'))
    return counts


def _rogue(rig, **command):
    """Send one rogue command to a fresh sim at rest; return the pose it must keep."""
    pose = rig.sim.puck.pose
    rig.sent_ns = rig.now_ns()
    rig.strike(**command)
    return pose


# -- 1. the sim refuses ------------------------------------------------------------------------

def test_clean_command_is_executed_and_counted(rig):
    start = rig.sim.puck.pose
    rig.strike(speed=1.0)
    assert rig.spin_until(lambda: rig.count('accepted') == 1, 3.0), rig.sim_statuses
    message, counts, level = rig.sim_statuses[-1]
    assert message == 'accepted' and counts == {'accepted': 1, 'refused': 0}
    assert rig.sim_last[-1] == {'last_refusal': '', 'last_refused_stamp': ''}
    rest = rig.wait_rest()
    assert rig.sim.puck.strikes == 1 and rest.x - start.x > 0.05   # struck along +x
    rig.spin_for(0.1)
    last = rig.odoms[-1].pose.pose.position
    assert (last.x, last.y) == (rest.x, rest.y)


@pytest.mark.parametrize('speed', [3.5, 100.0, 1e150, math.inf])
def test_striker_speed_above_max_speed_is_refused(rig, speed, capfd):
    pose = _rogue(rig, speed=speed)
    key = 'speed' if math.isfinite(speed) else 'malformed'
    counts = _refused(rig, key)
    assert counts[f'refused_{key}'] == 1
    _at_rest_where_it_was(rig, pose)
    captured = capfd.readouterr()
    lines = [ln for ln in (captured.out + captured.err).splitlines()
             if f'strike refused ({key})' in ln]
    assert len(lines) == 1, lines    # one warning line naming the reason
    if key == 'speed':
        assert 'striker.max_speed' in lines[0] and 'striker.max_speed' in rig.messages()[0]


@pytest.mark.parametrize('vel_first', [True, False], ids=['vel-first', 'pose-first'])
def test_speed_refused_whichever_half_arrives_first(rig, vel_first):
    pose = rig.sim.puck.pose
    contact, quaternion, velocity = rig.geometry(100.0)
    stamp = rig.stamp()
    halves = [lambda: rig.send_vel(stamp, velocity),
              lambda: rig.send_pose(stamp, contact, quaternion)]
    for send in (halves if vel_first else halves[::-1]):
        send()
        rig.spin_for(0.1)
    counts = _refused(rig, 'speed', settle=1.0)   # past sim.command_timeout: nothing expires
    assert counts == {'accepted': 0, 'refused': 1, 'refused_speed': 1}   # one command, one
    assert len(rig.sim_statuses) == 1 and rig.sim.gate.partners_dropped == 1
    _at_rest_where_it_was(rig, pose)


@pytest.mark.parametrize('rig', [{'sim.time_scale': 1.0}], indirect=True)
def test_each_refusal_is_published_with_its_reason_text_and_stamp(rig):
    stamp = rig.strike(speed=5.0, settle=0.0)
    assert rig.spin_until(lambda: rig.count('speed') == 1, 3.0), rig.sim_statuses
    message, _, level = rig.sim_statuses[-1]
    assert re.fullmatch(r'refused \(speed\): striker speed 5 m/s is above striker\.max_speed '
                        r'3 m/s', message), message
    assert rig.sim_last[-1] == {'last_refusal': 'speed',
                                'last_refused_stamp': str(stamp.sec * NS + stamp.nanosec)}
    assert level == DiagnosticStatus.WARN
    rig.strike(speed=2.5, settle=0.05)                     # accepted: the last refusal stays
    assert rig.spin_until(lambda: rig.count('accepted') == 1, 3.0), rig.sim_statuses
    assert rig.sim_statuses[-1][0] == 'accepted' and rig.sim_last[-1]['last_refusal'] == 'speed'
    assert rig.sim.puck.sliding
    later = rig.strike(speed=1.0, settle=0.05)             # at a sliding puck: physics
    assert rig.spin_until(lambda: rig.count('physics') == 1, 3.0), rig.sim_statuses
    assert rig.sim_statuses[-1][0].startswith('refused (physics): ')
    assert rig.sim_last[-1] == {'last_refusal': 'physics',
                                'last_refused_stamp': str(later.sec * NS + later.nanosec)}


@pytest.mark.parametrize('offset, key', [(None, 'stale'), (-2.0, 'stale'), (-0.8, 'stale'),
                                         (2.0, 'future'), (1e6, 'future')],
                         ids=['1970', '2s-old', '0.8s-old', '2s-ahead', '1e6s-ahead'])
def test_stale_or_future_stamp_is_refused(rig, offset, key):
    stamp = stamp_of(0) if offset is None else rig.stamp(offset)
    pose = _rogue(rig, speed=1.0, stamp=stamp)
    counts = _refused(rig, key)
    assert counts[f'refused_{key}'] >= 1 and 'sim.command_timeout' in rig.messages()[0]
    _at_rest_where_it_was(rig, pose)


@pytest.mark.parametrize('half', ['pose', 'vel'])
def test_stamp_with_a_nanosec_of_a_second_or_more_is_refused_as_malformed(rig, half):
    """Read as it is, sec of 4 s ago plus 4.2 s of nanosec names now: it must not pass."""
    now = rig.now_ns()
    bad = Time(sec=int(now // NS) - 4, nanosec=4_200_000_000)
    good = stamp_of(now)
    pose = _rogue(rig, speed=1.0, stamp=good, **{f'{half}_stamp': bad})
    counts = _refused(rig, 'malformed')
    assert counts['refused_malformed'] >= 1
    assert any('nanosec 4200000000 is not below 1e9' in m for m in rig.messages()), \
        rig.messages()
    _at_rest_where_it_was(rig, pose)


def test_replayed_stamp_is_refused(rig):
    stamp = rig.strike(speed=0.5, stamp=rig.stamp(0.2))
    assert rig.spin_until(lambda: rig.count('accepted') == 1, 2.0)
    rig.teleport(0.0, 0.0, 0.0)              # at rest again: only the stamp forbids the replay
    pose = _rogue(rig, speed=0.5, stamp=stamp)
    assert rig.spin_until(lambda: rig.count('replay') >= 1, 2.0), rig.sim_statuses[-2:]
    rig.spin_for(0.2)
    assert rig.count('accepted') == 1
    _at_rest_where_it_was(rig, pose, strikes=1)


# The longest timeout: the flood takes seconds on a loaded machine (8 s when each refusal was
# logged), and a replay older than the timeout is refused as stale before it is judged a replay.
@pytest.mark.parametrize('rig', [{'sim.command_timeout': 60.0}], indirect=True)
def test_replay_is_refused_after_a_flood_of_refused_stamps(rig):
    stamp = rig.strike(speed=0.5)
    assert rig.spin_until(lambda: rig.count('accepted') == 1, 2.0)
    rig.teleport(0.0, 0.0, 0.0)
    base = stamp.sec * NS + stamp.nanosec
    junk = PoseStamped()
    junk.header.frame_id, junk.pose.orientation.w = 'map', 1.0
    for i in range(1, 4200):                 # what DDS would deliver: the sim's own callback
        junk.header.stamp = stamp_of(base + 1000 * i)
        rig.sim._on_strike_pose(junk)
    assert rig.spin_until(lambda: rig.count('frame') >= 4000, 3.0)
    pose = _rogue(rig, speed=0.5, stamp=stamp)
    rig.spin_for(0.2)
    assert rig.count('accepted') == 1 and rig.count('replay') >= 1
    _at_rest_where_it_was(rig, pose, strikes=1)


def test_a_flood_of_refusals_is_logged_in_part_and_counted_whole(rig, capfd):
    base = rig.now_ns()
    junk = PoseStamped()
    junk.header.frame_id, junk.pose.orientation.w = 'map', 1.0
    burst = LogThrottle().burst

    def flood(count, first):
        for i in range(first, first + count):     # what DDS would deliver: the sim's callback
            junk.header.stamp = stamp_of(base + 1000 * i)
            rig.sim._on_strike_pose(junk)

    def lines():
        out = capfd.readouterr()
        return [ln for ln in (out.out + out.err).splitlines() if 'strike refused (frame)' in ln]
    flood(300, 1)
    assert rig.spin_until(lambda: rig.count('frame') == 300, 3.0), rig.counts()
    assert len(lines()) == burst                 # every refusal counted, a burst logged
    rig.spin_for(1.0)                            # the throttle's window closes
    flood(1, 301)
    assert rig.spin_until(lambda: rig.count('frame') == 301, 3.0), rig.counts()
    (line,) = lines()
    assert f'({300 - burst} more like it since the last such line, each counted on ' \
        'diagnostics)' in line, line


@pytest.mark.parametrize('rig', [{'planner': True}], indirect=True)
def test_a_flood_of_malformed_goals_is_rejected_whole_and_logged_in_part(rig, capfd):
    _ready(rig)
    for _ in range(10):
        for _ in range(5):                       # what DDS would deliver: the planner's callback
            rig.planner._on_goal(Pose2DMsg(x=math.nan, y=0.0, theta=0.0))
        rig.spin_for(0.05)
    assert rig.spin_until(lambda: len(_rejected(rig)) == 50, 5.0), len(_rejected(rig))
    assert all('malformed' in s['reason'] for s in _rejected(rig))
    out = capfd.readouterr()
    logged = [ln for ln in (out.out + out.err).splitlines() if ': rejected: ' in ln]
    assert len(logged) == LogThrottle().burst, logged


@pytest.mark.parametrize('rig', [{'planner': True}], indirect=True)
@pytest.mark.parametrize('bad, says', [
    ((math.inf, 0.0, 0.0), 'finite'), ((1e308, 0.0, 0.0), 'outside the workspace'),
    ((0.0, -1001.0, 0.0), 'outside the workspace'), ((0.0, 0.0, 1e9), 'too large to wrap')],
    ids=['inf', '1e308', 'beyond 1 km', 'yaw 1e9'])
def test_floods_of_malformed_poses_are_ignored_and_logged_in_part(rig, capfd, bad, says):
    """Non-finite or beyond any table: no tracker's reading, never taken as one."""
    bad = Pose2DMsg(x=bad[0], y=bad[1], theta=bad[2])
    start = rig.sim.puck.pose
    for _ in range(40):                          # what DDS would deliver: the nodes' callbacks
        rig.sim._on_set_pose(bad)
        rig.planner._on_pose(bad, None)
    rig.spin_for(0.2)
    out = capfd.readouterr()
    lines = (out.out + out.err).splitlines()
    burst = LogThrottle().burst
    for topic in ('sim/set_pose', 'puck/pose'):
        said = [ln for ln in lines if f'{topic} ignored' in ln]
        assert len(said) == burst and says in said[0], (topic, lines)
    assert rig.sim.puck.pose == start
    assert 'RuntimeWarning' not in out.err


def _rejected(rig):
    return [s for s in rig.client.statuses if s['state'] == 'rejected']


@pytest.mark.parametrize('frames', [{'frame': 'map'}, {'pose_frame': 'map'},
                                    {'vel_frame': 'map'}, {'frame': ''}],
                         ids=['both-map', 'pose-map', 'vel-map', 'empty'])
def test_frame_other_than_frame_id_is_refused(rig, frames):
    pose = _rogue(rig, speed=1.0, **frames)
    counts = _refused(rig, 'frame')
    assert counts['refused_frame'] >= 1
    assert any("is not 'odom'" in m for m in rig.messages())
    _at_rest_where_it_was(rig, pose)


@pytest.mark.parametrize('quaternion, keys', [
    ((0.0, 0.0, math.nan, 1.0), ('malformed', 'orientation')),
    ((math.nan,) * 4, ('malformed', 'orientation')),
    ((0.0, 0.0, 0.0, 2.0), ('orientation',)),                     # not unit
    ((0.0, 0.0, 0.0, 0.0), ('orientation',)),
    ((math.sin(0.4), 0.0, 0.0, math.cos(0.4)), ('orientation',)),  # a roll, not a yaw
    ((0.0, 0.01, 0.0, 1.0), ('orientation',)),                    # a small pitch
    ((0.0, 0.0, math.sin(0.25), math.cos(0.25)), ('orientation',)),  # yaw 0.5 off the normal
    ((0.0, 0.0, 1.0, 0.0), ('orientation',)),                     # facing away from the puck
], ids=['nan-z', 'all-nan', 'non-unit', 'zero', 'roll', 'pitch', 'yaw-0.5', 'reversed'])
def test_inconsistent_orientation_is_refused(rig, quaternion, keys):
    pose = _rogue(rig, speed=1.0, quaternion=quaternion)
    assert rig.spin_until(lambda: any(rig.count(k) for k in keys), 3.0), rig.sim_statuses
    rig.spin_for(0.2)
    assert rig.count('accepted') == 0
    _at_rest_where_it_was(rig, pose)


@pytest.mark.parametrize('vel', [{'linear_z': 0.5}, {'angular_z': 1.0},
                                 {'velocity': (math.nan, 0.0)}], ids=['z', 'spin', 'nan'])
def test_malformed_velocity_is_refused(rig, vel):
    pose = _rogue(rig, speed=1.0, **vel)
    counts = _refused(rig, 'malformed')
    assert counts['refused_malformed'] == 1
    _at_rest_where_it_was(rig, pose)


def float_seconds(stamp):
    """Convert a stamp to float seconds, as a naive driver would compare them."""
    return stamp.sec + 1e-9 * stamp.nanosec


def test_halves_with_different_stamps_are_never_paired(rig):
    base = rig.now_ns()
    while float_seconds(stamp_of(base)) != float_seconds(stamp_of(base + 50)):
        base += 1                               # two stamps 50 ns apart, equal as float seconds
    pose = _rogue(rig, speed=1.0, pose_stamp=stamp_of(base), vel_stamp=stamp_of(base + 50))
    rig.spin_for(1.0)                           # both halves wait, then expire
    assert rig.count('accepted') == 0 and rig.count('unpaired') == 2
    _at_rest_where_it_was(rig, pose)


def test_lone_halves_expire_and_a_late_partner_is_refused(rig):
    pose = rig.sim.puck.pose
    contact, quaternion, velocity = rig.geometry(1.0)
    lone_pose = rig.stamp()
    sent = time.monotonic()
    rig.send_pose(lone_pose, contact, quaternion)
    rig.send_vel(rig.stamp(0.01), velocity)      # a velocity with no pose of its stamp
    assert rig.spin_until(lambda: rig.count('unpaired') == 2, 5.0), rig.sim_statuses
    waited = time.monotonic() - sent
    assert 0.4 <= waited <= 4.0                  # held for sim.command_timeout, then refused
    rig.spin_for(0.1)
    assert any('had no cmd_vel within 0.5 s' in m for m in rig.messages())
    assert any('had no strike_pose within 0.5 s' in m for m in rig.messages())
    rig.spin_for(5.0 - (time.monotonic() - sent))
    rig.send_vel(lone_pose, velocity)            # the partner, 5 s late
    counts = _refused(rig, 'stale')
    assert counts['refused_stale'] == 1 and counts['refused_unpaired'] == 2
    _at_rest_where_it_was(rig, pose)


@pytest.mark.parametrize('rig', [{'sim.time_scale': 1.0}], indirect=True)
def test_second_strike_while_sliding_is_refused(rig):
    rig.strike(speed=2.5, settle=0.05)
    assert rig.spin_until(lambda: rig.count('accepted') == 1, 2.0)
    assert rig.sim.puck.sliding
    rig.strike(speed=1.0, settle=0.05)
    assert rig.spin_until(lambda: rig.count('physics') == 1, 2.0), rig.sim_statuses[-1:]
    assert 'still sliding' in rig.messages()[-1]
    assert rig.sim.puck.strikes == 1 and rig.count('accepted') == 1


def test_max_speed_set_at_run_time_is_enforced(rig):
    (res,) = rig.set_params(SIM, {'striker.max_speed': 0.5})
    assert res.successful, res.reason
    pose = _rogue(rig, speed=0.8)
    assert _refused(rig, 'speed')['refused_speed'] == 1
    assert 'striker.max_speed 0.5' in rig.messages()[0]
    _at_rest_where_it_was(rig, pose)
    rig.strike(speed=0.45)
    assert rig.spin_until(lambda: rig.count('accepted') == 1, 2.0)


# -- 2. every goal ends ------------------------------------------------------------------------

def _ready(rig):
    assert rig.spin_until(lambda: rig.client.connected, 10.0), 'client not connected'


def _goal(rig, x, y, theta, timeout):
    rig.client.send(x, y, theta)
    return _outcome(rig, timeout)


def _outcome(rig, timeout):
    assert rig.spin_until(lambda: rig.client.outcome() is not None, timeout), (
        rig.client.history()[-2:])
    return rig.client.outcome()


@pytest.mark.parametrize('rig', [{'planner': True, 'sim.time_scale': 1.0}], indirect=True)
def test_sim_killed_mid_slide_fails_the_goal_naming_the_pose_stream(rig):
    _ready(rig)
    rig.client.send(0.8, 0.0, 0.0)
    assert rig.spin_until(
        lambda: any(s['state'] == 'sliding' for s in rig.client.history()), 10.0), (
        rig.client.history())
    assert rig.sim.puck.sliding              # really mid-slide
    strikes = len(rig.cmd_vels)
    rig.kill_sim()
    killed = time.monotonic()
    out = _outcome(rig, 10.0)
    assert out['state'] == 'failed' and 'puck/pose' in out['reason'], out
    assert time.monotonic() - killed <= 5.0  # pose_timeout is 1 s
    assert [s['state'] for s in rig.client.history()][-2:] == ['sliding', 'failed']
    # A goal sent while no pose flows waits at most pose_timeout, and nothing is struck.
    rig.client.send(0.0, 0.0, 1.0)
    sent = time.monotonic()
    out = _outcome(rig, 10.0)
    assert out['state'] == 'failed' and 'puck/pose' in out['reason'], out
    assert 0.9 <= time.monotonic() - sent <= 5.0
    assert len(rig.cmd_vels) == strikes


@pytest.mark.parametrize('rig', [{'planner': True}], indirect=True)
def test_goal_after_the_sim_died_at_rest_is_never_struck(rig):
    _ready(rig)
    rig.spin_for(0.3)
    rig.kill_sim()
    rig.spin_for(1.3)                        # the last pose is now older than pose_timeout
    rig.client.send(0.3, 0.1, 0.5)
    sent = time.monotonic()
    out = _outcome(rig, 10.0)
    assert out['state'] == 'failed' and 'puck/pose' in out['reason'], out
    assert time.monotonic() - sent <= 5.0
    assert rig.cmd_vels == []


@pytest.mark.parametrize('rig', [{'sim': False, 'planner': True}], indirect=True)
def test_goal_with_no_pose_ever_fails_within_pose_timeout(rig):
    rig.client.send(0.3, 0.1, 0.5)
    sent = time.monotonic()
    out = _outcome(rig, 10.0)
    assert out['state'] == 'failed' and 'puck/pose' in out['reason'], out
    assert 'planner.pose_timeout' in out['reason']
    assert 0.9 <= time.monotonic() - sent <= 5.0
    assert rig.cmd_vels == []


@pytest.mark.parametrize('rig', [{'sim': False, 'planner': True, 'planner.strike_timeout': 0.3,
                                  'planner.max_strikes': 2}], indirect=True)
def test_strike_timeout_transition_is_published(rig):
    # A striker that never hears the velocity halves: each strike_pose waits for its partner
    # (sim.command_timeout 3 s) far longer than the planner waits for motion (0.3 s).
    rig.sim = SimPuckNode(cli_args=['--ros-args', '-r', 'striker/cmd_vel:=striker/lost'],
                          parameter_overrides=rogue.overrides(
                              dict(rig.values, **{'sim.command_timeout': 3.0})))
    rig.executor.add_node(rig.sim)
    assert rig.spin_until(lambda: rig.odoms, 10.0), 'sim did not start'
    _ready(rig)
    rig.client.send(0.3, 0.0, 0.0)
    out = _outcome(rig, 20.0)
    history = rig.client.history()
    timeouts = [s for s in history
                if s['state'] == 'planning' and 'planner.strike_timeout' in s['reason']]
    assert len(timeouts) >= 1, [(s['state'], s['reason']) for s in history]
    assert out['state'] == 'failed' and int(out['strike']) >= 1 and out['reason'], out
    assert rig.spin_until(lambda: rig.count('unpaired') >= 1, 5.0), rig.sim_statuses[-1:]
    assert rig.count('accepted') == 0
    assert rig.sim.puck.strikes == 0 and rig.sim.puck.pose.x == 0.0


@pytest.mark.parametrize('rig', [{'sim': False, 'planner': True, 'planner.strike_timeout': 5.0,
                                  'planner.max_strikes': 2}], indirect=True)
def test_a_refusal_reaches_the_planner_by_its_stamp(rig):
    rig.start_sim(frame_id='map')            # refuses every command of the planner (odom)
    _ready(rig)
    sent = time.monotonic()
    rig.client.send(0.3, 0.0, 0.0)
    out = _outcome(rig, 20.0)
    reasons = [s['reason'] for s in rig.client.history()]
    assert time.monotonic() - sent < 5.0, reasons       # long before planner.strike_timeout
    assert any("frame_id 'odom' is not 'map'" in r for r in reasons), reasons
    assert not any('planner.strike_timeout' in r for r in reasons), reasons
    assert out['state'] == 'failed' and rig.count('accepted') == 0
    stamps = {int(last['last_refused_stamp']) for last in rig.sim_last}
    sent_stamps = {c.header.stamp.sec * NS + c.header.stamp.nanosec for c in rig.cmd_vels}
    assert stamps and stamps <= sent_stamps             # each refusal names a strike it was
    assert rig.count('refused') == len(sent_stamps)     # one refusal per command


@pytest.mark.parametrize('rig', [{'planner': True}], indirect=True)
def test_planner_restart_keeps_goal_ids_unique_and_outcomes_found(rig):
    _ready(rig)
    first = _goal(rig, 0.2, 0.05, 0.3, timeout=30.0)
    assert first['state'] == 'succeeded', first
    rig.kill_planner()
    rig.spin_for(0.2)
    rig.start_planner()
    assert rig.spin_until(lambda: rig.planner.logic.latest_pose is not None, 5.0)
    rig.client.send(0.2, 0.05, 0.3)            # the same goal again: only the id tells them apart
    again = _outcome(rig, 30.0)
    assert again['state'] == 'succeeded' and again['goal_id'] != first['goal_id'], again
    rig.client.send(-0.1, 0.0, -0.5)
    third = _outcome(rig, 30.0)
    assert third['state'] == 'succeeded', third
    ids = {s['goal_id'] for s in rig.client.statuses}
    assert ids == {first['goal_id'], again['goal_id'], third['goal_id']}
    goals = (first['goal_id'], again['goal_id'], third['goal_id'])
    boots = [GOAL_ID.match(i).group(1) for i in goals]
    assert boots[0] != boots[1] == boots[2]


@pytest.mark.parametrize('rig', [{'planner': True}], indirect=True)
def test_goal_ends_when_the_planner_clock_source_dies(rig):
    _ready(rig)
    (res,) = rig.set_params(PLANNER, [Parameter('use_sim_time', value=True)])
    if res.successful:                       # refusing the set would also be safe
        rig.kill_sim()                       # and no pose flows either
        rig.client.send(0.3, 0.0, 0.0)
        out = _outcome(rig, 4.0)             # pose_timeout is 1 s
        assert out['state'] == 'failed', out
    assert rig.cmd_vels == []


# -- 3. every parameter does what it says ------------------------------------------------------

def _rate(rig, seconds):
    del rig.poses[:]
    rig.spin_for(seconds)
    return len(rig.poses) / seconds


@pytest.mark.parametrize('rig', [{'sim.publish_rate': 50.0}], indirect=True)
def test_publish_rate_set_at_run_time_takes_effect(rig):
    assert 30.0 <= _rate(rig, 1.0) <= 70.0
    (res,) = rig.set_params(SIM, {'sim.publish_rate': 5.0})
    assert res.successful, res.reason
    assert rig.get_params(SIM, ['sim.publish_rate']) == {'sim.publish_rate': 5.0}
    rig.spin_for(0.3)
    assert 3.0 <= _rate(rig, 2.0) <= 7.0


def test_sim_rate_set_at_run_time_rebuilds_its_timer(rig):
    ticks, tick = [], rig.sim._tick
    rig.sim._tick = lambda: (ticks.append(1), tick())   # what a rebuilt timer will call
    (res,) = rig.set_params(SIM, {'sim.rate': 10.0})
    assert res.successful, res.reason
    periods = sorted(t.timer_period_ns for t in rig.sim.timers if not t.is_canceled())
    assert periods == [NS // 100, NS // 10]             # publish at 100 Hz, tick at 10 Hz
    assert len(list(rig.sim.timers)) == 3               # and the slide's end (idle): no leak
    rig.spin_for(0.2)
    del ticks[:]
    rig.spin_for(2.0)
    assert 10 <= len(ticks) <= 30


@pytest.mark.parametrize('rig', [{'sim.noise.speed': 0.3, 'sim.noise.direction': 0.3,
                                  'sim.noise.friction_spread': 0.5}], indirect=True)
def test_noise_seed_set_twice_repeats_the_strike_noise(rig):
    def outcome(seed):
        (res,) = rig.set_params(SIM, [Parameter('sim.noise.seed', value=seed)])
        assert res.successful, res.reason
        rig.teleport(0.0, 0.0, 0.0)
        n = rig.count('accepted')
        rig.strike(speed=1.0)
        assert rig.spin_until(lambda: rig.count('accepted') == n + 1, 2.0), rig.sim_statuses[-1:]
        rest = rig.wait_rest()
        return (rest.x, rest.y, rest.theta)

    first, second, other = outcome(5), outcome(5), outcome(6)
    assert first == second
    assert other != first


@pytest.mark.parametrize('rig', [{'sim.pose_noise.position': 0.01}], indirect=True)
def test_noise_seed_set_twice_repeats_the_tracker_noise(rig):
    def samples():
        del rig.poses[:]
        (res,) = rig.set_params(SIM, [Parameter('sim.noise.seed', value=5)])
        assert res.successful, res.reason
        rig.spin_for(0.5)
        return [(m.x, m.y) for _, m in rig.poses]

    first, second = samples(), samples()
    assert len(set(first)) > 20                      # the noise is on
    runs = {tuple(first[i:i + 10]) for i in range(15)}
    assert any(tuple(second[j:j + 10]) in runs for j in range(15)), (first[:12], second[:12])


HOSTILE = [
    ('object.radius', 1e-200), ('object.radius', math.nan), ('object.radius', math.inf),
    ('object.radius', -0.038), ('object.mass', 1e-300), ('object.inertia', 1e-300),
    ('object.inertia', 5e-324), ('object.inertia', 1e3), ('surface.friction', 1e-200),
    ('surface.gravity', -9.81), ('striker.max_speed', 1e150), ('striker.max_speed', 0.0),
    ('striker.restitution', 1.0 + 1e-9), ('sim.time_scale', 0.0), ('object.support', 'cube'),
    ('object.radius', 'large'), ('object.mass', 1), ('frame_id', 3.0),
    ('no.such.parameter', 1.0),
]


@pytest.mark.parametrize('rig', [{'planner': True}], indirect=True)
def test_hostile_values_are_refused_and_both_nodes_keep_their_configuration(rig):
    _ready(rig)
    names = sorted({n for n, _ in HOSTILE} - {'no.such.parameter'})
    setups = {SIM: rig.sim.setup, PLANNER: rig.planner.setup}
    for node in (SIM, PLANNER):
        before = rig.get_params(node, names)
        results = rig.set_params(node, [Parameter(n, value=v) for n, v in HOSTILE])
        assert len(results) == len(HOSTILE)
        for (name, value), res in zip(HOSTILE, results):
            assert not res.successful and res.reason, (node, name, value)
            if name in ('object.radius', 'object.inertia') and isinstance(value, float):
                assert name in res.reason, (node, name, res.reason)
        (res,) = rig.set_params(node, {'object.radius': 0.05, 'object.inertia': 1e-300},
                                atomically=True)
        assert not res.successful and 'object.inertia' in res.reason, res
        assert rig.get_params(node, list(before)) == before
    assert rig.sim.setup is setups[SIM] and rig.planner.setup is setups[PLANNER]
    out = _goal(rig, 0.2, -0.1, 0.4, timeout=30.0)   # both still work
    assert out['state'] == 'succeeded', out
    assert not any('division' in s['reason'] for s in rig.client.statuses)


def test_read_only_parameters_are_refused_at_run_time(rig):
    for name in ('sim.initial_x', 'sim.initial_y', 'sim.initial_theta'):
        (res,) = rig.set_params(SIM, {name: 0.5})
        assert not res.successful and 'read-only' in res.reason and name in res.reason, res
    assert rig.get_params(SIM, ['sim.initial_x']) == {'sim.initial_x': 0.0}
    rig.spin_for(0.1)
    assert (rig.sim.puck.pose.x, rig.sim.puck.pose.y) == (0.0, 0.0)


@pytest.mark.parametrize('rig', [{'planner': True}], indirect=True)
def test_a_configuration_that_cannot_be_built_is_refused_with_its_reason(rig, monkeypatch):
    # Fault injection: the table of this (otherwise valid) mass fails to build, as an
    # underflowing inertia did in issue 9.
    real = params.make_object

    def make_object(values):
        if values['object.mass'] == 0.123:
            raise ArithmeticError('float division by zero')
        return real(values)

    monkeypatch.setattr(params, 'make_object', make_object)
    _ready(rig)
    setups = {SIM: rig.sim.setup, PLANNER: rig.planner.setup}
    for node in (SIM, PLANNER):
        (res,) = rig.set_params(node, {'object.mass': 0.123})
        assert not res.successful and 'cannot be built' in res.reason, res
        assert 'float division by zero' in res.reason
        assert rig.get_params(node, ['object.mass']) == {'object.mass': 0.17}
    assert rig.sim.setup is setups[SIM] and rig.planner.setup is setups[PLANNER]
    out = _goal(rig, 0.2, 0.1, -0.3, timeout=30.0)   # and both still do their job
    assert out['state'] == 'succeeded', out


@pytest.mark.parametrize('rig', [{'sim': False}], indirect=True)
@pytest.mark.parametrize('executable, node', [
    ('sim_puck_node', SIM),
    ('planner_node', PLANNER),
])
def test_pathological_annulus_set_is_answered_promptly(rig, executable, node, tmp_path):
    # In a process of its own: a set callback that never returns would block this test's executor.
    ns = '/hostile'
    log = tmp_path / 'stderr.txt'
    with open(log, 'w') as err:
        proc = subprocess.Popen(
            [sys.executable, '-m', f'impulse_ros.nodes.{executable}', '--ros-args',
             '-r', f'__ns:={ns}'], stdout=subprocess.DEVNULL, stderr=err)
    try:
        _annulus_sets_are_answered(rig, proc, f'{ns}/{node}')
    except AssertionError as e:
        raise AssertionError(f'{e}\n{executable} said:\n{log.read_text()[-3000:]}') from e
    finally:
        proc.kill()
        proc.wait(timeout=10)


def _annulus_sets_are_answered(rig, proc, name):
    assert rig.get_params(name, ['object.support'], timeout=30.0) == {'object.support': 'ring'}
    for ratio in (1 - 1e-12, 0.99999, 0.9999, 0.999):   # annuli 38 fm to 38 µm wide
        bad = {'object.support': 'annulus', 'object.support_inner_radius': 0.038 * ratio}
        try:
            rig.set_params(name, bad, atomically=True, timeout=5.0)
        finally:
            assert proc.poll() is None, f'{name} died'
    assert rig.get_params(name, ['object.support'], timeout=5.0)   # and still answers


# -- 4. goals --------------------------------------------------------------------------------

@pytest.mark.parametrize('rig', [{'planner': True}], indirect=True)
def test_goal_angles_are_wrapped_and_unwrappable_ones_rejected(rig):
    _ready(rig)
    out = _goal(rig, 0.25, 0.05, 7.0, timeout=30.0)
    assert out['state'] == 'succeeded', out
    thetas = [float(s['goal_theta']) for s in rig.client.history()]
    assert thetas == [pytest.approx(7.0 - 2 * math.pi, abs=1e-8)] * len(thetas)
    assert -math.pi < float(out['pose_theta']) <= math.pi
    out = _goal(rig, 0.25, 0.05, -math.pi, timeout=30.0)
    assert float(out['goal_theta']) == pytest.approx(math.pi, abs=1e-8), out
    strikes = len(rig.cmd_vels)
    for theta, words in ((1e300, 'too large'), (-1e7, 'too large'), (math.nan, 'malformed'),
                         (math.inf, 'malformed')):
        rig.client.send(0.0, 0.0, theta)
        sent = time.monotonic()
        out = _outcome(rig, 5.0)
        assert time.monotonic() - sent <= 2.0             # rejected at once
        assert out['state'] == 'rejected' and words in out['reason'], out
        assert out['strike'] == '0'
        assert [s['state'] for s in rig.client.history()] == ['rejected']
    rig.spin_for(0.3)
    assert len(rig.cmd_vels) == strikes                     # no strike for any of them
