"""
Independent brute-force reference for the scene: several bodies, cushions, impacts.

Nothing of :mod:`impulse_ros.mechanics.scene` is used.  The only thing taken from the package
is each body's free slide, ``body.motion(vx, vy, ω)`` (the ground truth of a slide), and its
``mass`` and ``inertia``; the contact geometry is given here explicitly (discs and polygons,
body frame).  Contacts are found by marching time on a fixed grid of ``STEP`` seconds, every
grid interval whose gap could dip below zero (a Lipschitz bound from the point speeds) is
subdivided so nothing tunnels, and a sign change of the true signed distance is bisected to
``TIME_TOL``.  An impact integrates Routh's equations in the normal impulse with small steps
(Coulomb friction with stick and reversal, Poisson restitution); a cushion is a body of
infinite mass.  Contacts at one instant are played one at a time, ranked by (time, objects
before cushions, names); a pair counts as approaching when its contact points close faster
than ``APPROACH`` (rounding of the velocities left by an e = 0 impact does not count).  SI
units, radians, world frame.
"""
import math

import numpy as np

#: [s] the marching step.
STEP = 2e-5
#: [s] the bisection tolerance on a contact time.
TIME_TOL = 1e-13
#: [m] a pair this close at the start of a search, and approaching, is in contact now.
TOUCH = 1e-12
#: [m/s] contact points approach when their normal relative speed exceeds this (rounding).
APPROACH = 1e-9
#: Steps of normal impulse over the compression phase of an impact.
ROUTH_STEPS = 20000
#: Most contacts one simulation plays.
MAX_EVENTS = 60
#: The four cushions: name, outward unit normal, (axis, sign) of the gap of a point.
WALLS = (('x_min', (-1.0, 0.0)), ('y_min', (0.0, -1.0)),
         ('x_max', (1.0, 0.0)), ('y_max', (0.0, 1.0)))


def circle(x, y, r):
    """Return a disc primitive of radius ``r`` [m] centred at body-frame (x, y) [m]."""
    return ('circle', float(x), float(y), float(r))


def polygon(vertices):
    """Return a polygon primitive from counter-clockwise body-frame vertices [m]."""
    v = np.asarray(vertices, dtype=float)
    area = 0.5 * np.sum(v[:, 0] * np.roll(v[:, 1], -1) - np.roll(v[:, 0], -1) * v[:, 1])
    if area <= 0.0:
        raise ValueError('polygon vertices must be counter-clockwise')
    return ('polygon', v)


# -- geometry, vectorised over time --------------------------------------------------------
def _place(shapes, x, y, th):
    """Return the primitives placed at world poses (arrays of T): circles and polygons."""
    c, s = np.cos(th), np.sin(th)
    out = []
    for sh in shapes:
        if sh[0] == 'circle':
            _, px, py, r = sh
            out.append(('circle', x + c * px - s * py, y + s * px + c * py, r))
        else:
            v = sh[1]
            wx = x[:, None] + c[:, None] * v[None, :, 0] - s[:, None] * v[None, :, 1]
            wy = y[:, None] + s[:, None] * v[None, :, 0] + c[:, None] * v[None, :, 1]
            out.append(('polygon', wx, wy))
    return out


def _point_polygon(px, py, wx, wy):
    """
    Return the signed distances (T, k) of points (T, k) to polygons (T, m) (< 0 inside).

    Also the nearest boundary points (T, k) and the nearest edge's index and parameter.
    """
    ax, ay = wx[:, None, :], wy[:, None, :]
    bx, by = np.roll(wx, -1, axis=1)[:, None, :], np.roll(wy, -1, axis=1)[:, None, :]
    ex, ey = bx - ax, by - ay
    qx, qy = px[:, :, None], py[:, :, None]
    u = np.clip(((qx - ax) * ex + (qy - ay) * ey) / (ex * ex + ey * ey), 0.0, 1.0)
    nx, ny = ax + u * ex, ay + u * ey
    d = np.hypot(qx - nx, qy - ny)
    j = np.argmin(d, axis=2)
    take = (np.arange(d.shape[0])[:, None], np.arange(d.shape[1])[None, :], j)
    dist = d[take]
    up = (ay > qy) != (by > qy)
    with np.errstate(divide='ignore', invalid='ignore'):
        cross = ax + (qy - ay) * ex / ey
    inside = np.count_nonzero(up & (cross > qx), axis=2) % 2 == 1
    return np.where(inside, -dist, dist), nx[take], ny[take], j, u[take]


