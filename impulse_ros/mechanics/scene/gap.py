"""
Gaps between placed contact primitives: how far apart two outlines are, where, and along what.

A primitive is a :class:`~..body.Circle` or a :class:`~..body.Polygon` (body frame) placed at
a world pose.  A *gap* is a signed distance [m]: > 0 apart, 0 touching, < 0 overlapping, and
continuous along a motion, so the first contact is its first root.  With it come the contact
point (world) and the unit normal pointing from the first body into the second.  Between two
polygons the first contact is a vertex on an edge, so the gap is the least signed distance of
a vertex of one to the other's boundary, and of its edges' midpoints: two faces in line (boxes
end to end) keep every vertex on the other's boundary while they overlap, and only the
midpoints then go inside.  Where several points tie at the least gap (a face flat on a face or
on a cushion) the contact point is their mean, the middle of the touching segment, and the
normal a face's, so that a square hit is pushed, not spun.
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from ..body import Circle

__all__ = ['Gap', 'place', 'primitive_gap', 'wall_gap', 'signed_distance']


#: [m] Points within this of the least gap touch together (a face against a face or a wall).
TIE = 1e-12


class Gap(NamedTuple):
    """Signed distance [m], contact point (x, y) [m] and unit normal (from the first body)."""

    gap: float
    point: tuple
    normal: tuple


def place(shape, pose):
    """
    Return a primitive in world coordinates: ('circle', (cx, cy), r) or ('polygon', k × 2, 0).

    ``pose`` is a world (x [m], y [m], θ [rad]) triple or a :class:`~..geometry.Pose2D`.
    """
    px, py, th = pose
    c, s = math.cos(th), math.sin(th)
    if isinstance(shape, Circle):
        return ('circle', (px + c * shape.x - s * shape.y, py + s * shape.x + c * shape.y),
                shape.r)
    return ('polygon', [(px + c * x - s * y, py + s * x + c * y) for x, y in shape.vertices],
            0.0)


def signed_distance(vertices, points):
    """
    Signed distances [m] of (n × 2) points to a polygon's boundary (< 0 inside), and more.

    Returns (distance (n,), nearest boundary points (n × 2), outward unit normals (n × 2)):
    the normal is the edge's outward normal, or, at a vertex, the direction from it to the
    point (outward for a point outside).  Inside is the even–odd rule, so the polygon may be
    non-convex; it must be counter-clockwise for the edge normals to point out.
    """
    p = np.asarray(points, dtype=float).reshape(-1, 2)
    a = vertices
    e = np.roll(vertices, -1, axis=0) - a                         # k × 2 edges
    ee = np.einsum('ij,ij->i', e, e)
    w = p[:, None, :] - a[None, :, :]                              # n × k × 2
    t = np.clip(np.einsum('nkj,kj->nk', w, e) / ee, 0.0, 1.0)
    q = a[None, :, :] + t[..., None] * e[None, :, :]
    d = np.hypot(*(p[:, None, :] - q).transpose(2, 0, 1))
    k = np.argmin(d, axis=1)
    rows = np.arange(len(p))
    near, dist = q[rows, k], d[rows, k]
    up = (a[None, :, 1] > p[:, None, 1]) != (np.roll(a, -1, axis=0)[None, :, 1] > p[:, None, 1])
    with np.errstate(divide='ignore', invalid='ignore'):
        cross = a[None, :, 0] + (p[:, None, 1] - a[None, :, 1]) * e[None, :, 0] / e[None, :, 1]
    inside = np.count_nonzero(up & (cross > p[:, None, 0]), axis=1) % 2 == 1
    edge_n = np.column_stack((e[:, 1], -e[:, 0])) / np.sqrt(ee)[:, None]
    tk = t[rows, k]
    at_end = (tk <= 0.0) | (tk >= 1.0)
    diff = p - near
    ln = np.hypot(diff[:, 0], diff[:, 1])
    sign = np.where(inside, -1.0, 1.0)[:, None]
    normal = np.where((at_end & (ln > 0.0))[:, None],
                      diff / np.where(ln > 0.0, ln, 1.0)[:, None] * sign, edge_n[k])
    return np.where(inside, -dist, dist), near, normal


def _circle_circle(ca, ra, cb, rb):
    dx, dy = cb[0] - ca[0], cb[1] - ca[1]
    dist = math.hypot(dx, dy)
    n = (dx / dist, dy / dist) if dist > 0.0 else (1.0, 0.0)
    gap = dist - ra - rb
    return Gap(gap, (ca[0] + n[0] * (ra + 0.5 * gap), ca[1] + n[1] * (ra + 0.5 * gap)), n)


def point_to_polygon(verts, px, py):
    """
    Return (signed distance, nearest point, outward unit normal, nearest is a vertex).

    ``verts`` a sequence of (x, y) counter-clockwise.  The normal is the nearest edge's
    outward normal, or at a nearest vertex the direction from the polygon to the point
    outside it (its reverse inside).  Pure Python, for the few vertices of a contact shape;
    :func:`signed_distance` serves many points at once.
    """
    best, near, normal, inside, at_vertex = math.inf, None, None, False, False
    n = len(verts)
    for k in range(n):
        ax, ay = verts[k]
        bx, by = verts[(k + 1) % n]
        ex, ey = bx - ax, by - ay
        if (ay > py) != (by > py) and px < ax + (py - ay) * ex / ey:
            inside = not inside
        ee = ex * ex + ey * ey
        t = min(max(((px - ax) * ex + (py - ay) * ey) / ee, 0.0), 1.0)
        qx, qy = ax + t * ex, ay + t * ey
        d = math.hypot(px - qx, py - qy)
        if d < best:
            ln = math.sqrt(ee)
            best, near, normal, at_vertex = d, (qx, qy), (ey / ln, -ex / ln), t in (0.0, 1.0)
    if at_vertex and best > 0.0:
        sign = -1.0 if inside else 1.0
        normal = (sign * (px - near[0]) / best, sign * (py - near[1]) / best)
    return (-best if inside else best), near, normal, at_vertex


def _circle_polygon(c, r, verts):
    """Gap from a circle to a polygon; the normal points from the circle into the polygon."""
    d, near, out, _ = point_to_polygon(verts, c[0], c[1])
    return Gap(d - r, near, (-out[0], -out[1]))


def _with_midpoints(verts):
    """Return a polygon's vertices followed by its edges' midpoints."""
    n = len(verts)
    return list(verts) + [(0.5 * (verts[k][0] + verts[(k + 1) % n][0]),
                           0.5 * (verts[k][1] + verts[(k + 1) % n][1])) for k in range(n)]


def _polygon_polygon(va, vb):
    found = []          # (gap, point, normal from a into b, nearest feature is an edge)
    for verts, others, sign in ((va, vb, 1.0), (vb, va, -1.0)):
        for px, py in _with_midpoints(others):   # a point of one against the other's boundary
            d, _, out, at_vertex = point_to_polygon(verts, px, py)
            found.append((d, (px, py), (sign * out[0], sign * out[1]), not at_vertex))
    return _tied(found)


def _tied(found):
    """Return the :class:`Gap` of the least of ``found``, over every point that ties with it."""
    least = min(f[0] for f in found)
    tied = [f for f in found if f[0] <= least + TIE]
    x = sum(f[1][0] for f in tied) / len(tied)
    y = sum(f[1][1] for f in tied) / len(tied)
    normal = next((f[2] for f in tied if f[3]), tied[0][2])      # a face's normal if any
    return Gap(least, (x, y), normal)


def primitive_gap(pa, pb):
    """Return the :class:`Gap` between two placed primitives (normal from ``pa`` into ``pb``)."""
    ka, ga, ra = pa
    kb, gb, rb = pb
    if ka == 'circle' and kb == 'circle':
        return _circle_circle(ga, ra, gb, rb)
    if ka == 'circle':
        return _circle_polygon(ga, ra, gb)
    if kb == 'circle':
        g = _circle_polygon(gb, rb, ga)
        return Gap(g.gap, g.point, (-g.normal[0], -g.normal[1]))
    return _polygon_polygon(ga, gb)


def wall_gap(prim, wall):
    """Return the :class:`Gap` from a placed primitive to a cushion (normal: into the wall)."""
    kind, geom, r = prim
    pts = [geom] if kind == 'circle' else geom
    g = wall.gap(pts).tolist()      # a few points: Python from here on is the quicker
    least = min(g)
    tied = [p for p, gp in zip(pts, g) if gp <= least + TIE]   # a face flat on it: its middle
    x, y = sum(p[0] for p in tied) / len(tied), sum(p[1] for p in tied) / len(tied)
    ox, oy = wall.normal
    return Gap(least - r, (x + r * ox, y + r * oy), (ox, oy))
