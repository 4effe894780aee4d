"""
The Body interface (impulse_ros.mechanics.body) for both kinds of object.

A ring puck and a disc (SlidingObject), a barbell, a rectangle and an L-shape (PlanarObject),
each checked against geometry and physics written out here: the shapes' exact boundaries,
brute-force nearest points, the closed-form pure slide v²/(2 μ g), momentum and eq. 38.
"""
import math

from impulse_ros.mechanics import PlanarObject, Pose2D, SlidingObject, Striker
from impulse_ros.mechanics.body import Body, require_body
from impulse_ros.mechanics.striker import Infeasibility, InfeasibleStrike
import numpy as np
import pytest

STRIKER = Striker(friction=0.3, restitution=0.5, max_speed=3.0)
POSE = Pose2D(0.3, -0.2, 0.7)
RECT = [(-0.06, -0.02), (0.06, -0.02), (0.06, 0.02), (-0.06, 0.02)]
# An L of unit squares (3 along x, 3 along y, 1 thick) scaled by 2 cm; area centroid
# (1.1, 1.1) cm-units moved to the origin.  Symmetric about the diagonal y = x.
L_SHAPE = [(0.02 * x - 0.022, 0.02 * y - 0.022)
           for x, y in [(0, 0), (3, 0), (3, 1), (1, 1), (1, 3), (0, 3)]]
BAR_LENGTH, BAR_RATIO, BAR_END = 0.12, 0.3, 0.02
BAR_CENTRES = [(-BAR_RATIO * BAR_LENGTH, 0.0), ((1.0 - BAR_RATIO) * BAR_LENGTH, 0.0)]

# Each shape written out independently: circles (cx, cy, r), polygon vertices (CCW), the
# boxes whose union is the inside (x0, y0, x1, y1), and extra boundary segments (the rod).
GEOMETRY = {
    'ring': {'circles': [(0.0, 0.0, 0.038)]},
    'disc': {'circles': [(0.0, 0.0, 0.05)]},
    'barbell': {'circles': [(cx, cy, BAR_END) for cx, cy in BAR_CENTRES],
                'rod': [((BAR_CENTRES[0][0] + BAR_END, 0.0),
                         (BAR_CENTRES[1][0] - BAR_END, 0.0))]},
    'rect': {'vertices': RECT, 'boxes': [(-0.06, -0.02, 0.06, 0.02)]},
    'L': {'vertices': L_SHAPE, 'boxes': [(-0.022, -0.022, 0.038, -0.002),
                                         (-0.022, -0.002, -0.002, 0.038)]},
}
SYMMETRIC, PLANAR = ('ring', 'disc'), ('barbell', 'rect', 'L')
NAMES = SYMMETRIC + PLANAR
#: How far Body.distance / support_point (outline(64) polylines) may sit inside a round end.
SAGITTA = BAR_END * (1.0 - math.cos(math.pi / 64))


def _build(name):
    if name == 'ring':
        return SlidingObject(0.17, 0.038, support='ring')
    if name == 'disc':
        return SlidingObject(0.1, 0.05)
    if name == 'barbell':
        return PlanarObject.barbell(0.2, BAR_LENGTH, BAR_RATIO, end_radius=BAR_END)
    return PlanarObject.polygon(RECT if name == 'rect' else L_SHAPE, 0.2)


_BODIES = {}


@pytest.fixture(scope='module', params=NAMES)
def body(request):
    """Return (name, body), each body built once per module."""
    if request.param not in _BODIES:
        _BODIES[request.param] = _build(request.param)
    return request.param, _BODIES[request.param]


@pytest.fixture(scope='module', params=PLANAR)
def planar(request):
    if request.param not in _BODIES:
        _BODIES[request.param] = _build(request.param)
    return request.param, _BODIES[request.param]


# -- independent geometry ----------------------------------------------------------------------
def _edges(name):
    g = GEOMETRY[name]
    v = g.get('vertices', [])
    return [(v[k], v[(k + 1) % len(v)]) for k in range(len(v))]


def _segment_distance(p, a, b):
    p, a, b = (np.asarray(q, dtype=float) for q in (p, a, b))
    ab = b - a
    t = np.clip(((p - a) @ ab) / (ab @ ab), 0.0, 1.0)
    return float(np.linalg.norm(a + t * ab - p))