def _primitive_gap(p, q):
    """Return the signed distance (T,) between two placed primitives."""
    if p[0] == 'circle' and q[0] == 'circle':
        return np.hypot(q[1] - p[1], q[2] - p[2]) - p[3] - q[3]
    if p[0] == 'polygon' and q[0] == 'circle':
        p, q = q, p
    if p[0] == 'circle':
        sd = _point_polygon(p[1][:, None], p[2][:, None], q[1], q[2])[0][:, 0]
        return sd - p[3]
    a = _point_polygon(p[1], p[2], q[1], q[2])[0].min(axis=1)
    b = _point_polygon(q[1], q[2], p[1], p[2])[0].min(axis=1)
    return np.minimum(a, b)


def _wall_gap(placed, bounds, wall):
    """Return the least distance (T,) of placed primitives inside a cushion's line."""
    x0, y0, x1, y1 = bounds
    name = wall[0]
    best = None
    for p in placed:
        if p[0] == 'circle':
            gx, gy, r = p[1], p[2], p[3]
        else:
            gx, gy, r = p[1], p[2], 0.0
        g = {'x_min': gx - x0, 'x_max': x1 - gx, 'y_min': gy - y0, 'y_max': y1 - gy}[name] - r
        if g.ndim == 2:
            g = g.min(axis=1)
        best = g if best is None else np.minimum(best, g)
    return best


def _contact_detail(placed_a, placed_b):
    """Return (gap, point, normal from a into b) of two bodies placed at one pose (T = 1)."""
    best = None
    for p in placed_a:
        for q in placed_b:
            for found in _pair_detail(p, q):
                if best is None or found[0] < best[0]:
                    best = found
    return best


def _pair_detail(p, q):
    """Yield candidate (gap, point, normal a → b) of two placed primitives (T = 1)."""
    if p[0] == 'circle' and q[0] == 'circle':
        dx, dy = float(q[1][0] - p[1][0]), float(q[2][0] - p[2][0])
        d = math.hypot(dx, dy)
        n = (dx / d, dy / d)
        g = d - p[3] - q[3]
        k = p[3] + 0.5 * g
        yield g, (float(p[1][0]) + k * n[0], float(p[2][0]) + k * n[1]), n
        return
    if p[0] == 'polygon' and q[0] == 'circle':
        for g, point, n in _pair_detail(q, p):
            yield g, point, (-n[0], -n[1])
        return
    if p[0] == 'circle':
        cx, cy = float(p[1][0]), float(p[2][0])
        sd, nx, ny, _, _ = _point_polygon(p[1][:, None], p[2][:, None], q[1], q[2])
        sd, nx, ny = float(sd[0, 0]), float(nx[0, 0]), float(ny[0, 0])
        dx, dy = nx - cx, ny - cy      # centre to the nearest boundary point
        d = math.hypot(dx, dy)
        n = (dx / d, dy / d) if sd > 0.0 else (-dx / d, -dy / d)
        yield sd - p[3], (nx, ny), n
        return
    # Polygon–polygon: every vertex against the other boundary.
    for (va, vb, flip) in ((p, q, False), (q, p, True)):
        sd, nx, ny, j, u = _point_polygon(va[1], va[2], vb[1], vb[2])
        i = int(np.argmin(sd[0]))
        jj, uu = int(j[0, i]), float(u[0, i])
        m = vb[1].shape[1]
        ex = float(vb[1][0, (jj + 1) % m] - vb[1][0, jj])
        ey = float(vb[2][0, (jj + 1) % m] - vb[2][0, jj])
        if 0.0 < uu < 1.0:
            e = math.hypot(ex, ey)
            out = (ey / e, -ex / e)    # outward normal of the edge (counter-clockwise)
        else:
            dx = float(va[1][0, i] - nx[0, i])
            dy = float(va[2][0, i] - ny[0, i])
            d = math.hypot(dx, dy) or 1.0
            out = (dx / d, dy / d)
        # The vertex belongs to the body the normal points out of the other into.
        n = (out[0], out[1]) if flip else (-out[0], -out[1])
        yield float(sd[0, i]), (float(va[1][0, i]), float(va[2][0, i])), n


