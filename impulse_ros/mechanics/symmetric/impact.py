"""
The impact problem (paper §4): an infinite-mass striker hitting the rim.

World frame: REP-103 planar axes (x forward, y left, yaw counter-clockwise).
The contact point of a round object lies on its rim; the inward contact
normal ``n`` passes through the centre, so in contact coordinates (``n``, and
the tangent ``t = ẑ × n``) the object's inverse inertia is diagonal:
``1/M`` along n and ``1/M + R²/I`` along t.  With the object at rest and the
striker velocity ``V`` unchanged by the impact (infinite mass), Routh's method
gives (Poisson, Newton and energetic restitution coincide here)::

    P_n = M (1 + e) (V·n)
    P_t = (V·t) / (1/M + R²/I)              if |that| ≤ μ_s P_n (sticking)
    P_t = μ_s P_n sign(V·t)                 otherwise (slipping throughout)

and the object leaves with ``v0 = P/M`` and ``ω0 = −R P_t / I``.  The reachable
set is the friction cone of eq. 38, ``v0 ≥ |ω0| (I/(M R)) √(1 + 1/μ_s²)``.
"""

from __future__ import annotations

import math

import numpy as np

from .. import validate as check
from ..body import require_body
from ..striker import ImpactResult, Infeasibility, InfeasibleStrike, Strike, Striker

__all__ = [
    'Striker',
    'Strike',
    'ImpactResult',
    'impact',
    'strike_for',
    'cone_limit',
    'InfeasibleStrike',
    'striker_components',
]


def rim_frame(center, contact, radius, tol):
    """
    Return the contact's inward normal n and tangent t = ẑ × n (unit pairs, world frame).

    Raises ValueError when ``contact`` lies farther than ``tol`` [m] off the rim of
    ``radius`` [m] about ``center`` (internal callers: arguments already checked).
    """
    dx, dy = contact[0] - center[0], contact[1] - center[1]
    dist = math.hypot(dx, dy)
    if not (math.isfinite(dist) and abs(dist - radius) <= tol):
        raise ValueError(
            f'contact point is {dist:.6g} m from the centre, not on the rim (radius '
            f'{radius} m ± {tol} m)'
        )
    n = (-dx / dist, -dy / dist)
    t = (-n[1], n[0])  # ẑ × n
    return n, t


def impact(obj, striker: Striker, center, contact, velocity, rim_tolerance=None):
    """
    Object velocities after a strike at ``contact`` with striker velocity ``velocity``.

    ``obj`` needs ``mass``, ``inertia`` and ``radius``.  Raises ``ValueError``
    when the contact is off the rim or the striker does not approach (V·n ≤ 0).
    """
    require_body(obj)
    check.instance('striker', striker, Striker)
    center = check.point('center', center)
    contact = check.point('contact', contact)
    velocity = check.point('velocity', velocity, 'm/s')
    tol = (1e-3 * obj.radius if rim_tolerance is None
           else check.positive('rim_tolerance', rim_tolerance, 'm'))
    return routh_impact(obj, striker, center, contact, velocity, tol)


def routh_impact(obj, striker: Striker, center, contact, velocity, tol):
    """
    :func:`impact` on arguments already checked (the error analysis calls it thousands of times).

    ``center``, ``contact`` and ``velocity`` are finite pairs, ``tol`` [m] the rim tolerance.
    """
    vx, vy = velocity
    m, inertia, r = obj.mass, obj.inertia, obj.radius
    n, t = rim_frame(center, contact, r, tol)
    un = vx * n[0] + vy * n[1]
    ut = vx * t[0] + vy * t[1]
    if un <= 0.0:
        raise ValueError(f'striker does not approach the object (normal speed {un:.3g} m/s ≤ 0)')
    pn = m * (1.0 + striker.restitution) * un
    pt_stick = ut / (1.0 / m + r * r / inertia)
    sticking = abs(pt_stick) <= striker.friction * pn
    pt = pt_stick if sticking else math.copysign(striker.friction * pn, ut)
    px, py = pn * n[0] + pt * t[0], pn * n[1] + pt * t[1]
    if not all(math.isfinite(c) for c in (px / m, py / m, r * pt / inertia)):
        raise ValueError(f'velocity {(vx, vy)!r} m/s overflows the impact')
    return ImpactResult((px / m, py / m), -r * pt / inertia, (pn, pt), sticking)


