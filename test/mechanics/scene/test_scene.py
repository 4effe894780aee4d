"""
Scenes (impulse_ros.mechanics.scene): several bodies, cushions and impacts, played to rest.

:meth:`Scene.simulate` is compared to an independent small-step reference
(``test/scene_brute_force.py``: fixed-step marching with a Lipschitz sub-step check, bisection
on the true signed distance, Routh's equations integrated in the normal impulse) on disc,
barbell, box and thin-plate scenes; then checked against physics alone (momentum, energy,
the e = 1 and e = 0 limits) and for its refusals of bad input.
"""
import math

from impulse_ros.mechanics import PlanarObject, Pose2D, SlidingObject
from impulse_ros.mechanics.scene import Scene, Table
import numpy as np
import pytest
import scene_brute_force as bf

PUCK = SlidingObject(0.17, 0.03165, support='ring', friction=0.2).warm_up()
R = PUCK.radius
DISC = [bf.circle(0.0, 0.0, R)]
# A 5 mm post and a thin plate (2 mm × 100 mm) it must not pass through.
POST = SlidingObject(0.01, 0.005, support='disc', friction=0.3).warm_up()
PLATE_VERTICES = [(-0.001, -0.05), (0.001, -0.05), (0.001, 0.05), (-0.001, 0.05)]
PLATE = PlanarObject.polygon(PLATE_VERTICES, 0.02, friction=0.3)
BOX_VERTICES = [(-0.07, -0.03), (0.07, -0.03), (0.07, 0.03), (-0.07, 0.03)]
BOX = PlanarObject.polygon(BOX_VERTICES, 0.2, friction=0.25)
BAR_LENGTH, BAR_RATIO, BAR_END = 0.12, 0.3, 0.02
BARBELL = PlanarObject.barbell(0.1, BAR_LENGTH, BAR_RATIO, end_radius=BAR_END, friction=0.25)
TABLE = ((-0.6, -0.35, 0.6, 0.35), 0.8, 0.2)

POSE_TOL, ANGLE_TOL, TIME_TOL = 1e-6, 1e-6, 1e-7


def shapes_of(body):
    """Return the contact geometry of a test body, written out here (body frame)."""
    if body is PUCK:
        return DISC
    if body is POST:
        return [bf.circle(0.0, 0.0, POST.radius)]
    if body is PLATE:
        return [bf.polygon(PLATE_VERTICES)]
    if body is BOX:
        return [bf.polygon(BOX_VERTICES)]
    if body is BARBELL:
        return [bf.circle(x, y, BAR_END) for x, y in np.asarray(BARBELL.points)]
    raise AssertionError('unknown test body')


def make_scene(items, restitution, friction, table):
    """Return a :class:`Scene` holding ``items`` [(name, body, Pose2D)]."""
    tab = None
    if table is not None:
        tab = Table(bounds=table[0], restitution=table[1], friction=table[2])
    scene = Scene(table=tab, restitution=restitution, friction=friction)
    for name, body, pose in items:
        scene.add(name, body, pose)
    return scene


def wrap(a):
    """Return an angle wrapped to (−π, π]."""
    return math.atan2(math.sin(a), math.cos(a))


def compare(items, velocities, restitution=0.9, friction=0.1, table=None, kinds=None):
    """Simulate with the Scene and the brute force; assert they agree; return both."""
    out = make_scene(items, restitution, friction, table).simulate(velocities)
    ref = bf.simulate([(n, b, p, shapes_of(b)) for n, b, p in items], velocities,
                      restitution, friction, table)
    got = [(c.kind, tuple(c.names)) for c in out.events]
    want = [(c['kind'], tuple(c['names'])) for c in ref.events]
    assert got == want, f'events: scene {got}, brute force {want}'
    if kinds is not None:
        assert [k for k, _ in want] == kinds
    for c, r in zip(out.events, ref.events):
        assert abs(c.time - r['time']) < TIME_TOL, (c, r)
        assert np.allclose(c.point, r['point'], rtol=0.0, atol=1e-6), (c, r)
        assert np.allclose(c.normal, r['normal'], rtol=0.0, atol=1e-6), (c, r)
        assert np.allclose(c.impulse, r['impulse'], rtol=1e-6, atol=1e-9), (c, r)
    for name in ref.poses:
        p, (x, y, th) = out.poses[name], ref.poses[name]
        assert math.hypot(p.x - x, p.y - y) < POSE_TOL, (name, p, (x, y, th))
        assert abs(wrap(p.theta - th)) < ANGLE_TOL, (name, p, (x, y, th))
    return out, ref


