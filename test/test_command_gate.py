"""The striker driver's gate: every unsafe command is refused with a reason and counted."""
import math

from impulse_ros.sim import CommandGate
from impulse_ros.sim.commands import NS
import pytest

R = 0.038


def normal(contact):
    """Inward normal of a puck of radius R at the origin."""
    return math.atan2(-contact[1], -contact[0])


def yaw_q(yaw):
    return (0.0, 0.0, math.sin(0.5 * yaw), math.cos(0.5 * yaw))


def gate():
    return CommandGate('odom', 3.0, 0.5, 0.1)


def offer(g, now=10 * NS, stamp=10 * NS, frame='odom', contact=(-R, 0.0), q=yaw_q(0.0),
          v=(1.0, 0.0, 0.0), w=(0.0, 0.0, 0.0), vel_stamp=None, vel_frame='odom'):
    _, first = g.offer_pose(now, stamp, frame, contact, q, normal)
    req, second = g.offer_velocity(now, stamp if vel_stamp is None else vel_stamp, vel_frame,
                                   v, w)
    return req, first + second


def test_a_good_command_pairs():
    req, refusals = offer(gate())
    assert refusals == [] and req.speed == 1.0 and req.normal_yaw == pytest.approx(0.0)


@pytest.mark.parametrize('kwargs, key', [
    ({'v': (3.5, 0.0, 0.0)}, 'speed'),
    ({'v': (1e150, 0.0, 0.0)}, 'speed'),
    ({'stamp': 0}, 'stale'),
    ({'stamp': 11 * NS}, 'future'),
    ({'frame': 'map'}, 'frame'),
    ({'vel_frame': 'map'}, 'frame'),
    ({'q': (0.0, 0.0, float('nan'), 1.0)}, 'malformed'),
    ({'q': (0.0, 0.0, 0.0, 2.0)}, 'orientation'),
    ({'q': (0.3, 0.0, 0.0, 0.954)}, 'orientation'),
    ({'q': yaw_q(0.5)}, 'orientation'),
    ({'v': (1.0, 0.0, 0.2)}, 'malformed'),
    ({'w': (0.0, 0.0, 1.0)}, 'malformed'),
])
def test_unsafe_commands_are_refused_with_a_reason(kwargs, key):
    g = gate()
    req, refusals = offer(g, **kwargs)
    assert req is None and refusals and refusals[0].key == key and refusals[0].text
    assert g.counts[key] >= 1 and g.counts['accepted'] == 0


def test_a_replayed_stamp_is_refused():
    g = gate()
    assert offer(g)[0] is not None
    req, refusals = offer(g, now=10 * NS + NS // 10)
    assert req is None and {r.key for r in refusals} == {'replay'}


def test_halves_of_different_stamps_never_pair_and_expire():
    g = gate()
    req, refusals = offer(g, stamp=10 * NS - 50, vel_stamp=10 * NS)
    assert req is None and refusals == []
    assert g.expire(10 * NS + 3 * NS // 10) == []
    late = g.expire(10 * NS + 7 * NS // 10)
    assert {r.key for r in late} == {'unpaired'} and len(late) == 2


def test_a_velocity_paired_with_a_pose_sent_long_before_is_refused():
    g = gate()
    g.offer_pose(5 * NS, 5 * NS, 'odom', (-R, 0.0), yaw_q(0.0), normal)
    g.expire(6 * NS)
    req, refusals = g.offer_velocity(10 * NS, 5 * NS, 'odom', (1.0, 0.0, 0.0), (0.0, 0.0, 0.0))
    assert req is None and refusals[0].key in ('stale', 'replay')


def test_replays_stay_refused_after_a_flood_and_old_stamps_are_forgotten():
    g = gate()
    assert offer(g)[0] is not None
    for k in range(5000):                     # a flood of refused commands
        offer(g, stamp=10 * NS + 1000 + k, v=(9.0, 0.0, 0.0))
    req, refusals = offer(g)
    assert req is None and refusals[0].key == 'replay'
    later = 20 * NS                           # ten seconds on: the memory is by age
    assert offer(g, now=later, stamp=later)[0] is not None
    assert len(g._used) < 10
