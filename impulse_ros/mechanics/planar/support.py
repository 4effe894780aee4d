"""
Support kinds of a planar object: where it touches the table and where it can be struck.

Frames and units: body frame of the object (REP-103, origin at the centre of mass C), SI
units, radians.  A support owns its geometry: the outline, the nearest boundary point and its
inward normal, the crossings of a line with the boundary, the friction wrench (per unit μMg,
:mod:`.friction`), the radius and mean support radius, the strike features (end discs, edges)
and, through :meth:`Support.dynamics`, what the slide integrator (:mod:`.slide`) needs: the
scalar acceleration a(d), the support points that can stick and the kinks of the wrench.

* :class:`PointSupport`: weighted support points (the barbell's two masses), struck on end
  discs of radius ``end_radius`` around them.  Points can stick (pivot phases).
* :class:`PolygonSupport`: uniform pressure over a simple polygon, struck on its edges.  Its
  wrench is only C¹ where the ICR crosses an edge (the kinks the integrator steps to).

To add a kind, subclass :class:`Support` and :class:`Dynamics`; nothing else branches on it.
"""
from __future__ import annotations

import abc
import math

import numpy as np

from .friction import (
    icr_integrals, point_wrench, polygon_area, polygon_centroid, polygon_edges,
    polygon_is_simple, polygon_wrench, WrenchTable)
from .. import validate as check
from ..body import Circle, Polygon

__all__ = ['Support', 'PointSupport', 'PolygonSupport', 'Dynamics', 'PointDynamics',
           'PolygonDynamics', 'DiscFeature', 'EdgeFeature', 'EDGE_END', 'SMALLEST_POLYGON']

_TWO_PI = 2.0 * math.pi
EDGE_END = 0.04             #: edge strikes stay this fraction of the edge length off vertices
#: [m] least reach of a polygon's vertices from its centre (``object.radius``'s floor): a
#: strike spins a smaller body so fast that its slide is millions of integrator steps.
SMALLEST_POLYGON = 1e-3


# -- strike features ---------------------------------------------------------------------------
class DiscFeature:
    """An end disc (centre [m], radius [m]) struck at angle u1 [rad] round its centre."""

    def __init__(self, centre, radius):
        self.centre, self.radius = np.array(centre, dtype=float), float(radius)

    def contact(self, u1):
        """Contact c [m] and inward unit normal n at parameter ``u1``."""
        ca, sa = math.cos(u1), math.sin(u1)
        r = self.radius
        return (self.centre[0] + r * ca, self.centre[1] + r * sa), (-ca, -sa)

    def table_grid(self, n_beta):
        """(u1, u2) of the strike table: ``n_beta`` pushes through the centre (u2 = 0)."""
        return [(_TWO_PI * (j + 0.5) / n_beta, 0.0) for j in range(n_beta)]


class EdgeFeature:
    """A polygon edge a → b with its inward normal, struck at t = ½ + ½ (1 − 2ε) sin u1."""

    def __init__(self, a, b, normal):
        self.a, self.b, self.normal = np.array(a), np.array(b), np.array(normal)

    def contact(self, u1):
        """Contact c [m] and inward unit normal n at parameter ``u1``."""
        t = 0.5 + 0.5 * (1.0 - 2.0 * EDGE_END) * math.sin(u1)
        a, b, n = self.a, self.b, self.normal
        return (a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])), (n[0], n[1])

    def table_grid(self, n_beta):
        """(u1, u2) of the strike table: 3 positions × 3 impulse angles (``n_beta`` unused)."""
        return [(math.asin((2.0 * t - 1.0) / (1.0 - 2.0 * EDGE_END)), math.asin(g))
                for t in (0.2, 0.5, 0.8) for g in (-0.6, 0.0, 0.6)]


# -- slide dynamics ----------------------------------------------------------------------------
class Dynamics(abc.ABC):
    """
    What the slide integrator asks of a support at radius of gyration ρ [m].

    ``stick``: [(x/ρ, y/ρ, w)] of the support points that can stick (empty for a continuum);
    ``kinks``: per polygon edge (n1, n2, n3, ax, ay, tx, ty, length), the linear form
    n · d that vanishes where the ICR of direction d lies on the edge's line, and the edge;
    ``points``, ``weights``: the stick points unscaled (None for a continuum).
    """

    stick = ()
    kinks = ()
    points = None
    weights = None
    table = None

    @abc.abstractmethod
    def accel_fn(self):
        """Return ``accel(d1, d2, d3) -> (a1, a2, a3, ψ)`` (module :mod:`.slide` docstring)."""