def world_velocity(segment, t):
    """Return the world (vx, vy, ω) of a track segment (t0, pose, motion) at ``t``."""
    t0, pose, motion = segment
    if motion is None:
        return 0.0, 0.0, 0.0
    vx, vy, om = motion.state(t - t0)[3:]
    c, s = math.cos(pose.theta), math.sin(pose.theta)
    return c * vx - s * vy, s * vx + c * vy, om


def around(out, index):
    """Return {name: (position, before (vx, vy, ω), after)} for the bodies of one event."""
    ev = out.events[index]
    result = {}
    for name in ev.names:
        if name not in out.tracks:
            continue                      # a cushion
        # Segment j of a body starts at its j-th event.
        j = sum(1 for e in out.events[:index + 1] if name in e.names)
        segs = out.tracks[name]
        p = out.pose_at(name, ev.time)
        result[name] = ((p.x, p.y), world_velocity(segs[j - 1], ev.time),
                        world_velocity(segs[j], ev.time))
    return result


# -- the brute-force comparisons ---------------------------------------------------------------
def test_head_on_discs():
    out, _ = compare([('a', PUCK, Pose2D(0.0, 0.0, 0.0)), ('b', PUCK, Pose2D(0.3, 0.0, 0.0))],
                     {'a': (1.0, 0.0, 0.0)}, kinds=['object'])
    assert out.events[0].normal == pytest.approx((1.0, 0.0), abs=1e-12)


def test_head_on_discs_with_spin():
    compare([('a', PUCK, Pose2D(0.0, 0.0, 0.0)), ('b', PUCK, Pose2D(0.25, 0.0, 0.3))],
            {'a': (0.9, 0.0, 25.0)}, kinds=['object'])


def test_oblique_discs_with_spin():
    out, _ = compare([('a', PUCK, Pose2D(0.0, 0.0, 0.0)),
                      ('b', PUCK, Pose2D(0.3, 0.03, 0.5))],
                     {'a': (1.0, 0.05, 15.0)}, kinds=['object'])
    assert out.poses['b'].theta != pytest.approx(0.5, abs=1e-3)     # friction spun b


@pytest.mark.parametrize('seed', [1, 2, 3])
def test_random_disc_pairs(seed):
    rng = np.random.default_rng(seed)
    d = rng.uniform(0.15, 0.3)
    offset = rng.uniform(-1.6, 1.6) * R
    speed = rng.uniform(1.3, 1.8) * math.sqrt(2.0 * PUCK.friction * PUCK.gravity * d)
    aim = math.atan2(offset, d) + rng.uniform(-0.02, 0.02)
    items = [('a', PUCK, Pose2D(0.0, 0.0, rng.uniform(-3, 3))),
             ('b', PUCK, Pose2D(d, offset, rng.uniform(-3, 3)))]
    compare(items, {'a': (speed * math.cos(aim), speed * math.sin(aim), rng.uniform(-30, 30))},
            restitution=rng.uniform(0.5, 1.0), friction=rng.uniform(0.0, 0.3),
            kinds=['object'])


def test_cushion_at_an_angle_with_spin():
    out, ref = compare([('a', PUCK, Pose2D(0.0, 0.0, 0.0))], {'a': (0.8, 1.0, 12.0)},
                       table=TABLE)
    assert out.events[0].kind == 'cushion' and out.events[0].names == ('a', 'y_max')
    before, after = ref.events[0]['before']['a'], ref.events[0]['after']['a']
    assert abs(after[2] - before[2]) > 1.0        # the cushion's friction changed the spin
    spin = around(out, 0)['a']
    assert spin[2][2] == pytest.approx(after[2], abs=1e-6)


def test_chain_of_three_discs():
    out, _ = compare([('a', PUCK, Pose2D(0.0, 0.0, 0.0)), ('b', PUCK, Pose2D(0.15, 0.01, 0.0)),
                      ('c', PUCK, Pose2D(0.3, 0.0, 0.0))],
                     {'a': (1.3, 0.0, -10.0)})
    assert [c.names for c in out.events] == [('a', 'b'), ('b', 'c')]


