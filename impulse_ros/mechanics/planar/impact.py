"""
The impact problem (paper §4) for a non-symmetric planar object and a general contact.

Frames and units: SI, radians.  Body frame of the object (REP-103, origin at the centre of mass
C) unless a function says world; world poses are :class:`Pose2D` (x, y, yaw CCW).

An infinite-mass striker moving at V hits the object, at rest, at the boundary point c with the
inward normal n (t = ẑ × n).  An impulse P on the object changes its contact-point velocity by
K P, with the contact inverse-inertia matrix::

    K = (1/M) 𝟙 + (1/I) (ẑ × c)(ẑ × c)ᵀ,                                      (generalises 30–31)

which couples normal and tangent whenever the normal misses C.  Routh's method follows the
impulse along P_n: the striker's velocity relative to the contact point is g = V − K P; while
it slips (g_t ≠ 0) dP = (n + μ_s sign(g_t) t) dP_n; when g_t reaches 0 the contact sticks if
the sticking ratio r = −(tᵀK n)/(tᵀK t) satisfies |r| ≤ μ_s (dP = (n + r t) dP_n), else it
slips the other way.  Compression ends where g_n = 0; restitution is Poisson's hypothesis on
the normal impulse, P_n,final = (1 + e) P_n,compression (energetically consistent, Wang & Mason
1992; Newton's rule on velocities can add energy when the contact slips and sticks).  The
object leaves with v = P/M and ω = (c × P)/I (eqs. 32–34 generalised).

Inverse: a required twist fixes P = M v, and c × P = I ω puts the contact on the line of action
at signed distance I ω / (M |v|) from C.  Candidates are that line's crossings with the boundary
(polygon edges, barbell end circles) where P lies inside the friction cone |P_t| ≤ μ_s P_n;
the forward map is positively homogeneous in V, so the striker velocity is found by a 1-D
search on its direction and a scale; the least striker speed wins.
"""
from __future__ import annotations

from dataclasses import dataclass
import math

import numpy as np
from scipy import optimize

from .object import check_real, PlanarObject
from ..striker import Infeasibility, InfeasibleStrike, Strike, Striker

__all__ = ['planar_impact', 'planar_impact_at', 'contact_matrix', 'strike_for_twist',
           'boundary_contacts', 'approach_blocked', 'PlanarStrikePlan', 'plan_planar_strike',
           'plan_planar_strikes']


def contact_matrix(obj, contact):
    """K (2×2) [1/kg] of the module docstring for the body-frame contact point c [m]."""
    cx, cy = float(contact[0]), float(contact[1])
    zc = np.array([-cy, cx])
    return np.eye(2) / obj.mass + np.outer(zc, zc) / obj.inertia


def _on_boundary(obj, c, n, tol):
    """Raise ValueError unless c lies on the boundary and n is the inward normal there."""
    if obj.kind == 'polygon':
        v = obj.vertices
        w = np.roll(v, -1, axis=0)
        best = math.inf
        normal_ok = False
        for a, b in zip(v, w):
            e = b - a
            ln = math.hypot(*e)
            s = min(max(float(np.dot(c - a, e)) / ln ** 2, 0.0), 1.0)
            dist = math.hypot(*(a + s * e - c))
            best = min(best, dist)
            if dist <= tol:
                inward = np.array([-e[1], e[0]]) / ln      # CCW polygon: left normal is inward
                if 0.0 < s < 1.0:
                    normal_ok |= float(np.dot(inward, n)) > 1.0 - 1e-6
                else:
                    normal_ok |= float(np.dot(inward, n)) > 0.0   # at a vertex: any cone normal
        if best > tol:
            raise ValueError(f'contact is {best:.3g} m from the polygon boundary (tolerance '
                             f'{tol:.3g} m)')
        if not normal_ok:
            raise ValueError('normal is not the inward normal of the boundary at the contact')
        return
    r = obj.end_radius
    for p in obj.points:
        d = p - c
        dist = math.hypot(*d)
        if abs(dist - r) <= tol:
            if float(np.dot(d / dist, n)) < 1.0 - 1e-6:
                raise ValueError('normal is not the inward normal of the end disc at the contact')
            return
    raise ValueError(f'contact is not on an end disc of the barbell (radius {r} m ± {tol:.3g} m)')