class PointDynamics(Dynamics):
    """Dynamics of weighted support points (closed form, the points can stick)."""

    def __init__(self, points, weights, rho):
        self.points, self.weights = points, weights
        self.stick = [(float(x) / rho, float(y) / rho, float(w))
                      for (x, y), w in zip(points, weights)]

    def accel_fn(self):
        """Return the scalar (a1, a2, a3, ψ) of a unit direction d, summed over the points."""
        pts = self.stick
        sqrt = math.sqrt

        def accel(d1, d2, d3):
            a1 = a2 = a3 = psi = 0.0
            for xr, yr, w in pts:
                qx, qy = d1 - d3 * yr, d2 + d3 * xr
                n = sqrt(qx * qx + qy * qy)
                if n > 0.0:
                    ex, ey = qx / n, qy / n
                    a1 -= w * ex
                    a2 -= w * ey
                    a3 -= w * (xr * ey - yr * ex)
                    psi += w * n
            return a1, a2, a3, psi
        return accel


class PolygonDynamics(Dynamics):
    """Dynamics of a uniform polygon: closed form near, far-field table beyond 25 R."""

    def __init__(self, vertices, rho):
        self.vertices, self.rho = vertices, rho
        self._table = None
        # The ICR c = ρ (−d2, d1)/d3 lies on edge k's line where n_k · d = 0 (linear in the
        # direction d): per edge n_k, its start a, unit tangent t and length.
        self.kinks = [(-rho * tx, -rho * ty, -cross, ax, ay, tx, ty, ln)
                      for ax, ay, tx, ty, cross, _, ln in polygon_edges(vertices)]

    @property
    def table(self):
        """Far-field :class:`WrenchTable` (built on first use, then shared by every copy)."""
        if self._table is None:
            self._table = WrenchTable(self.vertices, self.rho)
        return self._table

    def accel_fn(self):
        """Return the table's scalar evaluation (exact near the polygon)."""
        return self.table.evaluate1


# -- supports ----------------------------------------------------------------------------------
class Support(abc.ABC):
    """
    Geometry and friction of one support kind (body frame, SI).

    Attributes: ``kind`` (a descriptive name), ``radius`` [m] (largest distance of the boundary
    from C), ``mean_support_radius`` [m] (load-weighted mean |r| of the support), and
    ``points``, ``weights``, ``end_radius``, ``vertices``, ``area`` where they apply (else None).
    """

    kind = 'support'
    points = weights = end_radius = vertices = area = None
    radius: float
    mean_support_radius: float

    @abc.abstractmethod
    def outline(self, n=32):
        """Return a closed list of boundary points [m] for drawing (first repeated last)."""

    @abc.abstractmethod
    def contact_shapes(self):
        """Return the contact geometry: :class:`~..body.Circle` / :class:`~..body.Polygon`."""

    @abc.abstractmethod
    def nearest(self, bx, by):
        """Return (distance [m], nearest boundary point, inward normal (unnormalised)) or None."""

    @abc.abstractmethod
    def check_contact(self, c, n, tol):
        """Raise ValueError unless c lies on the boundary (± tol [m]) with inward normal n."""

    @abc.abstractmethod
    def line_crossings(self, p0, u):
        """Return the crossings [(c, inward unit normal)] of the line p0 + s·u with the edge."""

    @abc.abstractmethod
    def blocks(self, c, d, tiny):
        """Whether the ray c + s d (s > ``tiny`` [m]) meets the object away from c."""

    @abc.abstractmethod
    def features(self):
        """Return the strike features: :class:`DiscFeature` or :class:`EdgeFeature` objects."""

    @abc.abstractmethod
    def wrench(self, twist):
        """Return the friction wrench per unit μMg (..., 4) of body twists (..., 3)."""

    @abc.abstractmethod
    def dynamics(self, rho) -> Dynamics:
        """Return the :class:`Dynamics` of the support at radius of gyration ``rho`` [m]."""