def _wall_detail(placed, bounds, wall):
    """Return (gap, point, outward normal) of a body and a cushion (T = 1)."""
    name, normal = wall
    best = None
    for p in placed:
        if p[0] == 'circle':
            pts = [(float(p[1][0]) + p[3] * normal[0], float(p[2][0]) + p[3] * normal[1])]
        else:
            pts = list(zip(p[1][0].tolist(), p[2][0].tolist()))
        for pt in pts:
            g = _wall_gap([('circle', np.array([pt[0]]), np.array([pt[1]]), 0.0)],
                          bounds, wall)[0]
            if best is None or g < best[0]:
                best = (float(g), pt, normal)
    return best


# -- the impact ------------------------------------------------------------------------------
def routh_impulse(w, u, normal, mu, e, steps=ROUTH_STEPS, trace=None):
    """
    Return the impulse (P_n, P_t) on body b of an impact, integrating Routh's equations.

    ``w`` the 2 × 2 inverse-inertia matrix (world), ``u`` the relative contact velocity
    v_a − v_b (world), ``normal`` from a into b, ``mu`` Coulomb friction, ``e`` Poisson
    restitution.  The normal impulse advances in ``steps`` equal steps over compression
    (an estimate); inside a step the slip is linear in the impulse, so a stop of the slip or
    the end of compression is located exactly in the step where it happens.  ``trace``, a
    list, receives the friction mode of every step where it changes ('+', '-', 'stick').
    """
    n = np.asarray(normal, dtype=float)
    t = np.array([-n[1], n[0]])
    q = np.vstack([n, t])
    wl = q @ np.asarray(w, dtype=float) @ q.T
    wnn, wnt, wtn, wtt = float(wl[0, 0]), float(wl[0, 1]), float(wl[1, 0]), float(wl[1, 1])
    un, ut = float(n @ u), float(t @ u)
    if un <= 0.0:
        return 0.0, 0.0
    dp = un / wnn / steps
    pn = pt = 0.0
    pc = None
    stick_ratio = -wtn / wtt
    can_stick = abs(stick_ratio) <= mu
    for _ in range(100 * steps):
        if ut != 0.0:
            k = mu * math.copysign(1.0, ut)      # friction on b along the slip of a on b
        elif can_stick:
            k = stick_ratio
        else:
            k = -mu * math.copysign(1.0, wtn)
        if trace is not None:
            mode = 'stick' if ut == 0.0 and can_stick else '+' if k > 0.0 else '-'
            if not trace or trace[-1] != mode:
                trace.append(mode)
        rn = -(wnn + wnt * k)
        rt = -(wtn + wtt * k)
        h, ends_compression, stops = dp, False, False
        if pc is None:
            if rn < 0.0 and un + rn * h <= 0.0:
                h, ends_compression = -un / rn, True
        else:
            h = min(h, (1.0 + e) * pc - pn)
        if ut != 0.0 and rt != 0.0 and (ut + rt * h) * ut <= 0.0:
            hs = -ut / rt
            if hs < h:
                h, ends_compression, stops = hs, False, True
            elif hs == h:
                stops = True
        pn += h
        pt += k * h
        un += rn * h
        ut = 0.0 if stops or (ut == 0.0 and can_stick) else ut + rt * h
        if ends_compression:
            un, pc = 0.0, pn
            if e == 0.0:
                return pn, pt
        if pc is not None and pn >= (1.0 + e) * pc:
            return pn, pt
    raise RuntimeError('the impact did not end (jam)')