def _routh(k_matrix, n, t, vel, mu, e):
    """
    Impulse (P_n, P_t) [N s] and final stick flag of Routh's process (object at rest).

    Piecewise linear in the (P_n, P_t) plane (module docstring): at most a slip, a stick or
    a reversal, the end of compression (g_n = 0) and the end of restitution (Poisson).
    """
    knn, knt, ktt = n @ k_matrix @ n, n @ k_matrix @ t, t @ k_matrix @ t
    gn, gt = float(vel @ n), float(vel @ t)
    pn = pt = 0.0
    pn_end = None
    r_stick = -knt / ktt
    can_stick = abs(r_stick) <= mu
    mode = 'stick' if gt == 0.0 and can_stick else 'slip'
    sg = math.copysign(1.0, gt) if gt != 0.0 else -math.copysign(1.0, knt)
    for _ in range(8):
        ratio = r_stick if mode == 'stick' else mu * sg
        dgn = -(knn + knt * ratio)            # dg_n / dP_n
        dgt = -(knt + ktt * ratio)            # dg_t / dP_n
        limits = []
        if pn_end is None:
            # A slip may drive the striker in (dg_n/dP_n ≥ 0, μ_s |k_nt| ≥ k_nn), but with K
            # positive definite w·K w > 0 for w = (1, μ_s s), so the slip then falls and ends
            # after a finite impulse (a stick or a reversal, where g_n falls): no jam.
            if dgn < 0.0:
                limits.append((gn / -dgn, 'compressed'))
        else:
            limits.append((pn_end - pn, 'end'))
        if mode == 'slip' and dgt * sg < 0.0:
            limits.append((gt / -dgt, 'stuck'))
        step, event = min(limits)
        step = max(step, 0.0)
        pn += step
        pt += ratio * step
        gn += dgn * step
        gt += dgt * step
        if event == 'end':
            break
        if event == 'compressed':
            pn_end = (1.0 + e) * pn
            gn = 0.0
            if pn_end <= pn:
                break
            continue
        gt = 0.0                               # 'stuck'
        if can_stick:
            mode = 'stick'
        else:
            sg = -math.copysign(1.0, knt)
    return pn, pt, mode == 'stick'


def planar_impact(obj: PlanarObject, striker: Striker, contact, normal, velocity):
    """
    Twist just after a strike on the object at rest (body frame).

    ``contact`` [m] on the boundary, ``normal`` the inward unit normal there, ``velocity``
    the striker velocity [m/s].  Returns (vx, vy [m/s], ω [rad/s], impulse (P_n, P_t) [N s],
    sticking).  ValueError if the contact is off the boundary or the striker does not approach.
    """
    c = np.array([check_real('contact x', contact[0]), check_real('contact y', contact[1])])
    n = np.array([check_real('normal x', normal[0]), check_real('normal y', normal[1])])
    vel = np.array([check_real('velocity x', velocity[0]), check_real('velocity y', velocity[1])])
    nn = math.hypot(*n)
    if nn == 0.0:
        raise ValueError('normal must be a non-zero vector')
    n = n / nn
    _on_boundary(obj, c, n, 1e-6 * obj.radius)
    if float(vel @ n) <= 0.0:
        raise ValueError(f'velocity does not approach the object (normal speed '
                         f'{float(vel @ n):.3g} m/s ≤ 0)')
    t = np.array([-n[1], n[0]])
    pn, pt, stuck = _routh(contact_matrix(obj, c), n, t, vel, striker.friction,
                           striker.restitution)
    p = pn * n + pt * t
    omega = float(c[0] * p[1] - c[1] * p[0]) / obj.inertia
    return float(p[0]) / obj.mass, float(p[1]) / obj.mass, omega, (pn, pt), stuck


def planar_impact_at(obj: PlanarObject, striker: Striker, pose, contact, normal_yaw, velocity):
    """
    :func:`planar_impact` of a world-frame strike on the object at rest at ``pose``.

    ``contact`` [m], ``normal_yaw`` [rad] (inward normal) and ``velocity`` [m/s] are world
    frame; the result is :func:`planar_impact`'s, in the body frame of ``pose``.
    """
    c, s = math.cos(pose.theta), math.sin(pose.theta)

    def body(x, y):
        return c * x + s * y, -s * x + c * y
    return planar_impact(obj, striker, body(contact[0] - pose.x, contact[1] - pose.y),
                         body(math.cos(normal_yaw), math.sin(normal_yaw)),
                         body(velocity[0], velocity[1]))