def cone_limit(obj, striker: Striker):
    """Largest R|ω0|/v0 one strike can give (eq. 38): κ / √(1 + 1/μ_s²), κ = M R²/I."""
    require_body(obj)
    mu = check.instance('striker', striker, Striker).friction
    if mu == 0.0:
        return 0.0
    return obj.mass * obj.radius**2 / obj.inertia / math.sqrt(1.0 + 1.0 / (mu * mu))


def striker_components(obj, striker: Striker, v0, omega0):
    """
    Striker velocity (normal, tangential) [m/s] in contact coordinates that gives (v0, ω0).

    Vectorised inverse of eqs. 30–31: ``P_t = −I ω0 / R``, ``P_n = √(M² v0² − P_t²)``,
    ``V·n = P_n / (M (1 + e))``, ``V·t = P_t (1/M + R²/I)``.  Outside the
    friction cone (eq. 38) the components are NaN.  Returns (vn, vt, pn, pt).
    """
    require_body(obj)
    check.instance('striker', striker, Striker)
    m, inertia, r = obj.mass, obj.inertia, obj.radius
    v0 = check.real_array('v0', v0, low=0.0, unit='m/s')
    omega0 = check.real_array('omega0', omega0, unit='rad/s')
    pt = -inertia * omega0 / r
    with np.errstate(invalid='ignore'):
        pn = np.sqrt((m * v0) ** 2 - pt * pt)
    inside = (v0 > 0.0) & (np.abs(pt) <= striker.friction * pn * (1.0 + 1e-12))
    pn = np.where(inside, pn, np.nan)
    return pn / (m * (1.0 + striker.restitution)), pt * (1.0 / m + r * r / inertia), pn, pt


def strike_for(obj, striker: Striker, center, heading, v0, omega0, check_speed=True):
    """
    Give the strike that sends the object off at ``v0`` along ``heading`` spinning at ``omega0``.

    Inverse of :func:`impact` (:func:`striker_components`), which fixes the
    contact normal from the split of the impulse.  Raises
    :class:`InfeasibleStrike` outside the friction cone (eq. 38) or above the
    striker's speed limit (when ``check_speed``).
    """
    require_body(obj)
    check.instance('striker', striker, Striker)
    center = check.point('center', center)
    heading = check.real('heading', heading, 'rad')
    v0 = check.nonnegative('v0', v0, 'm/s')
    omega0 = check.real('omega0', omega0, 'rad/s')
    check_speed = check.flag('check_speed', check_speed)
    r = obj.radius
    if v0 * v0 + (r * omega0) ** 2 > 1e300:
        raise ValueError(f'v0 {v0:g} m/s, omega0 {omega0:g} rad/s overflow the strike')
    if obj.mass * v0 <= 0.0:
        raise InfeasibleStrike(
            'a strike cannot give spin without translation (v0 = 0 lies outside the friction '
            'cone)', Infeasibility.OUTSIDE_CONE)
    vn, vt, pn, pt = (float(c) for c in striker_components(obj, striker, v0, omega0))
    if not math.isfinite(vn):
        raise InfeasibleStrike(
            f'(v0={v0:.4g} m/s, ω0={omega0:.4g} rad/s) is outside the friction cone: '
            f'R|ω0|/v0 = {r * abs(omega0) / v0:.4g} > {cone_limit(obj, striker):.4g}',
            Infeasibility.OUTSIDE_CONE)
    delta = math.atan2(pt, pn)  # P is n rotated by +δ
    normal_yaw = float(heading) - delta
    n = (math.cos(normal_yaw), math.sin(normal_yaw))
    t = (-n[1], n[0])
    contact = (center[0] - r * n[0], center[1] - r * n[1])
    vel = (vn * n[0] + vt * t[0], vn * n[1] + vt * t[1])
    s = Strike(contact, normal_yaw, vel)
    if check_speed and s.speed > striker.max_speed * (1.0 + 1e-12):
        raise InfeasibleStrike(
            f'the strike needs {s.speed:.4g} m/s, '
            f'above striker.max_speed = {striker.max_speed} m/s',
            Infeasibility.MAX_SPEED)
    return s