def inverse_inertia(mass, inertia, r):
    """Return the 2 × 2 matrix taking an impulse at arm ``r`` to the change of point velocity."""
    perp = np.array([-r[1], r[0]])
    return np.eye(2) / mass + np.outer(perp, perp) / inertia


# -- the bodies ------------------------------------------------------------------------------
class _Slider:
    """One body: its slides as (start time, world start pose, Motion or None) segments."""

    def __init__(self, name, body, pose, shapes):
        self.name, self.body, self.shapes = name, body, shapes
        self.mass, self.inertia = float(body.mass), float(body.inertia)
        reach = []
        for sh in shapes:
            if sh[0] == 'circle':
                reach.append(math.hypot(sh[1], sh[2]) + sh[3])
            else:
                reach.append(float(np.max(np.hypot(sh[1][:, 0], sh[1][:, 1]))))
        self.reach = max(reach)
        self.segments = [(0.0, (float(pose.x), float(pose.y), float(pose.theta)), None)]
        self._grid = None

    @property
    def end(self):
        """Return when the current slide rests [s]."""
        t0, _, m = self.segments[-1]
        return t0 + (m.duration if m is not None else 0.0)

    @property
    def moving(self):
        """Return whether the current segment slides."""
        return self.segments[-1][2] is not None

    def state(self, t):
        """Return the world (x, y, θ, vx, vy, ω) at ``t`` on the current segment."""
        t0, (x0, y0, th0), m = self.segments[-1]
        if m is None:
            return x0, y0, th0, 0.0, 0.0, 0.0
        x, y, th, vx, vy, om = m.state(t - t0)
        c, s = math.cos(th0), math.sin(th0)
        return (x0 + c * x - s * y, y0 + s * x + c * y, th0 + th,
                c * vx - s * vy, s * vx + c * vy, om)

    def start(self, t, velocity, omega):
        """Begin a slide at ``t`` from the pose there with a world velocity and spin."""
        x, y, th = self.state(t)[:3]
        c, s = math.cos(th), math.sin(th)
        twist = (c * velocity[0] + s * velocity[1], -s * velocity[0] + c * velocity[1], omega)
        m = self.body.motion(*twist) if any(v != 0.0 for v in twist) else None
        if m is not None and m.duration <= 0.0:
            m = None
        self.segments.append((t, (x, y, th), m))
        self._grid = None

    def grid(self, k0, k1):
        """Return world x, y, θ and a point-speed bound at t = k STEP for k in [k0, k1]."""
        t0, _, m = self.segments[-1]
        if self._grid is None:
            first = int(math.floor(t0 / STEP)) + 1
            last = max(int(math.ceil(self.end / STEP)) + 1, first)
            rows = np.array([self.state(k * STEP) for k in range(first, last + 1)])
            speed = np.hypot(rows[:, 3], rows[:, 4]) + np.abs(rows[:, 5]) * self.reach
            self._grid = (first, last, rows[:, 0], rows[:, 1], rows[:, 2], speed)
        first, last, gx, gy, gth, speed = self._grid
        assert k0 >= first
        idx = np.minimum(np.arange(k0, k1 + 1) - first, last - first)
        rest = np.arange(k0, k1 + 1) > last
        return gx[idx], gy[idx], gth[idx], np.where(rest, 0.0, speed[idx])

    def placed(self, t):
        """Return the primitives placed at the pose of ``t`` (T = 1)."""
        x, y, th = self.state(t)[:3]
        return _place(self.shapes, np.array([x]), np.array([y]), np.array([th]))

    def point_velocity(self, t, point):
        """Return the world velocity of a world point moving with the body at ``t``."""
        x, y, _, vx, vy, om = self.state(t)
        return vx - om * (point[1] - y), vy + om * (point[0] - x)


class Outcome:
    """What the reference played: rest poses (x, y, θ), contacts, and every body's slides."""

    def __init__(self, sliders, events):
        self.poses = {}
        for name, sl in sliders.items():
            self.poses[name] = tuple(sl.state(sl.end)[:3])
        self.events = events
        self.segments = {name: sl.segments for name, sl in sliders.items()}