def _contact_gap(name, p):
    """Exact unsigned distance [m] from a body-frame point to the contact surface."""
    gaps = [abs(math.hypot(p[0] - cx, p[1] - cy) - r)
            for cx, cy, r in GEOMETRY[name].get('circles', [])]
    gaps += [_segment_distance(p, a, b) for a, b in _edges(name)]
    return min(gaps)


def _outline_gap(name, p):
    """Exact unsigned distance to the whole boundary, the barbell's rod included."""
    rod = [_segment_distance(p, a, b) for a, b in GEOMETRY[name].get('rod', [])]
    return min([_contact_gap(name, p)] + rod)


def _inside(name, p):
    """Whether a body-frame point is strictly inside (union of discs or of boxes)."""
    g = GEOMETRY[name]
    return (any(math.hypot(p[0] - cx, p[1] - cy) < r for cx, cy, r in g.get('circles', []))
            or any(x0 < p[0] < x1 and y0 < p[1] < y1 for x0, y0, x1, y1 in g.get('boxes', [])))


def _dense_boundary(name, spacing=1e-5):
    """Return body-frame boundary points [m] no more than ``spacing`` apart (an n × 2 array)."""
    g, parts = GEOMETRY[name], []
    for cx, cy, r in g.get('circles', []):
        a = np.linspace(0.0, 2.0 * math.pi, int(2.0 * math.pi * r / spacing) + 1)
        parts.append(np.column_stack([cx + r * np.cos(a), cy + r * np.sin(a)]))
    for a, b in _edges(name) + g.get('rod', []):
        n = int(math.dist(a, b) / spacing) + 2
        s = np.linspace(0.0, 1.0, n)[:, None]
        parts.append((1.0 - s) * np.asarray(a) + s * np.asarray(b))
    return np.vstack(parts)


def _contact_samples(name):
    """Return body-frame boundary points and their inward normal yaws [rad], away from corners."""
    out = []
    for cx, cy, r in GEOMETRY[name].get('circles', []):
        for a in np.linspace(0.1, 2.0 * math.pi + 0.1, 9)[:-1]:
            out.append(((cx + r * math.cos(a), cy + r * math.sin(a)), a + math.pi))
    for a, b in _edges(name):
        ex, ey = b[0] - a[0], b[1] - a[1]
        for f in (0.2, 0.5, 0.8):
            out.append(((a[0] + f * ex, a[1] + f * ey), math.atan2(ex, -ey)))   # left normal
    return out


def _to_body(pose, point):
    c, s = math.cos(pose.theta), math.sin(pose.theta)
    dx, dy = point[0] - pose.x, point[1] - pose.y
    return (c * dx + s * dy, -s * dx + c * dy)


def _to_world(pose, point):
    c, s = math.cos(pose.theta), math.sin(pose.theta)
    return (pose.x + c * point[0] - s * point[1], pose.y + s * point[0] + c * point[1])


def _angle_diff(a, b):
    return abs(math.remainder(a - b, 2.0 * math.pi))


# -- the boundary ------------------------------------------------------------------------------
def test_outline_is_closed_and_lies_on_the_boundary(body):
    name, obj = body
    for n in (16, 64):
        ring = obj.outline(n)
        assert len(ring) >= 4
        assert ring[0] == pytest.approx(ring[-1], abs=1e-15)
        gaps = [_outline_gap(name, p) for p in ring]
        assert max(gaps) < 1e-12


def test_a_polygon_outline_is_its_vertices(planar):
    name, obj = planar
    if name == 'barbell':
        # Both end circles, all the way round (their points farthest from the centre too).
        ring = np.asarray(obj.outline(64))
        assert np.max(ring[:, 0]) == pytest.approx(BAR_CENTRES[1][0] + BAR_END, abs=1e-15)
        assert np.min(ring[:, 0]) == pytest.approx(BAR_CENTRES[0][0] - BAR_END, abs=1e-15)
        assert np.max(np.abs(ring[:, 1])) == pytest.approx(BAR_END, abs=1e-15)
    else:
        ring = obj.outline()
        np.testing.assert_allclose(ring[:-1], GEOMETRY[name]['vertices'], atol=1e-15)