def test_five_discs_on_a_table():
    items = [('cue', PUCK, Pose2D(-0.45, 0.0, 0.0)), ('d1', PUCK, Pose2D(-0.32, 0.015, 0.5)),
             ('d2', PUCK, Pose2D(-0.18, 0.06, 1.0)), ('d3', PUCK, Pose2D(-0.05, 0.13, 2.0)),
             ('d4', PUCK, Pose2D(0.3, -0.25, 0.0))]
    out, _ = compare(items, {'cue': (1.8, 0.0, 5.0)}, table=TABLE,
                     kinds=['object'] * 3 + ['cushion'])
    assert [c.names for c in out.events][-1] == ('d3', 'y_max')


def test_touching_chain_plays_one_contact_at_a_time():
    # b and c touch: a's hit on b is followed at the same instant by b on c, then a on b ...
    items = [('a', PUCK, Pose2D(0.0, 0.0, 0.0)), ('b', PUCK, Pose2D(0.2, 0.0, 0.0)),
             ('c', PUCK, Pose2D(0.2 + 2 * R, 0.0, 0.0))]
    out, _ = compare(items, {'a': (1.0, 0.0, 0.0)}, restitution=0.5, friction=0.1)
    assert len(out.events) >= 3
    assert all(c.time == out.events[0].time for c in out.events[:3])


@pytest.mark.parametrize('seed', [4, 5, 6])
def test_random_planar_bodies_hit_a_disc(seed):
    # Off-centre normals couple normal and tangent: high friction to make slip stop and turn.
    rng = np.random.default_rng(seed)
    body = BOX if seed % 2 == 0 else BARBELL
    y = rng.uniform(-0.05, 0.05)
    items = [('body', body, Pose2D(0.0, 0.0, rng.uniform(-math.pi, math.pi))),
             ('a', PUCK, Pose2D(0.25, y, 0.0))]
    compare(items, {'body': (rng.uniform(1.4, 1.8), rng.uniform(-0.1, 0.1) + y,
                             rng.uniform(-15.0, 15.0))},
            restitution=rng.uniform(0.3, 0.9), friction=rng.uniform(0.3, 0.8),
            kinds=['object'])


def test_barbell_hits_a_disc_twice_and_the_slip_reverses():
    # The second impact's slip stops where sticking is outside the cone: it turns (Routh).
    trace = []
    impulse = bf.routh_impulse

    def traced(*args, **kwargs):
        modes = []
        trace.append(modes)
        return impulse(*args, trace=modes, **kwargs)
    bf.routh_impulse = traced
    try:
        out, _ = compare([('bar', BARBELL, Pose2D(0.0, 0.0, -1.34)),
                          ('a', PUCK, Pose2D(0.25, 0.037, 0.0))],
                         {'bar': (1.64, 0.0925, 6.5)}, restitution=0.85, friction=0.13,
                         kinds=['object', 'object'])
    finally:
        bf.routh_impulse = impulse
    assert trace == [['-', 'stick'], ['-', '+']]


def _body_point(out, name, t, point):
    """Return a world point in the body frame of ``name`` at time ``t``."""
    return np.asarray(out.pose_at(name, t).inverse().apply(point))


def test_barbell_end_hits_a_disc():
    out, _ = compare([('bar', BARBELL, Pose2D(0.0, 0.0, 0.2)),
                      ('a', PUCK, Pose2D(0.2, 0.04, 0.0))],
                     {'bar': (0.9, 0.0, 3.0)}, kinds=['object'])
    c = out.events[0]
    local = _body_point(out, 'bar', c.time, c.point)
    end = np.asarray(BARBELL.points)[1]
    assert np.hypot(*(local - end)) == pytest.approx(BAR_END, abs=1e-9)   # on the far end
    assert local[0] > end[0]


def test_box_vertex_hits_a_disc():
    out, _ = compare([('box', BOX, Pose2D(0.0, 0.0, 0.5)), ('a', PUCK, Pose2D(0.2, 0.01, 0.0))],
                     {'box': (0.9, 0.0, 0.0)}, kinds=['object'])
    c = out.events[0]
    local = _body_point(out, 'box', c.time, c.point)
    assert np.min(np.hypot(*(np.asarray(BOX_VERTICES) - local).T)) < 1e-9