def _edge_crossings(vertices, p0, u):
    """Yield (s, edge vector) where the line p0 + s·u crosses a polygon edge (ends included)."""
    for a, b in zip(vertices, np.roll(vertices, -1, axis=0)):
        e = b - a
        den = u[0] * e[1] - u[1] * e[0]
        if den == 0.0:
            continue
        w = a - p0
        r = (w[0] * u[1] - w[1] * u[0]) / den
        if -1e-12 <= r <= 1.0 + 1e-12:
            yield (w[0] * e[1] - w[1] * e[0]) / den, e


def boundary_contacts(obj, point, direction):
    """Crossings of the line point + s·direction with the boundary: [(c, inward normal)]."""
    p0 = np.asarray(point, dtype=float)
    u = np.asarray(direction, dtype=float)
    out = []
    if obj.kind == 'polygon':
        return [(p0 + s * u, np.array([-e[1], e[0]]) / math.hypot(*e))
                for s, e in _edge_crossings(obj.vertices, p0, u)]
    rad = obj.end_radius
    uu = float(u @ u)
    for ctr in obj.points:
        w = p0 - ctr
        b = float(w @ u)
        disc = b * b - uu * (float(w @ w) - rad * rad)
        if disc < 0.0:
            continue
        for sgn in (-1.0, 1.0):
            s = (-b + sgn * math.sqrt(disc)) / uu
            c = p0 + s * u
            out.append((c, (ctr - c) / rad))
    return out


def approach_blocked(obj, contact, normal):
    """
    Whether the object itself blocks a striker approaching ``contact`` along ``normal``.

    Body frame.  The striker comes in along the inward normal n, so it sweeps the ray
    c − s n (s > 0); the ray must not cross the object elsewhere: the other end disc of a
    barbell (its inner faces are shadowed), or another edge of a non-convex polygon.
    """
    c = np.asarray(contact, dtype=float)
    d = -np.asarray(normal, dtype=float)
    tiny = 1e-9 * obj.radius
    if obj.kind == 'polygon':
        return any(s > tiny for s, _ in _edge_crossings(obj.vertices, c, d))
    rad = obj.end_radius
    for ctr in obj.points:
        w = c - ctr
        cc = float(w @ w) - rad * rad
        if cc <= tiny * rad:
            continue                    # the contact's own disc: the ray leaves it
        b = float(w @ d)
        if b < 0.0 and b * b > cc:
            return True
    return False


def _edge_velocity(k_matrix, n, t, pn, pt, mu, e):
    """
    Least-speed striker velocity V [m/s] whose impulse (P_n, P_t) lies on the cone's edge.

    An impulse with |P_t| = μ_s P_n comes only from a contact that slips the whole impact one
    way, s = sign(P_t): P = P_n w, w = (1, μ_s s) in (n, t), and g = V − K w P_n.  Compression
    ends at g_n = 0 and Poisson ends the impact at P_n = (1 + e) V_n / (K w)_n, which fixes
    V_n = P_n (K w)_n / (1 + e) (none when (K w)_n ≤ 0: such a slip never ends compression).
    The slip persists while s g_t ≥ 0 over the impulse (linear in P_n), so the least |V| takes
    the least s V_t ≥ max(0, s (K w)_t P_n), 1e-12 relative above it so that the slip
    direction is decided (a frictionless contact, μ_s = 0, takes V_t = 0).  Returns None when
    no striker gives the impulse.
    """
    s = 0.0 if mu == 0.0 else math.copysign(1.0, pt)
    kw = k_matrix @ (n + mu * s * t)
    kwn, kwt = float(kw @ n), float(kw @ t)
    if kwn <= 0.0:
        return None
    vn = pn * kwn / (1.0 + e)
    vt = s * (max(s * kwt * pn, 0.0) * (1.0 + 1e-12) + 1e-12 * vn)
    return vn * n + vt * t


