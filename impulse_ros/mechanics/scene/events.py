"""
The first contact along two motions: the least root of their gap, found without stepping over.

A body's boundary points move at most as far as its energy allows (friction only takes
energy, :meth:`~..body.Motion.travel`), so over an interval [a, b] the gap between two bodies
changes by at most S(a, b), the sum of how far their boundaries can move.  Then [a, b] holds
no contact when g(a) + g(b) > S(a, b) (the gap cannot dip to zero and come back up within
it): the search proves intervals clear, halves the others, and polishes the first that
changes sign with Brent's method.  Nothing tunnels, whatever the speed: a 5 mm
post at 3 m/s is found like a wall at 0.1 m/s.  A contact counts only while the bodies
approach (the relative normal velocity of the contact points is positive).
"""
from __future__ import annotations

import numpy as np
from scipy.optimize import brentq

__all__ = ['first_contact']

#: Time resolution [s] of the search and of Brent's method; positions follow to ~1e-12 m.
TIME_TOL = 1e-12
#: Gaps below this [m] count as touching when the bodies approach.
TOUCH = 1e-10
#: Gap evaluations one search may spend proving intervals clear; past it (two bodies that
#: stay touching, pressed together without restitution) the rest of the window is scanned
#: in :data:`SCAN` steps for a penetration of :data:`PRESS` while approaching.
BUDGET = 3000
SCAN = 4000
PRESS = 1e-7


def first_contact(gap, travel, approaching, t0, t1):
    """
    Return the first time in [t0, t1] [s] the gap closes while approaching, or None.

    ``gap(t)`` [m] is continuous; ``travel(a, b)`` [m] bounds |gap(τ) − gap(a)| for τ in
    [a, b] (how far the boundaries can move); ``approaching(t)`` says whether the bodies move
    into each other at a touching time.  Intervals are searched earliest first, so the root
    returned is the first one.
    """
    g0 = gap(t0)
    if g0 <= TOUCH and approaching(t0):
        return t0
    if not t1 > t0:
        return None
    stack = [(t0, g0, t1, gap(t1))]
    spent = 0
    while stack:
        a, ga, b, gb = stack.pop()
        spent += 1
        if spent > BUDGET:
            return _scan(gap, approaching, a, t1)
        if ga > 0.0 and gb > 0.0 and ga + gb > travel(a, b):
            continue                                   # provably clear
        if gb <= TOUCH and ga > TOUCH and b - a <= 1e-6:
            root = b if gb > 0.0 else brentq(gap, a, b, xtol=TIME_TOL, rtol=8.9e-16)
            if approaching(root):
                return root
        if b - a <= TIME_TOL:
            continue
        m = 0.5 * (a + b)
        gm = gap(m)
        if gm <= TOUCH and ga > TOUCH and approaching(m) and m - a <= TIME_TOL:
            return m
        stack.append((m, gm, b, gb))                   # the later half is searched second
        stack.append((a, ga, m, gm))
    return None


def _scan(gap, approaching, t0, t1):
    """Return the first step of [t0, t1] where the bodies press into each other, or None."""
    for t in t0 + (t1 - t0) * (1.0 + np.arange(SCAN)) / SCAN:
        if gap(t) < -PRESS and approaching(t):
            return float(t)
    return None