def test_box_vertex_hits_a_cushion():
    out, _ = compare([('box', BOX, Pose2D(0.3, 0.0, 0.4))], {'box': (1.6, 0.2, 2.0)},
                     table=TABLE)
    c = out.events[0]
    assert c.names == ('box', 'x_max') and c.normal == pytest.approx((1.0, 0.0))
    local = _body_point(out, 'box', c.time, c.point)
    assert np.min(np.hypot(*(np.asarray(BOX_VERTICES) - local).T)) < 1e-9
    assert c.point[0] == pytest.approx(TABLE[0][2], abs=1e-9)


@pytest.mark.parametrize('lateral, hits', [(0.0, True), (0.0545, True), (0.0556, False)])
def test_fast_post_and_thin_plate(lateral, hits):
    # Broadside into the 2 mm plate, clipping its corner, and just past its end.
    out, _ = compare([('post', POST, Pose2D(0.0, lateral, 0.0)),
                      ('plate', PLATE, Pose2D(0.2, 0.0, 0.0))],
                     {'post': (3.0, 0.0, 0.0)}, restitution=0.5, friction=0.1)
    assert bool(out.events) == hits
    if not hits:
        assert out.poses['plate'] == Pose2D(0.2, 0.0, 0.0)


def test_reference_impulse_is_the_closed_form_for_discs():
    # The brute force's Routh integration against the notes' disc formulae (W diagonal).
    m_a, m_b, i_a, i_b, r_a, r_b = 0.17, 0.05, 8.5e-5, 1.2e-5, 0.03, 0.02
    kn = 1 / m_a + 1 / m_b
    kt = kn + r_a ** 2 / i_a + r_b ** 2 / i_b
    w = np.diag([kn, kt])
    for un, ut, mu, e in [(1.0, 0.3, 0.5, 0.9), (1.0, 0.3, 0.02, 0.9), (0.7, -2.0, 0.1, 0.0),
                          (0.5, 0.0, 0.3, 0.6)]:
        pn, pt = bf.routh_impulse(w, np.array([un, ut]), (1.0, 0.0), mu, e)
        assert pn == pytest.approx((1 + e) * un / kn, rel=1e-12)
        stick = ut / kt
        want = stick if abs(stick) <= mu * pn else math.copysign(mu * pn, ut)
        assert pt == pytest.approx(want, rel=1e-12, abs=1e-15)


# -- physics, without the brute force --------------------------------------------------------
def _momenta(bodies, state, origin):
    """Return linear momentum (px, py) and angular momentum about ``origin``."""
    px = py = lz = 0.0
    for body, ((x, y), (vx, vy, om)) in zip(bodies, state):
        px += body.mass * vx
        py += body.mass * vy
        lz += body.mass * ((x - origin[0]) * vy - (y - origin[1]) * vx) + body.inertia * om
    return px, py, lz


def _energy(bodies, velocities):
    return sum(b.energy(*v) for b, v in zip(bodies, velocities))


@pytest.mark.parametrize('kind', ['discs', 'box'])
def test_momentum_and_energy_through_an_impact(kind):
    other = PUCK if kind == 'discs' else BOX
    items = [('a', PUCK, Pose2D(0.0, 0.0, 0.0)), ('b', other, Pose2D(0.3, 0.04, 0.7))]
    out = make_scene(items, 0.8, 0.3, None).simulate({'a': (1.2, 0.0, 20.0)})
    assert out.events and out.events[0].kind == 'object'
    ev = around(out, 0)
    bodies = [PUCK, other]
    pos = [ev['a'][0], ev['b'][0]]
    before = [ev['a'][1], ev['b'][1]]
    after = [ev['a'][2], ev['b'][2]]
    for origin in [(0.0, 0.0), out.events[0].point, (1.0, -2.0)]:
        m0 = _momenta(bodies, list(zip(pos, before)), origin)
        m1 = _momenta(bodies, list(zip(pos, after)), origin)
        assert m1 == pytest.approx(m0, rel=1e-9, abs=1e-12)
    assert _energy(bodies, after) <= _energy(bodies, before) * (1 + 1e-12)