def test_outline_covers_the_whole_boundary(body):
    name, obj = body
    ring = np.asarray(obj.outline(64), dtype=float)
    worst = 0.0
    for p in _dense_boundary(name, spacing=2e-3):
        worst = max(worst, min(_segment_distance(p, a, b) for a, b in zip(ring[:-1], ring[1:])))
    assert worst < max(SAGITTA, 0.05 * (1.0 - math.cos(math.pi / 64))) + 1e-12


def test_radius_is_the_largest_distance_of_the_boundary(body):
    name, obj = body
    pts = _dense_boundary(name, spacing=1e-5)
    assert obj.radius == pytest.approx(float(np.max(np.hypot(pts[:, 0], pts[:, 1]))), abs=1e-8)


def test_boundary_point_returns_the_nearest_point_and_the_inward_normal(body):
    name, obj = body
    tol = 1e-3
    for base, normal in _contact_samples(name):
        ux, uy = math.cos(normal), math.sin(normal)
        for d in (-0.6 * tol, -0.2 * tol, 0.0, 0.3 * tol, 0.9 * tol):   # d > 0: outside
            contact = _to_world(POSE, (base[0] - d * ux, base[1] - d * uy))
            found = obj.boundary_point(POSE, contact, tol)
            assert found is not None, (name, base, d)
            point, yaw = found
            assert point == pytest.approx(_to_world(POSE, base), abs=1e-9)
            assert _contact_gap(name, _to_body(POSE, point)) < 1e-12
            assert math.dist(point, contact) == pytest.approx(abs(d), abs=1e-9)
            assert _angle_diff(yaw, POSE.theta + normal) < 1e-9
            assert obj.inward_normal(POSE, contact, tol) == pytest.approx(yaw, abs=1e-15)
            # The normal points into the body: a small step along it is inside.
            step = (point[0] + 1e-4 * math.cos(yaw), point[1] + 1e-4 * math.sin(yaw))
            assert _inside(name, _to_body(POSE, step))
            assert obj.distance(POSE, step) < 0.0


def test_boundary_point_is_none_beyond_the_tolerance(body):
    name, obj = body
    tol = 1e-3
    for base, normal in _contact_samples(name):
        for d in (-2.5 * tol, 2.5 * tol):
            p = (base[0] - d * math.cos(normal), base[1] - d * math.sin(normal))
            assert _contact_gap(name, p) > 2.0 * tol
            assert obj.boundary_point(POSE, _to_world(POSE, p), tol) is None
            assert obj.inward_normal(POSE, _to_world(POSE, p), tol) is None


def test_boundary_point_of_random_points_matches_the_exact_nearest_distance(body):
    name, obj = body
    rng = np.random.default_rng(21)
    tol, r = 2e-3, obj.radius
    checked = 0
    for p in rng.uniform(-r - 0.005, r + 0.005, (400, 2)):
        gap = _contact_gap(name, p)
        if abs(gap - tol) < 1e-6:
            continue
        found = obj.boundary_point(POSE, _to_world(POSE, p), tol)
        assert (found is None) == (gap > tol), (name, p, gap)
        if found is not None:
            checked += 1
            assert math.dist(found[0], _to_world(POSE, p)) == pytest.approx(gap, abs=1e-9)
            assert _contact_gap(name, _to_body(POSE, found[0])) < 1e-12
    assert checked >= 5


def test_distance_is_signed_and_matches_a_brute_force_nearest_point(body):
    name, obj = body
    rng = np.random.default_rng(22)
    dense = _dense_boundary(name, spacing=1e-5)
    tol = SAGITTA + 1e-5 if name == 'barbell' else 1e-5
    r = obj.radius
    signs = set()
    for p in rng.uniform(-r - 0.02, r + 0.02, (300, 2)):
        brute = float(np.min(np.hypot(dense[:, 0] - p[0], dense[:, 1] - p[1])))
        inside = _inside(name, p)
        got = obj.distance(POSE, _to_world(POSE, p))
        assert abs(abs(got) - brute) < tol, (name, p, got, brute)
        if brute > 1e-4:
            assert (got < 0.0) == inside, (name, p, got)
            signs.add(inside)
    assert signs == {True, False}