def _striker_velocity(obj, striker, c, n, p_target):
    """
    Least-speed striker velocity V (body frame) whose Routh impulse at (c, n) is p_target.

    Inside the friction cone a 1-D root search on the direction of V (the map is positively
    homogeneous in |V|), then a scale; on the cone's edge (within 1e-12 of it) the closed
    form of :func:`_edge_velocity`, where the impulse direction is the same for a whole
    interval of striker directions.
    """
    t = np.array([-n[1], n[0]])
    k_matrix = contact_matrix(obj, c)
    pn, pt = float(p_target @ n), float(p_target @ t)
    mu = striker.friction
    if pn > 0.0 and abs(pt) >= mu * pn * (1.0 - 1e-12):
        return _edge_velocity(k_matrix, n, t, pn, pt, mu, striker.restitution)
    target = math.atan2(pt, pn)

    def impulse(phi):
        vel = math.cos(phi) * n + math.sin(phi) * t
        pn, pt, _ = _routh(k_matrix, n, t, vel, striker.friction, striker.restitution)
        return pn, pt

    def angle(phi):
        pn, pt = impulse(phi)
        return math.atan2(pt, pn) - target
    lo, hi = -0.5 * math.pi + 1e-9, 0.5 * math.pi - 1e-9
    flo, fhi = angle(lo), angle(hi)
    if flo > 0.0 or fhi < 0.0:
        return None
    if flo == 0.0 or fhi == 0.0:
        phi = lo if flo == 0.0 else hi
    else:
        phi = optimize.brentq(angle, lo, hi, xtol=1e-15, rtol=1e-15)
    pn, pt = impulse(phi)
    scale = math.hypot(*p_target) / math.hypot(pn, pt)
    return scale * (math.cos(phi) * n + math.sin(phi) * t)


def strike_for_twist(obj: PlanarObject, striker: Striker, pose, vx, vy, omega, check_speed=True):
    """
    Find the strike (world frame) giving the object at ``pose`` the body twist (vx, vy, ω).

    Returns an :class:`impulse_ros.mechanics.symmetric.impact.Strike` (contact [m] on the boundary,
    heading = yaw of the inward normal [rad], striker velocity [m/s]), the least striker speed
    among the boundary crossings of the line of action.  Raises InfeasibleStrike with the
    reason when none lies inside the friction cone or within ``striker.max_speed``.
    """
    vx, vy, omega = check_real('vx', vx), check_real('vy', vy), check_real('omega', omega)
    speed = math.hypot(vx, vy)
    if speed == 0.0:
        raise InfeasibleStrike('a strike cannot give spin without translation (the impulse '
                               'M v would be zero)',
                               Infeasibility.OUTSIDE_CONE)
    p = obj.mass * np.array([vx, vy])
    ph = p / math.hypot(*p)
    delta = obj.inertia * omega / (obj.mass * speed)
    zp = np.array([-ph[1], ph[0]])
    base = -delta * zp                      # c × P̂ = δ on the line c = s P̂ − δ ẑ × P̂
    cands = boundary_contacts(obj, base, ph)
    if not cands:
        raise InfeasibleStrike(f'the line of action (offset {delta:.4g} m from the centre of '
                               f'mass) misses the object (bounding radius {obj.radius:.4g} m)',
                               Infeasibility.MISSES)
    best, reasons = None, []
    for c, n in cands:
        t = np.array([-n[1], n[0]])
        pn, pt = float(p @ n), float(p @ t)
        if pn <= 0.0:
            reasons.append('impulse points out of the object')
            continue
        if approach_blocked(obj, c, n):
            reasons.append('the object blocks the approach to the contact')
            continue
        if abs(pt) > striker.friction * pn * (1.0 + 1e-12):
            reasons.append(f'|P_t|/P_n = {abs(pt) / pn:.3g} > μ_s = {striker.friction}')
            continue
        vel = _striker_velocity(obj, striker, c, n, p)
        if vel is None:
            reasons.append('no striker direction gives that impulse')
            continue
        sp = math.hypot(*vel)
        if best is None or sp < best[0]:
            best = (sp, c, n, vel)
    if best is None:
        raise InfeasibleStrike('no contact on the line of action takes the impulse inside the '
                               'friction cone: ' + '; '.join(sorted(set(reasons))),
                               Infeasibility.OUTSIDE_CONE)
    sp, c, n, vel = best
    if check_speed and sp > striker.max_speed * (1.0 + 1e-12):
        raise InfeasibleStrike(f'the strike needs {sp:.4g} m/s, above striker.max_speed = '
                               f'{striker.max_speed} m/s',
                               Infeasibility.MAX_SPEED)
    cs, sn = math.cos(pose.theta), math.sin(pose.theta)

    def world(v):
        return (cs * v[0] - sn * v[1], sn * v[0] + cs * v[1])
    cw = world(c)
    return Strike((pose.x + cw[0], pose.y + cw[1]), math.atan2(*world(n)[::-1]), world(vel))


