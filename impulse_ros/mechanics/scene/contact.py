"""
The impact of two free rigid bodies in planar contact (Routh's method).

Contact point c, unit normal n from body a into body b, tangent t = (−n_y, n_x); r_a = c − p_a,
r_b = c − p_b.  The relative velocity of the contact points is u = (v_a + ω_a × r_a) −
(v_b + ω_b × r_b); u·n > 0 approaches.  An impulse P on b (−P on a) changes u by −W P with

    W = (1/m_a + 1/m_b) 𝟙 + r_a^⊥ r_a^⊥ᵀ / I_a + r_b^⊥ r_b^⊥ᵀ / I_b,   r^⊥ = (−r_y, r_x),

coupling normal and tangent whenever a normal misses a centre of mass (a polygon's vertex, a
barbell's end).  A cushion is a body of infinite mass and inertia (its terms drop out).

Routh's method follows u along the normal impulse P_n: while the contact slips, friction on
b is μ P_n along the slip (Coulomb), dP_t = μ s dP_n with s the sign of u·t; when the slip
stops the contact sticks if the impulse that keeps u·t = 0 lies inside the friction cone,
and otherwise slips again the other way.  Compression ends where u·n = 0, at P_n = P_c;
Poisson's restitution ends the impact at P_n = (1 + e) P_c.  The path is piecewise linear in
P_n, so each phase is solved exactly (no steps).  Table friction during the impulse is
neglected, as in the paper's §4.  Energy never increases (tests check it).
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

__all__ = ['Impulse', 'inverse_inertia', 'resolve']

_MAX_PHASES = 16


class Impulse(NamedTuple):
    """The impulse on body b (−it on a), world frame, and in contact coordinates."""

    vector: tuple      #: (P_x, P_y) [N s] on b
    normal: float      #: P_n [N s] ≥ 0
    tangent: float     #: P_t [N s] along t = (−n_y, n_x)
    sticking: bool     #: whether the contact ended stuck


def inverse_inertia(mass, inertia, r):
    """Return the 2×2 contribution 𝟙/m + r^⊥ r^⊥ᵀ / I of one body (None: infinite mass)."""
    if mass is None:
        return np.zeros((2, 2))
    rp = np.array([-r[1], r[0]])
    return np.eye(2) / mass + np.outer(rp, rp) / inertia


def _phase_slope(w, ut, mu, eps):
    """Return (k, sticking): dP_t/dP_n for the phase ahead, from the slip u·t."""
    if abs(ut) > eps:
        return mu * math.copysign(1.0, ut), False
    k = -w[1, 0] / w[1, 1] if w[1, 1] > 0.0 else 0.0
    if abs(k) <= mu:
        return k, True
    return mu * math.copysign(1.0, k), False


def resolve(w_world, u, normal, mu, e):
    """
    Return the :class:`Impulse` of an impact: Routh's method, exact phase by phase.

    ``w_world`` the 2×2 matrix W (world frame), ``u`` the relative contact velocity (a − b)
    [m/s], ``normal`` n (unit, from a into b), ``mu`` ≥ 0 the contact friction, ``e`` ∈ [0, 1]
    Poisson's restitution.  A contact that does not approach (u·n ≤ 0) takes no impulse.
    """
    n = np.array(normal, dtype=float)
    t = np.array([-n[1], n[0]])
    rot = np.vstack([n, t])
    w = rot @ w_world @ rot.T
    un, ut = float(n @ u), float(t @ u)
    if un <= 0.0:
        return Impulse((0.0, 0.0), 0.0, 0.0, False)
    eps = 1e-12 * (abs(un) + abs(ut))
    pn = pt = 0.0
    target, sticking = None, False
    for _ in range(_MAX_PHASES):
        k, sticking = _phase_slope(w, ut, mu, eps)
        dun, dut = -(w[0, 0] + w[0, 1] * k), -(w[1, 0] + w[1, 1] * k)
        steps = []
        if not sticking and dut * ut < 0.0:
            steps.append((-ut / dut, 'stop'))
        if target is None and dun < 0.0:
            steps.append((-un / dun, 'compressed'))
        if target is not None:
            steps.append((target - pn, 'end'))
        if not steps:     # the normal velocity cannot be stopped in this phase (a jam)
            raise ValueError('the impact jams: the normal velocity grows with the impulse')
        dp, what = min(steps)
        dp = max(dp, 0.0)
        pn, pt, un, ut = pn + dp, pt + k * dp, un + dun * dp, ut + dut * dp
        if what == 'stop':
            ut = 0.0
        elif what == 'compressed':
            un, target = 0.0, (1.0 + e) * pn
            if e == 0.0:
                break
        else:
            break
    vec = pn * n + pt * t
    return Impulse((float(vec[0]), float(vec[1])), pn, pt, sticking)