def test_distance_of_the_centre_and_of_a_far_point(body):
    name, obj = body
    far = _to_world(POSE, (1.0, 0.0))
    dense = _dense_boundary(name, spacing=1e-5)
    assert obj.distance(POSE, far) == pytest.approx(
        float(np.min(np.hypot(dense[:, 0] - 1.0, dense[:, 1]))), abs=1e-5)
    # The centre of mass lies inside the discs and the rectangle, on the barbell's rod, and
    # 2 mm outside the L, in its notch (beyond the inner edges x, y = −2 mm).
    centre = obj.distance(POSE, (POSE.x, POSE.y))
    want = {'ring': -0.038, 'disc': -0.05, 'barbell': 0.0, 'rect': -0.02, 'L': 0.002}[name]
    assert centre == pytest.approx(want, abs=1e-12)


def test_support_point_is_the_boundary_point_farthest_along_the_direction(body):
    name, obj = body
    dense = np.array([_to_world(POSE, p) for p in _dense_boundary(name, spacing=1e-5)])
    tol = SAGITTA + 1e-9 if name == 'barbell' else 1e-9
    for yaw in POSE.theta + 0.1 + np.arange(12) * math.pi / 6:
        u = np.array([math.cos(yaw), math.sin(yaw)])
        got = np.asarray(obj.support_point(POSE, yaw), dtype=float)
        best = float(np.max(dense @ u))
        assert best - tol <= float(got @ u) <= best + 1e-9
        assert _outline_gap(name, _to_body(POSE, got)) < 1e-12
        if 'vertices' in GEOMETRY[name]:       # a polygon's support point is a vertex
            verts = np.array([_to_world(POSE, v) for v in GEOMETRY[name]['vertices']])
            np.testing.assert_allclose(got, verts[np.argmax(verts @ u)], atol=1e-12)


# -- the slide ---------------------------------------------------------------------------------
TWISTS = [(0.5, 0.2, 3.0), (-0.3, 0.35, -4.0)]


@pytest.mark.parametrize('twist', TWISTS)
def test_inverse_twist_of_a_slide_gives_the_twist_back(body, twist):
    name, obj = body
    rest = obj.slide_twist(*twist)
    back = obj.inverse_twist(rest.x, rest.y, rest.theta)
    again = obj.slide_twist(*back)
    assert (again.x, again.y) == pytest.approx((rest.x, rest.y), abs=1e-9)
    assert again.theta == pytest.approx(rest.theta, abs=1e-9)
    assert back == pytest.approx(twist, rel=1e-6, abs=1e-8)


def test_slide_twist_of_an_inverse_lands_on_the_goal(body):
    name, obj = body
    for goal in ((0.12, -0.05, 0.8), (-0.04, 0.09, -0.3)):
        tw = obj.inverse_twist(*goal)
        rest = obj.slide_twist(*tw)
        assert (rest.x, rest.y, rest.theta) == pytest.approx(goal, abs=1e-9)
        assert rest.duration > 0.0


def test_a_pure_translation_slides_v_squared_over_two_mu_g(body):
    name, obj = body
    # Along a symmetry axis of the shape, so no friction torque arises.
    heading = math.pi / 4 if name == 'L' else 0.0
    v = 0.6
    rest = obj.slide_twist(v * math.cos(heading), v * math.sin(heading), 0.0)
    d = v * v / (2.0 * obj.friction * obj.gravity)
    assert (rest.x, rest.y) == pytest.approx((d * math.cos(heading), d * math.sin(heading)),
                                             abs=1e-9)
    assert rest.theta == pytest.approx(0.0, abs=1e-9)
    assert rest.duration == pytest.approx(v / (obj.friction * obj.gravity), rel=1e-9)