@dataclass(frozen=True)
class PlanarStrikePlan:
    """One planned strike on a non-symmetric object and its predicted outcome (world frame)."""

    start: object            #: Pose2D before the strike
    strike: Strike           #: contact, inward-normal heading, striker velocity (world)
    velocity: tuple          #: (vx, vy) [m/s] of the centre of mass after impact, world frame
    omega: float             #: [rad/s]
    predicted: object        #: Pose2D rest pose predicted by the forward slide
    twist: tuple             #: (vx, vy, ω) in the body frame of ``start``
    energy: float            #: [J] kinetic energy given to the object
    duration: float = math.nan   #: [s] predicted time from the strike to rest
    distance: float = math.nan   #: [m] straight-line travel of the centre of mass


def _relative_goal(start, goal):
    dx, dy = goal.x - start.x, goal.y - start.y
    c, s = math.cos(start.theta), math.sin(start.theta)
    return c * dx + s * dy, -s * dx + c * dy, goal.theta - start.theta


def _plan_from_twist(obj, striker, start, tw):
    from ..geometry import Pose2D
    strike = strike_for_twist(obj, striker, start, *tw)
    rest = obj.slide_full(*tw)
    x, y, th = rest.x, rest.y, rest.theta
    c, s = math.cos(start.theta), math.sin(start.theta)
    pred = Pose2D(start.x + c * x - s * y, start.y + s * x + c * y, start.theta + th)
    energy = 0.5 * obj.mass * (tw[0] ** 2 + tw[1] ** 2) + 0.5 * obj.inertia * tw[2] ** 2
    return PlanarStrikePlan(start, strike, (c * tw[0] - s * tw[1], s * tw[0] + c * tw[1]), tw[2],
                            pred, tuple(float(v) for v in tw), energy, rest.duration,
                            math.hypot(x, y))


def _single(obj, striker, start_pose, goal_pose):
    """(single-strike plans, reasons of failure) over the rotation branches (see below)."""
    gx, gy, gth = _relative_goal(start_pose, goal_pose)
    base = math.remainder(gth, 2.0 * math.pi)
    if gx == 0.0 and gy == 0.0 and base == 0.0:
        raise InfeasibleStrike('start and goal coincide: nothing to strike',
                               Infeasibility.COINCIDE)
    reasons, plans = [], []
    tries = [(None, True)]
    if base != 0.0:
        tries.append((base - math.copysign(2.0 * math.pi, base), False))
    for alpha, branches in tries:
        try:
            tw = obj.solve_inverse(gx, gy, base if alpha is None else alpha, branches=branches)
            plans.append(_plan_from_twist(obj, striker, start_pose, tw))
            if alpha is None:
                break
        except (InfeasibleStrike, ValueError) as exc:
            reasons.append(str(exc))
    return plans, reasons


def plan_planar_strike(obj: PlanarObject, striker: Striker, start_pose, goal_pose):
    """
    Least-energy single strike sliding the object from ``start_pose`` to rest at ``goal_pose``.

    Poses are world-frame :class:`Pose2D` (x, y [m], θ [rad]); the rotation is taken modulo 2π
    and both the least-energy branch and the opposite turn are tried.  Raises InfeasibleStrike
    (with the reasons) when neither can be produced by one strike.
    """
    plans, reasons = _single(obj, striker, start_pose, goal_pose)
    if not plans:
        raise InfeasibleStrike('no single strike reaches the goal: ' + '; '.join(reasons),
                               Infeasibility.NO_SINGLE)
    return min(plans, key=lambda p: p.energy)


