"""
The order in which to place several objects at their goals, so that none blocks another.

An object placed at its goal stays there: every later strike keeps clear of it.  So an
object A whose straight way to its goal (a corridor as wide as A) crosses the goal of
another object B, or whose striker's approach (the spot behind A, away from its goal)
B's goal would cover, must be placed before B; and A waits for B when A's corridor
crosses where B lies now and B is still to move.  The precedences form a graph; its
topological order, ties broken by the order the goals arrived, is the order of placement
(a cycle is broken the same way: then a route, a bank shot or a carom has to do).
World frame REP-103, SI units.
"""
from __future__ import annotations

import math

from ..geometry import segment_distance

__all__ = ['Placement', 'placement_order']


class Placement:
    """One object to place: ``name``, its bounding ``radius`` [m], its ``start`` and ``goal``."""

    def __init__(self, name, radius, start, goal):
        self.name, self.radius, self.start, self.goal = name, radius, start, goal


def _crosses(mover, point, radius, room):
    """Whether a disc of ``radius`` at ``point`` lies on ``mover``'s corridor or approach."""
    a, b = (mover.start.x, mover.start.y), (mover.goal.x, mover.goal.y)
    if segment_distance(point, a, b) < mover.radius + radius + room:
        return True
    d = math.hypot(b[0] - a[0], b[1] - a[1])
    if d == 0.0:
        return False
    back = (a[0] - (b[0] - a[0]) / d * (mover.radius + room),
            a[1] - (b[1] - a[1]) / d * (mover.radius + room))
    return math.hypot(point[0] - back[0], point[1] - back[1]) < radius + room


def placement_order(placements, striker_radius, margin=0.0):
    """
    Return the names of ``placements`` in the order to place them (see the module).

    ``placements`` a list of :class:`Placement` in the order their goals arrived;
    ``striker_radius`` [m] of the striker's head, ``margin`` [m] kept from everything.
    """
    room = 2.0 * striker_radius + margin
    n = len(placements)
    before = {k: set() for k in range(n)}          # k must wait for every index in before[k]
    for i, a in enumerate(placements):
        for j, b in enumerate(placements):
            if i == j:
                continue
            if _crosses(a, (b.goal.x, b.goal.y), b.radius, room):
                before[j].add(i)                       # a first, or b's goal blocks a
            elif _crosses(a, (b.start.x, b.start.y), b.radius, room):
                before[i].add(j)                       # b moves out of a's way first
    order, left = [], list(range(n))
    while left:
        ready = [k for k in left if not (before[k] & set(left))]
        k = ready[0] if ready else left[0]            # a cycle: the earliest goal goes
        order.append(k)
        left.remove(k)
    return [placements[k].name for k in order]