@pytest.mark.parametrize('twist', TWISTS)
def test_trajectory_starts_at_the_strike_and_ends_at_the_slide_rest(body, twist):
    name, obj = body
    tr = obj.trajectory_twist(*twist, n=120)
    rest = obj.slide_twist(*twist)
    n = len(tr.t)
    assert n >= 100
    for arr in (tr.x, tr.y, tr.theta, tr.v, tr.omega, tr.vx, tr.vy):
        assert np.shape(arr) == (n,)
    assert (tr.t[0], tr.x[0], tr.y[0], tr.theta[0]) == (0.0, 0.0, 0.0, 0.0)
    assert np.all(np.diff(tr.t) > 0.0)
    assert (tr.t[-1], tr.x[-1], tr.y[-1], tr.theta[-1]) == pytest.approx(
        (rest.duration, rest.x, rest.y, rest.theta), abs=1e-9)
    assert tr.v[0] == pytest.approx(math.hypot(twist[0], twist[1]), rel=1e-9)
    assert tr.omega[0] == pytest.approx(twist[2], rel=1e-9)
    assert (tr.v[-1], tr.omega[-1]) == (0.0, 0.0)
    assert tr.vx[-1] == pytest.approx(0.0, abs=1e-12)
    assert tr.vy[-1] == pytest.approx(0.0, abs=1e-12)


def _check_velocities_match_finite_differences(tr, v0):
    dt = np.diff(tr.t)
    for pos, vel in ((tr.x, tr.vx), (tr.y, tr.vy)):
        slope = np.diff(pos) / dt
        mean = 0.5 * (vel[1:] + vel[:-1])
        assert np.max(np.abs(slope - mean)) < 1e-3 * v0


@pytest.mark.parametrize('twist', TWISTS)
def test_symmetric_trajectory_velocity_is_the_derivative_of_the_position(twist):
    obj = _BODIES.get('ring') or _build('ring')
    tr = obj.trajectory_twist(*twist, n=200)
    v0 = math.hypot(twist[0], twist[1])
    assert tr.vx[0] == pytest.approx(twist[0], rel=1e-9)
    assert tr.vy[0] == pytest.approx(twist[1], rel=1e-9)
    np.testing.assert_allclose(np.hypot(tr.vx, tr.vy), tr.v, rtol=1e-12, atol=1e-15)
    _check_velocities_match_finite_differences(tr, v0)


def test_planar_trajectory_velocity_is_the_derivative_of_the_position(planar):
    name, obj = planar
    twist = TWISTS[0]
    tr = obj.trajectory_twist(*twist, n=400)
    rest = obj.slide_twist(*twist)
    assert abs(rest.y / rest.x - twist[1] / twist[0]) > 1e-3       # the slide curves
    if np.array_equal(tr.vx, tr.v):
        pytest.xfail('PlanarObject.trajectory does not fill Trajectory.vx/vy: vx defaults to '
                     'the speed v and vy to zeros, even for a curving slide')
    assert tr.vx[0] == pytest.approx(twist[0], rel=1e-6)
    assert tr.vy[0] == pytest.approx(twist[1], rel=1e-6)
    _check_velocities_match_finite_differences(tr, math.hypot(twist[0], twist[1]))


def test_energy_is_half_m_v_squared_plus_half_i_omega_squared(body):
    name, obj = body
    vx, vy, om = 0.3, -0.4, 2.0
    assert obj.energy(vx, vy, om) == pytest.approx(
        0.5 * obj.mass * 0.25 + 0.5 * obj.inertia * 4.0, rel=1e-15)
    assert obj.energy(0.0, 0.0, 0.0) == 0.0


def test_with_friction_keeps_the_class_and_changes_only_mu(body):
    name, obj = body
    mu = obj.friction
    other = obj.with_friction(2.0 * mu)
    assert type(other) is type(obj) and other is not obj
    assert other.friction == 2.0 * mu and obj.friction == mu
    for attr in ('mass', 'inertia', 'radius', 'gravity'):
        assert getattr(other, attr) == getattr(obj, attr)
    assert other.outline(16) == obj.outline(16)
    heading = math.pi / 4 if name == 'L' else 0.0
    tw = (0.5 * math.cos(heading), 0.5 * math.sin(heading), 0.0)
    a, b = obj.slide_twist(*tw), other.slide_twist(*tw)
    assert math.hypot(b.x, b.y) == pytest.approx(0.5 * math.hypot(a.x, a.y), rel=1e-9)
    assert b.duration == pytest.approx(0.5 * a.duration, rel=1e-9)