class PointSupport(Support):
    """
    Weighted support points (n, 2) [m] with load fractions (summing to 1), end discs round them.

    ``kind`` names it for display ('barbell' for :meth:`PlanarObject.barbell`).  The outline is
    drawn for two points on the x axis (the barbell).
    """

    def __init__(self, points, weights, end_radius, kind='points'):
        self.kind = kind
        self.points = np.asarray(points, dtype=float)
        self.weights = np.asarray(weights, dtype=float)
        self.end_radius = end_radius
        r = np.hypot(self.points[:, 0], self.points[:, 1])
        self.radius = float(np.max(r) + end_radius)
        self.mean_support_radius = float(np.sum(self.weights * r))

    def contact_shapes(self):
        """Return the end discs: a :class:`~..body.Circle` of ``end_radius`` round each point."""
        return tuple(Circle(float(x), float(y), self.end_radius) for x, y in self.points)

    def outline(self, n=32):
        """+x end circle, the rod, −x end circle and back: one polyline of n points per circle."""
        (x1, _), (x2, _) = self.points.tolist()
        r = self.end_radius
        out = []
        for k in range(n + 1):      # +x circle from its inner point, all the way round
            a = math.pi + _TWO_PI * k / n
            out.append((x2 + r * math.cos(a), r * math.sin(a)))
        for k in range(n + 1):      # −x circle from its inner point
            a = _TWO_PI * k / n
            out.append((x1 + r * math.cos(a), r * math.sin(a)))
        out.append(out[0])
        return out

    def nearest(self, bx, by):
        """Nearest end-disc point; the normal points to the disc's centre."""
        r = self.end_radius
        best, normal, near = math.inf, None, None
        for qx, qy in self.points.tolist():
            ux, uy = qx - bx, qy - by
            dist = math.hypot(ux, uy)
            gap = abs(dist - r)
            if gap < best and dist > 0.0:
                best, normal = gap, (ux, uy)
                near = (qx - r * ux / dist, qy - r * uy / dist)
        return None if normal is None else (best, near, normal)

    def check_contact(self, c, n, tol):
        """Raise ValueError unless c is on an end disc with n towards its centre."""
        r = self.end_radius
        for p in self.points:
            d = p - c
            dist = math.hypot(*d)
            if abs(dist - r) <= tol:
                if float(np.dot(d / dist, n)) < 1.0 - 1e-6:
                    raise ValueError('normal is not the inward normal of the end disc at the '
                                     'contact')
                return
        raise ValueError(f'contact is not on an end disc of the barbell (radius {r} m ± '
                         f'{tol:.3g} m)')

    def line_crossings(self, p0, u):
        """Both crossings of the line with every end circle."""
        rad = self.end_radius
        uu = float(u @ u)
        out = []
        for ctr in self.points:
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

    def blocks(self, c, d, tiny):
        """Whether the ray enters another end disc (the inner faces are shadowed)."""
        rad = self.end_radius
        for ctr in self.points:
            w = c - ctr
            cc = float(w @ w) - rad * rad
            if cc <= tiny * rad:
                continue                    # the contact's own disc: the ray leaves it
            b = float(w @ d)
            if b < 0.0 and b * b > cc:
                return True
        return False

    def features(self):
        """Return one :class:`DiscFeature` per support point."""
        return [DiscFeature(p.copy(), self.end_radius) for p in self.points]

    def wrench(self, twist):
        """Return eq. (i) of :mod:`.friction` over the points."""
        return point_wrench(self.points, self.weights, twist)

    def dynamics(self, rho):
        """Return the :class:`PointDynamics` at ``rho``."""
        return PointDynamics(self.points, self.weights, rho)


def _parse_vertices(vertices):
    """Return the (n, 2) array of ``vertices`` (each an (x, y) pair of reals, n ≥ 3)."""
    try:
        raw = list(vertices)
    except TypeError:
        raise TypeError(f'vertices must be a sequence of (x, y) points; got {vertices!r}')
    if len(raw) < 3:
        raise ValueError(f'vertices must hold at least 3 points; got {len(raw)}')
    pts = []
    for k, v in enumerate(raw):
        try:
            x, y = v
        except (TypeError, ValueError):
            raise ValueError(f'vertices[{k}] must be an (x, y) pair; got {v!r}')
        pts.append((check.real(f'vertices[{k}].x', x), check.real(f'vertices[{k}].y', y)))
    return pts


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


