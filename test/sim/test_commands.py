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


@pytest.mark.slow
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


# -- one command, one refusal (issue 15) --------------------------------------------------------

def pose_half(g, now=10 * NS, stamp=10 * NS, q=yaw_q(0.0), frame='odom'):
    return g.offer_pose(now, stamp, frame, (-R, 0.0), q, normal)


def vel_half(g, now=10 * NS, stamp=10 * NS, v=(1.0, 0.0, 0.0), frame='odom'):
    return g.offer_velocity(now, stamp, frame, v, (0.0, 0.0, 0.0))


def refused_total(g):
    return sum(n for k, n in g.counts.items() if k != 'accepted')


@pytest.mark.parametrize('order', ['pose-first', 'vel-first'])
def test_a_refused_half_takes_its_partner_without_a_second_count(order):
    g = gate()
    halves = [lambda: pose_half(g), lambda: vel_half(g, now=10 * NS + 1000, v=(3.5, 0.0, 0.0))]
    if order == 'vel-first':
        halves.reverse()
    first, second = (half() for half in halves)
    refusals = first[1] + second[1]
    assert first[0] is None and second[0] is None
    assert [r.key for r in refusals] == ['speed'] and refusals[0].stamp == 10 * NS
    assert g.partners_dropped == 1
    assert g.expire(12 * NS) == []                 # nothing left to expire as unpaired
    assert g.counts == {'speed': 1} and refused_total(g) == 1


@pytest.mark.parametrize('partner', [
    {'q': yaw_q(0.5)},                     # a partner with a problem of its own
    {'frame': 'map'},
    {},                                    # a clean partner
])
def test_a_late_partner_goes_uncounted_whatever_it_holds(partner):
    g = gate()
    _, refused = vel_half(g, v=(3.5, 0.0, 0.0))
    req, more = pose_half(g, now=10 * NS + NS // 5, **partner)
    assert req is None and more == [] and [r.key for r in refused] == ['speed']
    assert refused_total(g) == 1 and g.expire(12 * NS) == []


def test_a_third_half_of_a_refused_command_is_judged_anew():
    g = gate()
    vel_half(g, v=(3.5, 0.0, 0.0))
    pose_half(g, now=10 * NS + 100)                # the partner: taken along
    req, refusals = pose_half(g, now=10 * NS + 200)  # one more: a replay, counted
    assert req is None and [r.key for r in refusals] == ['replay']
    assert g.counts == {'speed': 1, 'replay': 1}


def test_a_partner_after_the_timeout_is_counted_as_what_it_is():
    g = gate()
    vel_half(g, v=(3.5, 0.0, 0.0))
    req, refusals = pose_half(g, now=10 * NS + 6 * NS // 10)
    assert req is None and [r.key for r in refusals] == ['stale']


def test_a_duplicate_of_a_pending_half_leaves_the_command_be():
    g = gate()
    pose_half(g)
    _, dup = pose_half(g, now=10 * NS + 100)
    req, refusals = vel_half(g, now=10 * NS + 200)
    assert [r.key for r in dup] == ['replay'] and req is not None and refusals == []


def test_a_partner_of_an_expired_half_goes_uncounted():
    g = gate()
    pose_half(g, stamp=10 * NS + 4 * NS // 10)     # 0.4 s ahead: waits, then expires
    (late,) = g.expire(10 * NS + 6 * NS // 10)
    assert late.key == 'unpaired' and late.stamp == 10 * NS + 4 * NS // 10
    req, refusals = vel_half(g, now=10 * NS + 7 * NS // 10, stamp=10 * NS + 4 * NS // 10)
    assert req is None and refusals == [] and refused_total(g) == 1


def test_refusals_found_after_pairing_carry_the_stamp():
    g = gate()
    req, _ = offer(g)
    refusal = g.refuse('physics', 'the puck is still sliding', req.stamp)
    assert refusal.stamp == 10 * NS and g.counts['physics'] == 1


def test_the_memory_of_refused_halves_is_bounded_and_forgotten_by_age():
    g = gate()
    for k in range(5000):                     # a flood of refused lone halves
        pose_half(g, now=10 * NS + k, stamp=10 * NS + k, frame='map')
    assert len(g._refused) <= 4096
    later = 11 * NS                           # a timeout on: all of them are forgotten
    pose_half(g, now=later, stamp=later, frame='map')
    assert len(g._refused) == 1