# -- the simulation --------------------------------------------------------------------------
def simulate(bodies, velocities, restitution, friction, table=None):
    """
    Play a scene to rest; return an :class:`Outcome`.

    ``bodies`` a list of (name, body, Pose2D, shapes) in scene order; ``velocities`` maps
    names to world (vx, vy, ω) at t = 0; ``restitution`` and ``friction`` of object contacts;
    ``table`` None (endless) or ((x_min, y_min, x_max, y_max), restitution, friction).
    Each event is a dict: time, kind, names, point, normal, impulse (P_n, P_t on names[1]).
    """
    sliders = {name: _Slider(name, body, pose, shapes) for name, body, pose, shapes in bodies}
    for name, (vx, vy, om) in velocities.items():
        sliders[name].start(0.0, (float(vx), float(vy)), float(om))
    names = [b[0] for b in bodies]
    walls = WALLS if table is not None else ()
    events, t, cache = [], 0.0, {}

    def first(key, sa, sb, wall):
        # A pair whose slides did not change keeps its next contact (if it is still ahead).
        version = (len(sa.segments), len(sb.segments) if sb is not None else 0)
        hit = cache.get(key)
        if hit is None or hit[0] != version or (hit[1] is not None and hit[1] < t):
            hit = cache[key] = (version, _first_contact(sa, sb, wall, table, t))
        return hit[1]

    while len(events) < MAX_EVENTS:
        best = None
        for i, a in enumerate(names):
            for b in names[i + 1:]:
                sa, sb = sliders[a], sliders[b]
                if not (sa.moving or sb.moving):
                    continue
                hit = first((a, b), sa, sb, None)
                if hit is not None and (best is None or (hit, 0, (a, b)) < best[:3]):
                    best = (hit, 0, (a, b), None)
        for a in names:
            if not sliders[a].moving:
                continue
            for wall in walls:
                hit = first((a, wall[0]), sliders[a], None, wall)
                if hit is not None and (best is None or (hit, 1, (a, wall[0])) < best[:3]):
                    best = (hit, 1, (a, wall[0]), wall)
        if best is None:
            return Outcome(sliders, events)
        t, kind, key, wall = best
        events.append(_impact(sliders, key, wall, table, restitution, friction, t))
    raise RuntimeError(f'more than {MAX_EVENTS} contacts')


def _gap_fn(sa, sb, wall, table):
    """Return the scalar gap function of a pair (or of a body and a cushion)."""
    if wall is None:
        def gap(t):
            pa, pb = sa.placed(t), sb.placed(t)
            return float(min(_primitive_gap(p, q)[0] for p in pa for q in pb))
    else:
        def gap(t):
            return float(_wall_gap(sa.placed(t), table[0], wall)[0])
    return gap


def _detail(sa, sb, wall, table, t):
    """Return (gap, point, normal from a into b) of a pair at ``t``."""
    if wall is None:
        return _contact_detail(sa.placed(t), sb.placed(t))
    return _wall_detail(sa.placed(t), table[0], wall)


def _approaching(sa, sb, wall, table, t):
    """Return whether the contact points of a pair approach at ``t``."""
    _, point, n = _detail(sa, sb, wall, table, t)
    ua = sa.point_velocity(t, point)
    ub = sb.point_velocity(t, point) if sb is not None else (0.0, 0.0)
    return (ua[0] - ub[0]) * n[0] + (ua[1] - ub[1]) * n[1] > APPROACH