#: Goals smaller than this many of the table's shortest slides get scaled seeds first.
SMALL_GOAL = 2.0
#: Table seeds considered per chain length, refined in order of their own energy.
SEEDS = 16
#: A seed whose own energy exceeds the best converged chain's by this factor is not refined
#: (a refined chain's energy stays within ~15 % of its seed's on the tables here).
SEED_MARGIN = 1.0
#: At most this many seeds are refined per chain length once one has converged.
REFINE = 2


def _blow_up(obj, rel):
    """Return the factor K ≥ 1.2 that brings a small relative goal to table size, or None."""
    from .chain import SPEEDS
    th = math.remainder(rel[2], 2.0 * math.pi)
    size = max(math.hypot(rel[0], rel[1]), obj.radius * abs(th))
    shortest = SPEEDS[0] ** 2 / (2.0 * obj.friction * obj.gravity)
    if size == 0.0 or size * 1.2 > SMALL_GOAL * shortest:
        return None
    return SMALL_GOAL * shortest / size


#: A last strike may miss the goal by this fraction of the tolerance when no exact one exists.
NEAR_FRACTION = 0.25
#: Gauss–Newton iterations allowed to a near single strike (it lands near or it does not).
NEAR_ITER = 4
#: ... and gives up as soon as a step keeps more than this fraction of the residual.
NEAR_DROP = 0.9


def _check_tolerance(tolerance):
    """Return the (position [m], angle [rad]) tolerance as floats, or None."""
    if tolerance is None:
        return None
    try:
        tol_pair = [check_real('tolerance', t) for t in tolerance]
    except TypeError:
        raise TypeError(f'tolerance must be (position [m], angle [rad]); got {tolerance!r}')
    if len(tol_pair) != 2 or min(tol_pair) <= 0.0:
        raise ValueError(f'tolerance must be two numbers > 0 (position [m], angle [rad]); '
                         f'got {tolerance!r}')
    return tol_pair