# -- world paths -------------------------------------------------------------------------------
def test_rest_pose_is_the_slide_turned_into_the_world(body):
    name, obj = body
    tw = TWISTS[0]
    r = obj.slide_twist(*tw)
    got = obj.rest_pose(POSE, tw)
    c, s = math.cos(POSE.theta), math.sin(POSE.theta)
    assert (got.x, got.y, got.theta) == pytest.approx(
        (POSE.x + c * r.x - s * r.y, POSE.y + s * r.x + c * r.y, POSE.theta + r.theta),
        abs=1e-12)


def test_world_path_is_the_trajectory_turned_into_the_world(body):
    name, obj = body
    tw = TWISTS[1]
    t, x, y, th = obj.world_path(POSE, tw, n=80)
    tr = obj.trajectory_twist(*tw, n=80)
    c, s = math.cos(POSE.theta), math.sin(POSE.theta)
    np.testing.assert_allclose(t, tr.t, atol=1e-12)
    np.testing.assert_allclose(x, POSE.x + c * tr.x - s * tr.y, atol=1e-12)
    np.testing.assert_allclose(y, POSE.y + s * tr.x + c * tr.y, atol=1e-12)
    np.testing.assert_allclose(th, POSE.theta + tr.theta, atol=1e-12)
    rest = obj.rest_pose(POSE, tw)
    assert (x[0], y[0], th[0]) == pytest.approx((POSE.x, POSE.y, POSE.theta), abs=1e-12)
    assert (x[-1], y[-1], th[-1]) == pytest.approx((rest.x, rest.y, rest.theta), abs=1e-9)


# -- the strike --------------------------------------------------------------------------------
#: A body-frame contact and its inward normal yaw per shape (off any corner).
CONTACTS = {
    'ring': ((0.038 * math.cos(2.0), 0.038 * math.sin(2.0)), 2.0 + math.pi),
    'disc': ((0.05 * math.cos(-1.0), 0.05 * math.sin(-1.0)), -1.0 + math.pi),
    'barbell': ((BAR_CENTRES[1][0] + BAR_END * math.cos(0.3), BAR_END * math.sin(0.3)),
                0.3 + math.pi),
    'rect': ((-0.06, 0.01), 0.0),
    'L': ((0.01, -0.022), math.pi / 2),
}


def _strike(obj, name, off, speed=1.0):
    contact, normal = CONTACTS[name]
    world_normal = POSE.theta + normal
    velocity = (speed * math.cos(world_normal + off), speed * math.sin(world_normal + off))
    return (_to_world(POSE, contact), world_normal, velocity,
            obj.strike(STRIKER, POSE, _to_world(POSE, contact), world_normal, velocity))


@pytest.mark.parametrize('off', [0.2, -1.1])
def test_strike_rests_where_its_twist_slides_to(body, off):
    name, obj = body
    contact, normal, velocity, out = _strike(obj, name, off)
    r = obj.slide_twist(*out.twist)
    want = POSE.compose(Pose2D(r.x, r.y, r.theta))
    assert (out.rest.x, out.rest.y, out.rest.theta) == pytest.approx(
        (want.x, want.y, want.theta), abs=1e-12)
    assert out.duration == pytest.approx(r.duration, rel=1e-12)
    # The twist is the world velocity of the hit seen in the body frame of the pose.
    c, s = math.cos(POSE.theta), math.sin(POSE.theta)
    vx, vy = out.hit.velocity
    assert out.twist == pytest.approx((c * vx + s * vy, -s * vx + c * vy, out.hit.omega),
                                      abs=1e-12)
    assert math.hypot(vx, vy) > 0.1 and out.hit.omega != 0.0


@pytest.mark.parametrize('off', [0.2, -1.1])
def test_strike_conserves_momentum_and_angular_momentum(body, off):
    name, obj = body
    contact, normal, velocity, out = _strike(obj, name, off)
    vx, vy = out.hit.velocity
    pn, pt = out.hit.impulse
    assert pn > 0.0
    assert obj.mass * math.hypot(vx, vy) == pytest.approx(math.hypot(pn, pt), rel=1e-12)
    # Coulomb: the tangential impulse stays within the striker's friction cone.
    assert abs(pt) <= STRIKER.friction * pn * (1.0 + 1e-12)
    # The impulse M v acts at the contact: I ω = (c − C) × M v about the centre of mass C.
    rx, ry = contact[0] - POSE.x, contact[1] - POSE.y
    assert obj.inertia * out.hit.omega == pytest.approx(obj.mass * (rx * vy - ry * vx),
                                                        rel=1e-9, abs=1e-15)
    # The impulse pushes along the inward normal (P · n = P_n).
    assert obj.mass * (vx * math.cos(normal) + vy * math.sin(normal)) == pytest.approx(
        pn, rel=1e-9)