def test_energy_never_increases_at_an_impact():
    items = [('cue', PUCK, Pose2D(-0.4, 0.0, 0.0)), ('d1', PUCK, Pose2D(-0.15, 0.02, 0.0)),
             ('d2', PUCK, Pose2D(0.05, -0.05, 1.0)), ('box', BOX, Pose2D(0.25, 0.12, 2.0))]
    bodies = {n: b for n, b, _ in items}
    out = make_scene(items, 0.95, 0.3, TABLE).simulate({'cue': (1.5, 0.02, 30.0)})
    assert len(out.events) >= 2
    for i, ev in enumerate(out.events):
        moved = around(out, i)
        e0 = sum(bodies[n].energy(*v[1]) for n, v in moved.items())
        e1 = sum(bodies[n].energy(*v[2]) for n, v in moved.items())
        assert e1 <= e0 * (1 + 1e-12), (ev, e0, e1)


def test_elastic_frictionless_equal_discs_exchange_velocities():
    items = [('a', PUCK, Pose2D(0.0, 0.0, 0.0)), ('b', PUCK, Pose2D(0.3, 0.0, 0.0))]
    out = make_scene(items, 1.0, 0.0, None).simulate({'a': (1.0, 0.0, 7.0)})
    assert [c.names for c in out.events] == [('a', 'b')]
    ev = around(out, 0)
    va0, vb1 = ev['a'][1], ev['b'][2]
    assert ev['a'][2][:2] == pytest.approx((0.0, 0.0), abs=1e-9)
    assert vb1[:2] == pytest.approx(va0[:2], rel=1e-9)
    assert ev['a'][2][2] == pytest.approx(va0[2], rel=1e-9)       # no friction: spin kept
    assert vb1[2] == pytest.approx(0.0, abs=1e-9)
    assert out.events[0].impulse == pytest.approx((PUCK.mass * va0[0], 0.0), abs=1e-9)


def test_perfectly_plastic_impact_stops_the_normal_relative_velocity():
    # The post (μ 0.3) brakes harder than the puck (μ 0.2) it pushes: they part after e = 0.
    items = [('post', POST, Pose2D(0.0, 0.0, 0.0)), ('a', PUCK, Pose2D(0.2, 0.0, 0.3))]
    out = make_scene(items, 0.0, 0.2, None).simulate({'post': (1.5, 0.0, 0.0)})
    assert [c.names for c in out.events] == [('post', 'a')]
    ev, c = around(out, 0), out.events[0]
    u = []
    for name in ('post', 'a'):
        (x, y), _, (vx, vy, om) = ev[name]
        u.append((vx - om * (c.point[1] - y), vy + om * (c.point[0] - x)))
    un = (u[0][0] - u[1][0]) * c.normal[0] + (u[0][1] - u[1][1]) * c.normal[1]
    assert abs(un) < 1e-9


def test_oblique_perfectly_plastic_impact_is_one_contact():
    items = [('post', POST, Pose2D(0.0, 0.0, 0.0)), ('a', PUCK, Pose2D(0.2, 0.02, 0.3))]
    out, _ = compare(items, {'post': (1.5, 0.0, 0.0)}, restitution=0.0, friction=0.2,
                     kinds=['object'])


@pytest.mark.parametrize('body, twist', [(PUCK, (0.3, 0.4, 5.0)), (BOX, (0.5, 0.1, 3.0)),
                                         (BARBELL, (0.4, -0.2, -2.0))])
def test_a_slide_starts_at_its_twist(body, twist):
    # What every impact relies on: a new Motion starts from the twist it was given.
    assert body.motion(*twist).state(0.0)[3:] == pytest.approx(twist, rel=1e-12)


# -- refusals ----------------------------------------------------------------------------------
def test_a_name_twice_is_refused():
    scene = make_scene([('a', PUCK, Pose2D(0.0, 0.0, 0.0))], 0.9, 0.1, TABLE)
    with pytest.raises(ValueError, match="'a'"):
        scene.add('a', PUCK, Pose2D(0.3, 0.0, 0.0))


def test_overlapping_objects_are_refused():
    scene = make_scene([('a', PUCK, Pose2D(0.0, 0.0, 0.0))], 0.9, 0.1, TABLE)
    with pytest.raises(ValueError, match="'b'.*overlaps.*'a'"):
        scene.add('b', PUCK, Pose2D(2 * R - 1e-4, 0.0, 0.0))
    scene.add('c', PUCK, Pose2D(2 * R, 0.0, 0.0))      # touching is allowed
    with pytest.raises(ValueError, match="'box'"):
        scene.add('box', BOX, Pose2D(0.0, -0.05, 0.0))