class _Search:
    """
    The seeds, refinements and checks of one :func:`plan_planar_strikes` call.

    Built per call and dropped with it: no state outlives the call.
    """

    def __init__(self, obj, striker, start, goal):
        from .chain import strike_table
        self.obj, self.striker, self.start, self.goal = obj, striker, start, goal
        self.table = strike_table(obj, striker.friction)
        self.factor = self.table.speed_factor(obj)
        self.rel = _relative_goal(start, goal)
        self.blow = _blow_up(obj, self.rel)

    def build(self, tws):
        """Plans of the body twists played in turn from the start (raise if infeasible)."""
        plans, pose = [], self.start
        for tw in tws:
            plan = _plan_from_twist(self.obj, self.striker, pose, tw)
            plans.append(plan)
            pose = plan.predicted
        return plans

    def seeds(self, legs, count):
        """
        Seeds [(energy [J], features, parameters)], least energy first (ties: nearest first).

        The scaled seeds of a small goal (:func:`_blow_up`), then the table's own.
        """
        from .chain import leg_twist
        out = []
        if self.blow is not None:
            root = math.sqrt(self.blow)
            out = [(f, [[v[0], v[1], v[2] / root] for v in u])
                   for f, u in self.table.seeds(tuple(self.blow * g for g in self.rel), legs,
                                                self.striker, count // 2, self.factor)]
        out += self.table.seeds(self.rel, legs, self.striker, count, self.factor)
        feats = self.table.features
        rated = []
        for rank, (f, u) in enumerate(out):
            tws = [leg_twist(self.obj, feats[k], v, self.table.phi_max) for k, v in zip(f, u)]
            energy = sum(0.5 * self.obj.mass * (t[0] ** 2 + t[1] ** 2)
                         + 0.5 * self.obj.inertia * t[2] ** 2 for t in tws)
            rated.append((energy, rank, f, u))
        return [(e, f, u) for e, _, f, u in sorted(rated)]

    def attempt(self, feats, seed, bound=math.inf, accept=None, within=None, max_iter=30,
                min_drop=None):
        """Refine a seed; (plans, energy) when its chain ends within ``within`` of the goal."""
        from .chain import solve_legs
        got = solve_legs(self.obj, self.table, feats, seed, self.rel, bound=bound,
                         accept=accept, max_iter=max_iter, min_drop=min_drop)
        if got is None:
            return None
        try:
            plans = self.build(got[1])
        except (InfeasibleStrike, ValueError):
            return None         # over the speed limit, or the contact choice changed
        end, goal = plans[-1].predicted, self.goal
        if within is None:
            within = (1e-8 * max(1.0, self.start.distance_to(goal)), 1e-8)
        if math.hypot(end.x - goal.x, end.y - goal.y) > within[0] \
                or abs(math.remainder(end.theta - goal.theta, 2 * math.pi)) > within[1]:
            return None
        return plans, sum(p.energy for p in plans)

    def near(self, tol_pair):
        """Find the least-energy single strike landing within NEAR_FRACTION of the tolerance."""
        tol_p, tol_a = (NEAR_FRACTION * t for t in tol_pair)
        weight = self.table.weight

        def close(r):
            return math.hypot(r[0], r[1]) <= tol_p and abs(r[2]) <= tol_a * weight
        best = None
        for _, feats, seed in self.seeds(1, 1):
            got = self.attempt(feats, seed, math.inf if best is None else best[1], close,
                               (tol_p, tol_a), NEAR_ITER, NEAR_DROP)
            if got is not None and (best is None or got[1] < best[1]):
                best = got
        return best

    def chains(self, max_strikes):
        """
        Least-energy exact chain of the fewest strikes (2 or 3) among the seeds refined.

        Seeds go cheapest first (their own energy); each is refined against the best chain so
        far (a dearer one is given up early); after the first converged chain at most REFINE
        more are refined, none dearer than SEED_MARGIN × the best.
        """
        for legs in range(2, min(max_strikes, 3) + 1):
            best, extra = None, 0
            for energy, feats, seed in self.seeds(legs, SEEDS):
                if best is not None:
                    if energy > SEED_MARGIN * best[1] or extra >= REFINE:
                        break
                    extra += 1
                got = self.attempt(feats, seed, math.inf if best is None else best[1])
                if got is not None and (best is None or got[1] < best[1]):
                    best = got
            if best is not None:
                return best[0]
        return None


def plan_planar_strikes(obj: PlanarObject, striker: Striker, start, goal, max_strikes=4,
                        tolerance=None):
    """
    Strikes from ``start`` to ``goal`` (world Pose2D), the fewest that reach it.

    One strike when :func:`plan_planar_strike` finds one (least energy, exact).  Otherwise
    chains of 2 or 3 (≤ ``max_strikes``) strikes that are feasible by construction (contact
    on an end disc or edge, impulse inside the striker's friction cone with a margin,
    approach not blocked, within ``striker.max_speed``): seeded from the object's table of
    strike rest poses and their pair compositions (for a goal much smaller than the table's
    slides, also from the chains of the goal blown up K-fold with speeds divided by √K:
    small slides are homogeneous of degree two in the twist) and refined by Gauss–Newton
    (:mod:`impulse_ros.mechanics.planar.chain`).  Every seed is refined (one dearer than the
    best chain so far is given up early) and the least total kinetic energy [J] among the
    converged chains with the fewest strikes wins.  The answer depends on the arguments
    alone: nothing is remembered between calls.  Raises InfeasibleStrike, with the reason,
    when no chain within ``max_strikes`` reaches the goal.

    ``tolerance`` (position [m], angle [rad]) also accepts one strike that lands within
    ``NEAR_FRACTION`` of it when no strike reaches the goal exactly.  That ends a goal on a
    real table: a barbell's single strikes reach only a thin slab of poses, so after an
    imperfect strike the exact remaining strike may no longer exist, and exact re-planning
    would then go on prepending small correcting strikes.
    """
    max_strikes = int(max_strikes)
    if max_strikes < 1:
        raise ValueError(f'max_strikes must be ≥ 1; got {max_strikes}')
    tol_pair = _check_tolerance(tolerance)
    plans, reasons = _single(obj, striker, start, goal)
    if plans:
        return [min(plans, key=lambda p: p.energy)]
    first = 'no single strike reaches the goal: ' + '; '.join(reasons)
    search = _Search(obj, striker, start, goal)
    if tol_pair is not None:
        near = search.near(tol_pair)
        if near is not None:
            return near[0]
    plans = search.chains(max_strikes)
    if plans is None:
        raise InfeasibleStrike(f'goal not reachable within {max_strikes} strikes: no feasible '
                               f'chain of strikes converged (single strike: {first})',
                               Infeasibility.TOO_MANY)
    return plans