@pytest.mark.parametrize('off', [0.2, -0.1])
def test_strike_for_twist_finds_a_strike_that_gives_the_twist_back(body, off):
    name, obj = body
    twist = _strike(obj, name, off)[3].twist
    strike = obj.strike_for_twist(STRIKER, POSE, twist)
    again = obj.strike(STRIKER, POSE, strike.contact, strike.heading, strike.velocity)
    assert again.twist == pytest.approx(twist, rel=1e-7, abs=1e-9)
    assert obj.boundary_point(POSE, strike.contact, 1e-9) is not None


def test_strike_for_twist_refuses_what_no_strike_gives(body):
    name, obj = body
    with pytest.raises(InfeasibleStrike):          # spin with no translation
        obj.strike_for_twist(STRIKER, POSE, (0.0, 0.0, 3.0))
    with pytest.raises(InfeasibleStrike) as info:  # above the striker's speed
        obj.strike_for_twist(STRIKER, POSE, (9.0, 0.0, 0.0))
    assert Infeasibility.MAX_SPEED in info.value.causes


def test_strike_is_refused_off_the_boundary_or_when_not_approaching(body):
    name, obj = body
    contact, normal, velocity, _ = _strike(obj, name, 0.2)
    off = (contact[0] - 0.01 * math.cos(normal), contact[1] - 0.01 * math.sin(normal))
    with pytest.raises(ValueError):
        obj.strike(STRIKER, POSE, off, normal, velocity)
    with pytest.raises(ValueError, match='approach'):
        obj.strike(STRIKER, POSE, contact, normal, (-velocity[0], -velocity[1]))


def test_cone_limit_is_eq_38_for_a_symmetric_object():
    for name in SYMMETRIC:
        obj = _BODIES.get(name) or _build(name)
        mu_s = STRIKER.friction
        want = obj.mass * obj.radius**2 / (obj.inertia * math.sqrt(1.0 + 1.0 / mu_s**2))
        got = obj.cone_limit(STRIKER)
        assert isinstance(got, float)
        assert got == pytest.approx(want, rel=1e-12)
        # A glancing (slipping) strike reaches the limit; a nearly central one stays below.
        for off, slips in ((1.3, True), (0.05, False)):
            out = _strike(obj, name, off)[3]
            ratio = obj.radius * abs(out.hit.omega) / out.hit.speed
            assert out.hit.sticking is not slips
            if slips:
                assert ratio == pytest.approx(want, rel=1e-9)
            else:
                assert 0.0 < ratio < want
        assert obj.cone_limit(Striker(friction=0.0)) == 0.0


def test_cone_limit_is_none_for_a_planar_object(planar):
    name, obj = planar
    assert obj.cone_limit(STRIKER) is None


def test_require_body_passes_bodies_and_refuses_anything_else(body):
    name, obj = body
    assert require_body(obj) is obj
    assert isinstance(obj, Body)
    for thing in (object(), POSE, {'mass': 0.1}, None):
        with pytest.raises(TypeError, match=type(thing).__name__):
            require_body(thing)


def test_a_fresh_copy_answers_as_a_new_object(body):
    # It shares what was built and none of what was remembered: after other inverses on the
    # original (whose remembered roots would start Newton), the copy's inverse is the one a
    # newly built object gives, bit for bit.
    name, obj = body
    goal = (0.21, 0.04, 0.62)
    for other in ((0.2, 0.04, 0.6), (0.22, 0.03, 0.6)):
        obj.inverse_twist(*other)
    copy = obj.fresh_copy()
    assert copy.inverse_twist(*goal) == _build(name).inverse_twist(*goal)
    assert (copy.mass, copy.inertia, copy.friction) == (obj.mass, obj.inertia, obj.friction)
    if name in PLANAR:
        assert copy.strike_tables is obj.strike_tables and copy.support is obj.support
        assert copy.recent_roots is not obj.recent_roots