def test_an_object_outside_the_table_is_refused():
    scene = make_scene([], 0.9, 0.1, TABLE)
    with pytest.raises(ValueError, match="'a'.*x_max"):
        scene.add('a', PUCK, Pose2D(0.6 - R + 1e-4, 0.0, 0.0))
    with pytest.raises(ValueError, match="'box'"):
        scene.add('box', BOX, Pose2D(0.0, 0.33, 0.0))


def test_an_unknown_name_is_refused():
    scene = make_scene([('a', PUCK, Pose2D(0.0, 0.0, 0.0))], 0.9, 0.1, TABLE)
    with pytest.raises(ValueError, match="'ghost'"):
        scene.simulate({'ghost': (1.0, 0.0, 0.0)})


@pytest.mark.parametrize('velocity, word', [((math.nan, 0.0, 0.0), 'vx'),
                                            ((0.0, math.inf, 0.0), 'vy'),
                                            ((0.0, 0.0, -math.inf), 'omega')])
def test_non_finite_velocities_are_refused(velocity, word):
    scene = make_scene([('a', PUCK, Pose2D(0.0, 0.0, 0.0))], 0.9, 0.1, TABLE)
    with pytest.raises(ValueError, match=word):
        scene.simulate({'a': velocity})


def test_too_many_contacts_name_the_busiest_pair():
    # A puck at 20 m/s in a 0.4 m box of elastic cushions: nothing rests, yet the message
    # said "a resting contact chatters".
    sc = Scene(Table((-0.2, -0.2, 0.2, 0.2), 1.0, 0.0), 1.0, 0.0)
    sc.add('a', PUCK, Pose2D(0.0, 0.0, 0.0))
    with pytest.raises(ValueError, match=r'more than 200 contacts in one simulation, \d+ of '
                                         r'them between a and x_max.*or a strike too fast'):
        sc.simulate({'a': (20.0, 3.0, 0.0)})


def _box_overlap(pa, pb, half=(0.07, 0.03)):
    """Overlap area [m²] of two unturned boxes (independent of the scene's gaps)."""
    wx = min(pa.x, pb.x) + 2 * half[0] - max(pa.x, pb.x)
    wy = min(pa.y, pb.y) + 2 * half[1] - max(pa.y, pb.y)
    return max(wx, 0.0) * max(wy, 0.0)


@pytest.mark.parametrize('gap', [0.0, 1e-3])
def test_a_box_pushes_a_box_end_to_end_and_does_not_spin_it(gap):
    # Touching end to end with their long edges in line, every vertex stayed on the other's
    # boundary: no event, and the struck box slid 14 cm² into the other.  Face on, the impulse
    # went through one corner: equal boxes (e = 1, μ = 0) left at 0.18 and 0.60 m/s, ±9 rad/s.
    sc = Scene(None, 1.0, 0.0)
    sc.add('a', BOX, Pose2D(0.0, 0.0, 0.0))
    sc.add('b', BOX, Pose2D(0.14 + gap, 0.0, 0.0))
    out = sc.simulate({'a': (1.0, 0.0, 0.0)})
    assert [c.names for c in out.events] == [('a', 'b')]
    c = out.events[0]
    assert c.point[1] == pytest.approx(0.0, abs=1e-12)       # the middle of the faces
    assert out.poses['a'].x == pytest.approx(gap, abs=1e-9)    # an elastic swap: a stops
    assert out.poses['a'].theta == 0.0 and out.poses['b'].theta == 0.0
    assert _box_overlap(out.poses['a'], out.poses['b']) == 0.0


def test_a_box_flat_on_a_cushion_bounces_without_spin():
    bounds, e = (-0.6, -0.35, 0.6, 0.35), 1.0
    sc = Scene(Table(bounds, e, 0.0), 0.9, 0.1)
    sc.add('box', BOX, Pose2D(0.0, 0.0, 0.0))
    out = sc.simulate({'box': (0.0, 1.5, 0.0)})
    assert [c.names for c in out.events] == [('box', 'y_max')]
    assert out.events[0].point == pytest.approx((0.0, 0.35), abs=1e-9)
    assert out.poses['box'].theta == 0.0 and out.poses['box'].x == 0.0
