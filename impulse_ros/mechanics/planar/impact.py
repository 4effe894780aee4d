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

import math

import numpy as np
from scipy import optimize

from .. import validate as check
from ..body import Body
from ..striker import Infeasibility, InfeasibleStrike, Strike, Striker

__all__ = ['planar_impact', 'planar_impact_at', 'contact_matrix', 'strike_for_twist',
           'striker_velocity', 'boundary_contacts', 'approach_blocked']


def contact_matrix(obj, contact):
    """K (2×2) [1/kg] of the module docstring for the body-frame contact point c [m]."""
    cx, cy = float(contact[0]), float(contact[1])
    zc = np.array([-cy, cx])
    return np.eye(2) / obj.mass + np.outer(zc, zc) / obj.inertia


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


def planar_impact(obj: Body, striker: Striker, contact, normal, velocity):
    """
    Twist just after a strike on the object at rest (body frame).

    ``contact`` [m] on the boundary, ``normal`` the inward unit normal there, ``velocity``
    the striker velocity [m/s].  Returns (vx, vy [m/s], ω [rad/s], impulse (P_n, P_t) [N s],
    sticking).  ValueError if the contact is off the boundary or the striker does not approach.
    """
    c = np.array([check.real('contact x', contact[0]), check.real('contact y', contact[1])])
    n = np.array([check.real('normal x', normal[0]), check.real('normal y', normal[1])])
    vel = np.array([check.real('velocity x', velocity[0]), check.real('velocity y', velocity[1])])
    nn = math.hypot(*n)
    if nn == 0.0:
        raise ValueError('normal must be a non-zero vector')
    n = n / nn
    obj.support.check_contact(c, n, 1e-6 * obj.radius)
    if float(vel @ n) <= 0.0:
        raise ValueError(f'velocity does not approach the object (normal speed '
                         f'{float(vel @ n):.3g} m/s ≤ 0)')
    t = np.array([-n[1], n[0]])
    pn, pt, stuck = _routh(contact_matrix(obj, c), n, t, vel, striker.friction,
                           striker.restitution)
    p = pn * n + pt * t
    omega = float(c[0] * p[1] - c[1] * p[0]) / obj.inertia
    return float(p[0]) / obj.mass, float(p[1]) / obj.mass, omega, (pn, pt), stuck


def planar_impact_at(obj: Body, striker: Striker, pose, contact, normal_yaw, velocity):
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


def boundary_contacts(obj, point, direction):
    """Crossings of the line point + s·direction with the boundary: [(c, inward normal)]."""
    return obj.support.line_crossings(np.asarray(point, dtype=float),
                                      np.asarray(direction, dtype=float))


def approach_blocked(obj, contact, normal):
    """
    Whether the object itself blocks a striker approaching ``contact`` along ``normal``.

    Body frame.  The striker comes in along the inward normal n, so it sweeps the ray
    c − s n (s > 0); the ray must not cross the object elsewhere: the other end disc of a
    barbell (its inner faces are shadowed), or another edge of a non-convex polygon.
    """
    c = np.asarray(contact, dtype=float)
    return obj.support.blocks(c, -np.asarray(normal, dtype=float), 1e-9 * obj.radius)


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


def striker_velocity(obj, striker, c, n, p_target):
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


def strike_for_twist(obj: Body, striker: Striker, pose, vx, vy, omega, check_speed=True):
    """
    Find the strike (world frame) giving the object at ``pose`` the body twist (vx, vy, ω).

    Returns an :class:`impulse_ros.mechanics.symmetric.impact.Strike` (contact [m] on the boundary,
    heading = yaw of the inward normal [rad], striker velocity [m/s]), the least striker speed
    among the boundary crossings of the line of action.  Raises InfeasibleStrike with the
    reason when none lies inside the friction cone or within ``striker.max_speed``.
    """
    vx, vy, omega = check.real('vx', vx), check.real('vy', vy), check.real('omega', omega)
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
        vel = striker_velocity(obj, striker, c, n, p)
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