def _first_contact(sa, sb, wall, table, t_now):
    """Return the first time from ``t_now`` on that a pair meets while approaching, or None."""
    gap = _gap_fn(sa, sb, wall, table)
    g_now = gap(t_now)
    if g_now <= TOUCH and _approaching(sa, sb, wall, table, t_now):
        return t_now
    stop = max(sa.end, sb.end) if sb is not None else sa.end
    if stop <= t_now:
        return None
    k0 = int(math.floor(t_now / STEP)) + 1
    k1 = int(math.ceil(stop / STEP)) + 1
    ga = sa.grid(k0, k1)
    placed_a = _place(sa.shapes, *ga[:3])
    speed = ga[3]
    if wall is None:
        gb = sb.grid(k0, k1)
        placed_b = _place(sb.shapes, *gb[:3])
        g = np.min([_primitive_gap(p, q) for p in placed_a for q in placed_b], axis=0)
        speed = speed + gb[3]
    else:
        g = _wall_gap(placed_a, table[0], wall)
    ts = np.concatenate([[t_now], np.arange(k0, k1 + 1) * STEP])
    g = np.concatenate([[g_now], g])
    sa_now = sa.state(t_now)
    s_now = math.hypot(sa_now[3], sa_now[4]) + abs(sa_now[5]) * sa.reach
    if sb is not None:
        sb_now = sb.state(t_now)
        s_now += math.hypot(sb_now[3], sb_now[4]) + abs(sb_now[5]) * sb.reach
    speed = np.concatenate([[s_now], speed])
    # A Lipschitz bound of the gap over each interval (energy only falls: 10 % margin).
    lip = 1.1 * np.maximum(speed[:-1], speed[1:]) + 1e-9
    dt = np.diff(ts)
    cross = (g[:-1] > 0.0) & (g[1:] <= 0.0)
    dip = (g[:-1] > 0.0) & (g[1:] > 0.0) & (g[:-1] + g[1:] <= lip * dt)
    for j in np.flatnonzero(cross | dip):
        found = _refine(gap, ts[j], ts[j + 1], g[j], g[j + 1], lip[j])
        if found is None:
            continue
        lo, hi = found
        while hi - lo > TIME_TOL:
            mid = 0.5 * (lo + hi)
            if gap(mid) > 0.0:
                lo = mid
            else:
                hi = mid
        if _approaching(sa, sb, wall, table, hi):
            return hi
    return None


def _refine(gap, ta, tb, ga, gb, lip):
    """Return the first sub-interval (lo, hi) with gap(lo) > 0 ≥ gap(hi), or None."""
    if gb <= 0.0:
        return ta, tb
    if ga + gb > lip * (tb - ta) or tb - ta < 1e-12:
        return None
    tm = 0.5 * (ta + tb)
    gm = gap(tm)
    return _refine(gap, ta, tm, ga, gm, lip) or _refine(gap, tm, tb, gm, gb, lip)


def _impact(sliders, key, wall, table, restitution, friction, t):
    """Play one impact at ``t``: new slides for the bodies; return the event."""
    sa = sliders[key[0]]
    sb = sliders[key[1]] if wall is None else None
    _, point, n = _detail(sa, sb, wall, table, t)
    xa, ya, _, vxa, vya, oma = sa.state(t)
    ra = (point[0] - xa, point[1] - ya)
    w = inverse_inertia(sa.mass, sa.inertia, ra)
    u = np.array(sa.point_velocity(t, point))
    if sb is not None:
        xb, yb, _, vxb, vyb, omb = sb.state(t)
        rb = (point[0] - xb, point[1] - yb)
        w = w + inverse_inertia(sb.mass, sb.inertia, rb)
        u = u - np.array(sb.point_velocity(t, point))
        e, mu, kind = restitution, friction, 'object'
    else:
        e, mu, kind = table[1], table[2], 'cushion'
    pn, pt = routh_impulse(w, u, n, mu, e)
    px, py = pn * n[0] - pt * n[1], pn * n[1] + pt * n[0]
    before = {key[0]: sa.state(t)[3:]}
    sa.start(t, (vxa - px / sa.mass, vya - py / sa.mass),
             oma - (ra[0] * py - ra[1] * px) / sa.inertia)
    after = {key[0]: sa.state(t)[3:]}
    if sb is not None:
        before[key[1]] = sb.state(t)[3:]
        sb.start(t, (vxb + px / sb.mass, vyb + py / sb.mass),
                 omb + (rb[0] * py - rb[1] * px) / sb.inertia)
        after[key[1]] = sb.state(t)[3:]
    return {'time': t, 'kind': kind, 'names': key, 'point': point, 'normal': n,
            'impulse': (pn, pt), 'before': before, 'after': after}