class PolygonSupport(Support):
    """Uniform pressure over a simple CCW polygon (n, 2) [m] with its centroid at the origin."""

    kind = 'polygon'

    def __init__(self, vertices):
        self.vertices = np.asarray(vertices, dtype=float)
        self.area = polygon_area(self.vertices)
        self.radius = float(np.max(np.hypot(self.vertices[:, 0], self.vertices[:, 1])))
        self.mean_support_radius = float(icr_integrals(self.vertices, (0.0, 0.0))[0]
                                         / self.area)

    @classmethod
    def from_vertices(cls, vertices):
        """
        Validate body-frame vertices [m] (either orientation) and build the support.

        Rejects fewer than 3 vertices, self-intersection, zero area, a centroid off the
        origin (the centre of mass) and a polygon within :data:`SMALLEST_POLYGON` of it.
        """
        pts = _parse_vertices(vertices)
        p = np.array(pts)
        size = float(np.max(np.hypot(p[:, 0], p[:, 1])))
        area = polygon_area(p)
        if not polygon_is_simple(pts):
            raise ValueError('vertices must form a simple polygon (it self-intersects or '
                             'repeats a vertex)')
        if size == 0.0 or abs(area) <= 1e-12 * size * size:
            raise ValueError('vertices must enclose a non-zero area')
        if size < SMALLEST_POLYGON:
            raise ValueError(f'vertices must reach at least {SMALLEST_POLYGON:g} m from the '
                             f'centre of mass; the farthest is {size:.6g} m')
        if area < 0.0:
            p = p[::-1].copy()
        cx, cy = polygon_centroid(p)
        if math.hypot(cx, cy) > 1e-9 * size:
            raise ValueError(f'vertices must have their area centroid at the origin (the centre '
                             f'of mass); the centroid is at ({cx:.6g}, {cy:.6g}) m')
        return cls(p)

    def contact_shapes(self):
        """Return the polygon itself (counter-clockwise): one :class:`~..body.Polygon`."""
        return (Polygon(np.asarray(self.vertices, dtype=float)),)

    def outline(self, n=32):
        """Return the vertices, first repeated (``n`` unused: the outline is exact)."""
        v = self.vertices.tolist()
        return [tuple(p) for p in v] + [tuple(v[0])]

    def nearest(self, bx, by):
        """Nearest edge point; at a vertex the normal bisects its two edges' inward normals."""
        v = self.vertices
        best, normal, corner, near = math.inf, None, None, None
        n_v = len(v)
        for k in range(n_v):
            ax, ay = v[k]
            ex, ey = v[(k + 1) % n_v][0] - ax, v[(k + 1) % n_v][1] - ay
            ln2 = ex * ex + ey * ey
            t = min(max(((bx - ax) * ex + (by - ay) * ey) / ln2, 0.0), 1.0)
            dist = math.hypot(ax + t * ex - bx, ay + t * ey - by)
            ln = math.sqrt(ln2)
            nk = (-ey / ln, ex / ln)                     # CCW: the left normal is inward
            if dist < best - 1e-15 * self.radius:
                best, normal, near = dist, nk, (ax + t * ex, ay + t * ey)
                end = 1e-9 * self.radius / math.sqrt(ln2)   # a vertex within 1e-9 R
                corner = None if end < t < 1.0 - end else (k if t <= end else (k + 1) % n_v)
        if corner is not None:
            nsum = [0.0, 0.0]
            for k in ((corner - 1) % n_v, corner):
                ex, ey = v[(k + 1) % n_v][0] - v[k][0], v[(k + 1) % n_v][1] - v[k][1]
                ln = math.hypot(ex, ey)
                nsum[0] -= ey / ln
                nsum[1] += ex / ln
            if math.hypot(*nsum) > 1e-12:
                normal = tuple(nsum)
        return None if normal is None else (best, near, normal)

    def check_contact(self, c, n, tol):
        """Raise ValueError unless c is on an edge with its inward normal (at a vertex: any)."""
        v = self.vertices
        best, normal_ok = math.inf, False
        for a, b in zip(v, np.roll(v, -1, axis=0)):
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

    def line_crossings(self, p0, u):
        """Crossings of the line with the edges (ends included)."""
        return [(p0 + s * u, np.array([-e[1], e[0]]) / math.hypot(*e))
                for s, e in _edge_crossings(self.vertices, p0, u)]

    def blocks(self, c, d, tiny):
        """Whether the ray crosses another edge (the far side of a notch)."""
        return any(s > tiny for s, _ in _edge_crossings(self.vertices, c, d))

    def features(self):
        """Return one :class:`EdgeFeature` per edge."""
        v = self.vertices
        out = []
        for a, b in zip(v, np.roll(v, -1, axis=0)):
            e = b - a
            out.append(EdgeFeature(a.copy(), b.copy(), np.array([-e[1], e[0]]) / math.hypot(*e)))
        return out

    def wrench(self, twist):
        """Return the exact polygon wrench per unit μMg (:func:`.friction.polygon_wrench`)."""
        return polygon_wrench(self.vertices, twist)

    def dynamics(self, rho):
        """Return the :class:`PolygonDynamics` at ``rho``."""
        return PolygonDynamics(self.vertices, rho)
