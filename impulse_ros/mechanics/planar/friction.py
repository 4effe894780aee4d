"""
Coulomb friction wrench of a planar rigid body on a table (paper §5.1, non-symmetric objects).

Frames and units: body frame of the object (REP-103: x forward, y left, yaw counter-clockwise),
origin at the centre of mass; SI units, radians.  A body twist (vx, vy, ω) moves the support
point r with u(r) = v + ω ẑ × r.  Coulomb friction on each support element opposes its own
slip direction, so for weighted support points (Σ w_i = 1, normal load w_i M g)::

    F = −μ M g Σ w_i û_i,        τ = −μ M g Σ w_i r_i × û_i                    (i)

and for a uniform pressure over a polygon of area A the sums become (1/A) ∫ dA.  Every
function here returns the wrench *per unit μ M g*: (fx, fy) dimensionless and τ in metres,
together with the dissipation rate per unit μ M g, ``power = Σ w_i |u_i|`` [m/s] (the frictional
power is −μ M g · power).  The wrench is homogeneous of degree 0 in the twist, the power of
degree 1.

Polygons are integrated in closed form.  With the instantaneous centre of rotation (ICR)
c = (−vy/ω, vx/ω), u(r) = ω ẑ × (r − c), so the wrench needs only

    S0(c) = ∫ |r − c| dA,        S1(c) = ∫ (r − c)/|r − c| dA = −∇S0,

because r × (ẑ × d) = (r·d) ẑ gives ∫ r × û dA = sign(ω) (S0 + c·S1) ẑ.  Both are sums over
the signed triangles (c, a, b) fanned from the ICR over the edges a → b; in polar coordinates
about c the edge is ρ = h / cos ψ, and the radial integrals are elementary (∫ sec³, ∫ sec,
∫ sec tan).  With s the position along the edge direction e_t measured from the foot of the
perpendicular, h = (a − c) × e_t the signed distance, n̂ = −ẑ × e_t and p = (point − c)::

    S0 = Σ [h |p| s + h³ asinh(s/|h|)]_a^b / 6,
    S1 = Σ [h² asinh(s/|h|) n̂ + h |p| e_t]_a^b / 2.

These are exact wherever the ICR lies, inside the polygon included (no kink is smeared).  When
the ICR is far from the polygon (nearly pure translation) S0 + c·S1 cancels like (|c|/R)², so
there the smooth integrand is integrated by Gauss–Legendre over fan triangles instead.
"""
from __future__ import annotations

import functools
import math

import numpy as np

__all__ = [
    'point_wrench', 'polygon_wrench', 'polygon_wrench_exact', 'polygon_wrench_quadrature',
    'polygon_area', 'polygon_centroid', 'polygon_polar_moment', 'polygon_is_simple',
    'triangle_rule', 'polygon_edges', 'polygon_wrench1', 'WrenchTable', 'icr_integrals',
    'far_field_residual', 'FAR_SERIES', 'hermite_cells', 'HERMITE', 'CELL_BLOCK',
]

#: ICR distance, in bounding radii, beyond which polygons use quadrature (cancellation ≤ 16²).
FAR_ICR = 4.0
#: Gauss–Legendre order per direction of the collapsed-square rule on each fan triangle.
FAR_ORDER = 14
#: Terms of the far-field series (:func:`far_field_residual`): beyond 20 R its remainder is
#: below 20⁻¹¹ ≈ 5e-15 of the wrench.
FAR_SERIES = 10


def _twist_array(twist):
    t = np.asarray(twist, dtype=float)
    if t.shape[-1] != 3:
        raise ValueError(f'twist must have a last axis of length 3 (vx, vy, omega); got {t.shape}')
    return t


def point_wrench(points, weights, twist):
    """
    Friction wrench per unit μMg of weighted support points, eq. (i) (vectorised).

    ``points``: (n, 2) body-frame positions [m]; ``weights``: (n,) load fractions summing to 1;
    ``twist``: (..., 3) body twists (vx [m/s], vy [m/s], ω [rad/s]).  Returns (..., 4):
    fx, fy (dimensionless), τ [m] and the dissipation ``power`` Σ w_i |u_i| [m/s].  A point
    with zero slip velocity contributes nothing (its static force is not determined here).
    """
    t = _twist_array(twist)
    r = np.asarray(points, dtype=float)
    w = np.asarray(weights, dtype=float)
    ux = t[..., None, 0] - t[..., None, 2] * r[:, 1]
    uy = t[..., None, 1] + t[..., None, 2] * r[:, 0]
    speed = np.hypot(ux, uy)
    inv = np.divide(1.0, speed, out=np.zeros_like(speed), where=speed > 0.0)
    ex, ey = ux * inv, uy * inv
    out = np.empty(t.shape[:-1] + (4,))
    out[..., 0] = -np.sum(w * ex, axis=-1)
    out[..., 1] = -np.sum(w * ey, axis=-1)
    out[..., 2] = -np.sum(w * (r[:, 0] * ey - r[:, 1] * ex), axis=-1)
    out[..., 3] = np.sum(w * speed, axis=-1)
    return out


# -- polygon geometry ------------------------------------------------------------------------
def polygon_area(vertices):
    """Signed area [m²] of a polygon (positive when counter-clockwise)."""
    p = np.asarray(vertices, dtype=float)
    x, y = p[:, 0], p[:, 1]
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def polygon_centroid(vertices):
    """Area centroid (x, y) [m] of a simple polygon."""
    p = np.asarray(vertices, dtype=float)
    x, y = p[:, 0], p[:, 1]
    x1, y1 = np.roll(x, -1), np.roll(y, -1)
    cross = x * y1 - x1 * y
    a6 = 3.0 * float(np.sum(cross))
    return float(np.sum((x + x1) * cross)) / a6, float(np.sum((y + y1) * cross)) / a6


def polygon_polar_moment(vertices):
    """Polar second moment of area ∫ |r|² dA [m⁴] about the origin (sign of the orientation)."""
    p = np.asarray(vertices, dtype=float)
    x, y = p[:, 0], p[:, 1]
    x1, y1 = np.roll(x, -1), np.roll(y, -1)
    cross = x * y1 - x1 * y
    return float(np.sum(cross * (x * x + x * x1 + x1 * x1 + y * y + y * y1 + y1 * y1))) / 12.0


def _crossings(p1, p2, q1, q2):
    """
    Whether segment p1p2 meets each of the segments q1q2 (closed; collinear touches count).

    All (k, 2) arrays (or p1, p2 one point each, (2,)): the orientation test, vectorised.
    """
    def orient(a, b, c):
        return (b[..., 0] - a[..., 0]) * (c[..., 1] - a[..., 1]) \
            - (b[..., 1] - a[..., 1]) * (c[..., 0] - a[..., 0])

    def on_segment(a, b, c):
        return ((np.minimum(a[..., 0], b[..., 0]) <= c[..., 0])
                & (c[..., 0] <= np.maximum(a[..., 0], b[..., 0]))
                & (np.minimum(a[..., 1], b[..., 1]) <= c[..., 1])
                & (c[..., 1] <= np.maximum(a[..., 1], b[..., 1])))
    d1, d2 = orient(q1, q2, p1), orient(q1, q2, p2)
    d3, d4 = orient(p1, p2, q1), orient(p1, p2, q2)
    proper = (d1 * d2 < 0) & (d3 * d4 < 0)
    touch = (((d1 == 0) & on_segment(q1, q2, p1)) | ((d2 == 0) & on_segment(q1, q2, p2))
             | ((d3 == 0) & on_segment(p1, p2, q1)) | ((d4 == 0) & on_segment(p1, p2, q2)))
    return proper | touch


def polygon_is_simple(vertices):
    """
    Whether the closed polygon has no self-intersection and no repeated vertex.

    Only edge pairs whose x-extents overlap are tested (a sweep over the edges sorted by
    their left end, in blocks of ~1e6 pairs), so a contour of thousands of vertices costs
    milliseconds where all n²/2 pairs would cost seconds.
    """
    p = np.asarray(vertices, dtype=float).reshape(-1, 2)
    n = len(p)
    q = np.roll(p, -1, axis=0)
    if np.any(np.all(p == q, axis=1)):
        return False            # a repeated neighbour (a zero-length edge)
    lo, hi = np.minimum(p, q), np.maximum(p, q)
    order = np.argsort(lo[:, 0], kind='stable')
    left = lo[order, 0]
    # Sorted edge a overlaps the sorted edges a + 1 … last[a] − 1 in x (and maybe in y).
    last = np.searchsorted(left, hi[order, 0], side='right')
    counts = np.maximum(last - np.arange(n) - 1, 0)
    start = 0
    while start < n:
        stop = start + 1 + int(np.searchsorted(np.cumsum(counts[start:]), 1_000_000))
        c = counts[start:stop]
        a = np.repeat(np.arange(start, min(stop, n)), c)
        b = a + 1 + np.arange(a.size) - np.repeat(np.cumsum(c) - c, c)
        i, j = order[a], order[b]
        near = np.all((lo[i] <= hi[j]) & (lo[j] <= hi[i]), axis=1)
        gap = np.abs(i - j)
        near &= (gap != 1) & (gap != n - 1)       # neighbours share a vertex
        i, j = i[near], j[near]
        if i.size and np.any(_crossings(p[i], q[i], p[j], q[j])):
            return False
        start = stop
    return True


# -- polygon friction: closed form over ICR-fanned triangles ---------------------------------
def icr_integrals(vertices, c):
    """S0(c) [m³] and S1(c) [m²] of the module docstring for ICRs c (..., 2), CCW vertices."""
    a = np.asarray(vertices, dtype=float)
    b = np.roll(a, -1, axis=0)
    edge = b - a
    length = np.hypot(edge[:, 0], edge[:, 1])
    et = edge / length[:, None]
    nt = np.stack([et[:, 1], -et[:, 0]], axis=1)          # −ẑ × e_t (right-hand normal)
    c = np.asarray(c, dtype=float)[..., None, :]           # (..., 1, 2)
    pa, pb = a - c, b - c                                  # (..., n, 2)
    h = pa[..., 0] * et[:, 1] - pa[..., 1] * et[:, 0]      # signed distance, (a − c) × e_t
    sa = np.sum(pa * et, axis=-1)
    sb = np.sum(pb * et, axis=-1)
    ra = np.hypot(pa[..., 0], pa[..., 1])
    rb = np.hypot(pb[..., 0], pb[..., 1])
    habs = np.abs(h)
    # h² asinh(s/|h|) → 0 as h → 0: the degenerate triangle has no area.
    safe = np.where(habs > 0.0, habs, 1.0)
    ash = np.where(habs > 0.0, np.arcsinh(sb / safe) - np.arcsinh(sa / safe), 0.0)
    s0 = np.sum(h * (rb * sb - ra * sa) + h ** 3 * ash, axis=-1) / 6.0
    s1 = 0.5 * (np.sum((h * h * ash)[..., None] * nt, axis=-2)
                + np.sum((h * (rb - ra))[..., None] * et, axis=-2))
    return s0, s1


def triangle_rule(vertices, order=FAR_ORDER):
    """
    Gauss points (m, 2) and signed weights (m,) [m²] over triangles fanned from the origin.

    Collapsed-square (Duffy) Gauss–Legendre rule: exact for polynomials of degree
    2·order − 2 on each triangle (0, a, b); the signed weights integrate over any polygon.
    """
    x, wx = np.polynomial.legendre.leggauss(order)
    x, wx = 0.5 * (x + 1.0), 0.5 * wx
    xi, eta = np.meshgrid(x, x, indexing='ij')
    wq = np.outer(wx, wx) * xi                              # Duffy Jacobian ξ
    xi, eta, wq = xi.ravel(), eta.ravel(), wq.ravel()
    a = np.asarray(vertices, dtype=float)
    b = np.roll(a, -1, axis=0)
    twice_area = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]      # signed
    s, t = xi * (1.0 - eta), xi * eta
    pts = s[None, :, None] * a[:, None, :] + t[None, :, None] * b[:, None, :]
    wts = twice_area[:, None] * wq[None, :]
    return pts.reshape(-1, 2), wts.ravel()


def polygon_wrench_quadrature(rule, area, twist):
    """
    Wrench per unit μMg of a uniform polygon by a quadrature ``rule`` (points, weights).

    Accurate when the slip field is smooth over the polygon (ICR well outside it): the
    quadrature points are weighted support points (:func:`point_wrench`), with signed
    weights per unit area.
    """
    pts, wts = rule
    return point_wrench(pts, np.asarray(wts, dtype=float) / area, twist)


def polygon_wrench_exact(vertices, area, twist):
    """
    Closed-form wrench per unit μMg of a uniform CCW polygon for twists with ω ≠ 0.

    Returns (..., 4) like :func:`point_wrench`.  Exact for any ICR; loses ~2 log10(|c|/R)
    digits to cancellation when the ICR c is far away (use :func:`polygon_wrench` there).
    """
    t = _twist_array(twist)
    om = t[..., 2]
    c = np.stack([-t[..., 1] / om, t[..., 0] / om], axis=-1)
    s0, s1 = icr_integrals(vertices, c)
    sg = np.sign(om)
    out = np.empty(t.shape[:-1] + (4,))
    # ∫ û dA = sign(ω) ẑ × S1 and ∫ r × û dA = sign(ω) (S0 + c·S1).
    out[..., 0] = sg * s1[..., 1] / area
    out[..., 1] = -sg * s1[..., 0] / area
    out[..., 2] = -sg * (s0 + np.sum(c * s1, axis=-1)) / area
    out[..., 3] = np.abs(om) * s0 / area
    return out


def polygon_wrench(vertices, twist, rule=None, radius=None):
    """
    Friction wrench per unit μMg of a uniform-pressure polygon (vectorised, any ICR).

    ``vertices``: (n, 2) body-frame polygon [m] (either orientation); ``twist``: (..., 3).
    Closed form when the ICR is within ``FAR_ICR`` bounding radii of the centroid-origin,
    Gauss–Legendre on fan triangles beyond (smooth field), and the exact pure-translation
    wrench (−v̂, 0) for ω = 0.  Returns (..., 4) as :func:`point_wrench`.
    """
    p = np.asarray(vertices, dtype=float)
    area = polygon_area(p)
    if area < 0.0:
        p, area = p[::-1], -area
    if radius is None:
        radius = float(np.max(np.hypot(p[:, 0], p[:, 1])))
    if rule is None:
        rule = triangle_rule(p)
    t = _twist_array(twist)
    flat = t.reshape(-1, 3)
    out = np.zeros((flat.shape[0], 4))
    vnorm = np.hypot(flat[:, 0], flat[:, 1])
    om = flat[:, 2]
    near = np.abs(om) * FAR_ICR * radius > vnorm
    far = ~near & (om != 0.0)
    trans = (om == 0.0) & (vnorm > 0.0)
    if np.any(near):
        out[near] = polygon_wrench_exact(p, area, flat[near])
    if np.any(far):
        out[far] = polygon_wrench_quadrature(rule, area, flat[far])
    if np.any(trans):
        out[trans, 0] = -flat[trans, 0] / vnorm[trans]
        out[trans, 1] = -flat[trans, 1] / vnorm[trans]
        out[trans, 3] = vnorm[trans]
    return out.reshape(t.shape[:-1] + (4,))


def polygon_edges(vertices):
    """
    Per-edge constants (ax, ay, tx, ty, a × t, a · t, length) of a CCW polygon, in order.

    a [m] is the edge's start, t its unit tangent; :func:`polygon_wrench1` shifts the two
    products by the ICR instead of recomputing them.
    """
    p = np.asarray(vertices, dtype=float)
    q = np.roll(p, -1, axis=0)
    e = q - p
    length = np.hypot(e[:, 0], e[:, 1])
    e /= length[:, None]
    cross = p[:, 0] * e[:, 1] - p[:, 1] * e[:, 0]
    dot = p[:, 0] * e[:, 0] + p[:, 1] * e[:, 1]
    return [tuple(row) for row in np.column_stack([p, e, cross, dot, length]).tolist()]


def polygon_wrench1(edges, area, vx, vy, omega):
    """
    Scalar closed-form wrench per unit μMg of a uniform polygon, ω ≠ 0 (pure Python, fast).

    Same formulas as :func:`polygon_wrench_exact`; ``edges`` from :func:`polygon_edges` (in
    order round the polygon).  Per edge the ICR c only shifts the constants:
    h = (a − c) × t, s_a = (a − c) · t, s_b = s_a + |b − a|, and r_a = √(s_a² + h²) is the
    previous edge's r_b.  The difference asinh(s_b/|h|) − asinh(s_a/|h|) is one logarithm of
    (s + r) ratios, in the form free of cancellation for the signs of s_a and s_b.
    Returns (fx, fy, τ [m], power [m/s]).
    """
    cx, cy = -vy / omega, vx / omega
    s0 = s1x = s1y = 0.0
    log, sqrt = math.log, math.sqrt
    ra = math.hypot(edges[0][0] - cx, edges[0][1] - cy)
    for _, _, tx, ty, cross, dot, ln in edges:
        h = cross - (cx * ty - cy * tx)
        sa = dot - (cx * tx + cy * ty)
        sb = sa + ln
        hh = h * h
        rb = sqrt(sb * sb + hh)
        if h == 0.0:
            ash = 0.0
        elif sa >= 0.0:
            ash = log((sb + rb) / (sa + ra))
        elif sb <= 0.0:
            ash = log((ra - sa) / (rb - sb))
        else:
            ash = log((sb + rb) * (ra - sa) / hh)
        g = hh * ash
        s0 += h * (rb * sb - ra * sa + g)
        k = h * (rb - ra)
        s1x += g * ty + k * tx
        s1y += k * ty - g * tx
        ra = rb
    s0 /= 6.0
    s1x *= 0.5
    s1y *= 0.5
    sg = 1.0 if omega > 0.0 else -1.0
    return (sg * s1y / area, -sg * s1x / area, -sg * (s0 + cx * s1x + cy * s1y) / area,
            abs(omega) * s0 / area)


def _legendre(n):
    """Coefficients c_k of P_n(z) = Σ_k c_k z^(n−2k), k = 0 … ⌊n/2⌋ (Legendre polynomial)."""
    f = math.factorial
    return [(-1) ** k * f(2 * n - 2 * k) / (2 ** n * f(k) * f(n - k) * f(n - 2 * k))
            for k in range(n // 2 + 1)]


def _moment_terms(moments, order):
    """
    Coefficients W (5, order + 1, J + 1, J + 1) of the series' area integrals in e, J = order + 2.

    With e = (cos γ, sin γ), q(r) = ẑ × r = (−y, x), a = e · q and b = |r|², term n of the
    series needs ∫ L_n, ∫ q_x L_n, ∫ q_y L_n, ∫ a L_n and ∫ b L_n over the polygon, where
    L_n = Σ_k c_k (−a)^(n−2k) b^k (:func:`_legendre`).  Each is a polynomial in e:
    Σ_{j,m} W[·, n, j, m] e_y^m (−e_x)^(j−m), from the area moments ``moments[p, q]`` = ∫ x^p y^q
    (shape (J + 1, J + 1)), by the linear map of :func:`_moment_map`.
    """
    size = order + 3
    rows, cols, coefs = _moment_map(order)
    w = np.bincount(rows, weights=coefs * moments.ravel()[cols],
                    minlength=5 * (order + 1) * size * size)
    return w.reshape(5, order + 1, size, size)


@functools.lru_cache(maxsize=None)
def _moment_map(order):
    """
    Return the linear map from area moments to :func:`_moment_terms`: (rows, columns, coefs).

    W.ravel()[rows] += coefficients · moments.ravel()[columns], summed; it depends on the order
    alone (a pure memo).  The terms: ∫ a^j b^k x^px y^py with
    a^j = Σ_m C(j, m) e_y^m (−e_x)^(j−m) x^m y^(j−m) and b^k = Σ_l C(k, l) x^2l y^(2k−2l).
    """
    size = order + 3
    rows, cols, coefs = [], [], []

    def add(t, n, c, j, k, px, py):
        for m in range(j + 1):
            for ell in range(k + 1):
                rows.append(((t * (order + 1) + n) * size + j) * size + m)
                cols.append((m + 2 * ell + px) * size + j - m + 2 * (k - ell) + py)
                coefs.append(c * math.comb(j, m) * math.comb(k, ell))
    for n in range(order + 1):
        for k, c in enumerate(_legendre(n)):
            j = n - 2 * k
            c *= (-1) ** j
            add(0, n, c, j, k, 0, 0)
            add(1, n, -c, j, k, 0, 1)       # q_x = −y
            add(2, n, c, j, k, 1, 0)        # q_y = x
            add(3, n, c, j + 1, k, 0, 0)    # a L_n
            add(4, n, c, j, k + 1, 0, 0)    # b L_n
    return np.array(rows), np.array(cols), np.array(coefs)


def far_field_residual(vertices, rho, beta, gamma, order=FAR_SERIES):
    """
    Far-field wrench of a uniform polygon less pure translation, by its series in R/|c|.

    At the directions d = (sin β cos γ, sin β sin γ, cos β) of the grid ``beta`` × ``gamma``
    (1-D [rad]; d = (vx, vy, ρω)/|·|, ``rho`` the radius of gyration [m]) returns (a1 + v̂x,
    a2 + v̂y, a3, ψ − |v|), shape (len(beta), len(gamma), 4), as :class:`WrenchTable`
    tabulates it; the ICR must lie outside the polygon's bounding circle (|c| > R, R the
    vertices' largest distance from the body origin), and the series converges like
    (R/|c|)^n.

    With v = |v| e, ε = ω/|v| and q = ẑ × r, the slip is |v| (e + ε q), and the Legendre
    generating function gives 1/|e + ε q| = (1 + 2ε a + ε² b)^(−1/2) = Σ_n ε^n L_n (a = e·q,
    b = |q|²), so that per unit μMg and area A
        a = −(1/A) ∫ (e + ε q) Σ ε^n L_n,      τ = −(1/A) ∫ (a + ε b) Σ ε^n L_n
    (r × e = a, r × q = b) and ψ = (|v|/A) ∫ (1 + 2ε a + ε² b) Σ ε^n L_n: polynomials in r,
    whose integrals are the polygon's area moments (exact: Gauss over its fan triangles).
    """
    return _series_jet(_series_terms(vertices, order), rho, beta, gamma)[0]


def _series_terms(vertices, order):
    """
    Return the series' integrals in e, the area and the order (:func:`_series_jet`'s input).

    The integrals of :func:`_moment_terms` kept at the (j, m), m ≤ j, that occur, as a matrix
    (5 (order + 1), pairs) with the pairs' index arrays j and m.
    """
    pts, wts = triangle_rule(vertices, order // 2 + 4)       # exact to degree order + 6
    powers = np.arange(order + 3)
    xp, yp = pts[:, :1] ** powers, pts[:, 1:] ** powers
    w = _moment_terms((wts[:, None] * xp).T @ yp, order)
    j, m = np.tril_indices(order + 3)
    return w[:, :, j, m].reshape(-1, len(j)), j, m, float(np.sum(wts)), order


def _jet_mul(f, g):
    """Product of two jets (value, ∂β, ∂γ, ∂β∂γ) (Leibniz)."""
    return (f[0] * g[0], f[1] * g[0] + f[0] * g[1], f[2] * g[0] + f[0] * g[2],
            f[3] * g[0] + f[1] * g[2] + f[2] * g[1] + f[0] * g[3])


def _series_jet(series, rho, beta, gamma):
    """
    :func:`far_field_residual` and its derivatives on the grid ``beta`` × ``gamma`` (1-D).

    Returns (4, len(beta), len(gamma), 4): the value, ∂/∂β, ∂/∂γ and ∂²/∂β∂γ of the
    residual, exact (the series differentiated term by term).  ``series`` from
    :func:`_series_terms`.
    """
    terms, j, m, area, order = series
    beta, gamma = np.asarray(beta, dtype=float), np.asarray(gamma, dtype=float)
    ex, ey = np.cos(gamma), np.sin(gamma)
    # The polynomials in e: basis e_y^m (−e_x)^k, k = j − m, and its γ-derivative
    # (d e_x/dγ = −e_y, d e_y/dγ = e_x): m e_x e_y^(m−1) (−e_x)^k + k e_y^(m+1) (−e_x)^(k−1).
    k = j - m
    powers = np.arange(order + 4)
    eyp, mxp = ey[:, None] ** powers, (-ex[:, None]) ** powers
    basis = eyp[:, m] * mxp[:, k]
    dbasis = (m * ex[:, None] * eyp[:, np.maximum(m - 1, 0)] * mxp[:, k]
              + k * eyp[:, m + 1] * mxp[:, np.maximum(k - 1, 0)])
    n = order + 1
    s, sg = (b @ terms.T for b in (basis, dbasis))             # (len(gamma), 5 n)
    sin_b, cos_b = np.sin(beta), np.cos(beta)
    eps = cos_b / (sin_b * rho)                                # ω/|v| = (ρω/|v|)/ρ
    ep = eps[:, None] ** np.arange(order + 3)                  # ε^n, (len(beta), n + 2)
    epb = np.zeros_like(ep)
    epb[:, 1:] = np.arange(1, order + 3) * ep[:, :-1] * (-1.0 / (rho * sin_b * sin_b))[:, None]

    def power_sum(first, q, skip=0):
        """Jet of Σ_i ε^(first + i) S_q,i over the terms i ≥ ``skip``."""
        cols = slice(q * n + skip, (q + 1) * n)
        e = slice(first + skip, first + n)
        return (ep[:, e] @ s[:, cols].T, epb[:, e] @ s[:, cols].T,
                ep[:, e] @ sg[:, cols].T, epb[:, e] @ sg[:, cols].T)
    lower = power_sum(0, 0, skip=1)                            # ∫ L_0 = A is pure translation
    qx, qy, ta, tb = power_sum(1, 1), power_sum(1, 2), power_sum(0, 3), power_sum(1, 4)
    qa, qb = power_sum(1, 3), power_sum(2, 4)
    zero = np.zeros_like(ex)[None, :]
    e_x = (ex[None, :], zero, -ey[None, :], zero)
    e_y = (ey[None, :], zero, ex[None, :], zero)
    zb = np.zeros_like(sin_b)[:, None]
    sine = (sin_b[:, None], cos_b[:, None], zb, zb)
    fx, fy = _jet_mul(e_x, lower), _jet_mul(e_y, lower)
    power = _jet_mul(sine, tuple(a + 2.0 * b + c for a, b, c in zip(lower, qa, qb)))
    out = np.empty((4, len(beta), len(gamma), 4))
    for i in range(4):
        out[i, ..., 0] = -(fx[i] + qx[i]) / area
        out[i, ..., 1] = -(fy[i] + qy[i]) / area
        out[i, ..., 2] = -(ta[i] + tb[i]) / (area * rho)
        out[i, ..., 3] = power[i] / area
    return out


#: Cells (in β, in γ) of :class:`WrenchTable` built together.
CELL_BLOCK = (2, 8)
#: Cubic Hermite basis: p(s) = [1 s s² s³] HERMITE [p(0) p(1) p'(0) p'(1)]ᵀ.
HERMITE = np.array([[1.0, 0, 0, 0], [0, 0, 1.0, 0], [-3.0, 3, -2, -1], [2.0, -2, 1, 1]])


def hermite_cells(jet, h_beta, h_gamma):
    """
    Bicubic Hermite coefficients of the cells between the nodes of a grid.

    ``jet`` (4, nβ, nγ, k): value, ∂β, ∂γ and ∂²/∂β∂γ of k functions at the nodes, spaced
    ``h_beta`` × ``h_gamma``.  Returns C (nβ − 1, nγ − 1, k, 4, 4), the function in cell
    (i, j) being [1 s s² s³] C [1 t t² t³]ᵀ at (β_i + s h_β, γ_j + t h_γ), s, t ∈ [0, 1].
    """
    f, fb, fg, fbg = jet
    big = np.empty(f[:-1, :-1].shape + (4, 4))
    # Rows: value, then ∂β, at the cell's two β ends; columns likewise in γ.
    for k, (arr, scale) in enumerate(((f, 1.0), (fg, h_gamma), (fb, h_beta),
                                      (fbg, h_beta * h_gamma))):
        r0, c0 = 2 * (k // 2), 2 * (k % 2)
        big[..., r0, c0] = arr[:-1, :-1] * scale
        big[..., r0, c0 + 1] = arr[:-1, 1:] * scale
        big[..., r0 + 1, c0] = arr[1:, :-1] * scale
        big[..., r0 + 1, c0 + 1] = arr[1:, 1:] * scale
    return HERMITE @ big @ HERMITE.T


class WrenchTable:
    """
    Far-field limit surface of a uniform polygon: the wrench for ICRs far outside it.

    Directions d = (vx, vy, ρ ω)/|·| (ρ the radius of gyration [m]) are parametrised as
    d = (sin β cos γ, sin β sin γ, cos β), ω < 0 by the antipodal symmetry a(−d) = −a(d).
    The closed form (:func:`polygon_wrench1`) is exact and as cheap as a table lookup for the
    few edges of a practical polygon, and it carries every kink of the limit surface (ICR on
    the boundary); only near pure translation does it cancel, like (|c|/R)².  So only the band
    of directions whose ICR lies beyond ``icr`` bounding radii R is tabulated: there the
    wrench is analytic.  Tabulated is the residual from pure translation, a − (−v̂, 0) and
    ψ − |v|, which is O(ρ ω/|v|) small, on a uniform (β, γ) grid (β a few cells past the band
    and past the equator, γ periodic) with bicubic Hermite interpolation (O(h⁴) error) of the
    far-field series and its derivatives at the nodes (:func:`far_field_residual`, exact to
    rounding there).  A cell is built when a direction first falls in it (with its block; a
    slide visits at most a few dozen of the 7680), so a new object costs only the series'
    terms.  ``max_error`` is the largest difference to the series at the cell centres
    (computed when first read, by building every cell).
    """

    def __init__(self, vertices, rho, icr=25.0, n_beta=24, n_gamma=256):
        p = np.asarray(vertices, dtype=float)
        area = polygon_area(p)
        if area < 0.0:
            p, area = p[::-1], -area
        self.vertices, self.area, self.rho = p, area, float(rho)
        self.radius = float(np.max(np.hypot(p[:, 0], p[:, 1])))
        self.edges = polygon_edges(p)
        self._series = _series_terms(p, FAR_SERIES)
        #: |c| > icr R ⇔ ρ sin β > icr R cos β: the table's band.
        self.icr = float(icr)
        self.beta0 = math.atan2(self.icr * self.radius, self.rho)
        self.h_beta = (0.5 * math.pi - self.beta0) / n_beta
        self.h_gamma = 2.0 * math.pi / n_gamma
        self.n_beta, self.n_gamma, self.pad = n_beta, n_gamma, 3
        self._cells = {}

    def _coefficients(self, i0, i1, j0, j1):
        """Return the coefficients of cells i0 … i1 − 1 (β, from pad below) by j0 … j1 − 1 (γ)."""
        beta = self.beta0 + (np.arange(i0, i1 + 1) - self.pad) * self.h_beta
        gamma = np.arange(j0, j1 + 1) * self.h_gamma
        return hermite_cells(_series_jet(self._series, self.rho, beta, gamma), self.h_beta,
                             self.h_gamma)

    def _cell(self, i, j):
        """
        Return the coefficient lists of cell (i, j), built on first use with its block.

        A block (:data:`CELL_BLOCK`) costs about what one cell does (the series' setup), and a
        slide that enters a cell goes on to its neighbours.
        """
        key = i * self.n_gamma + j
        c = self._cells.get(key)
        if c is None:
            nb, ng = CELL_BLOCK
            i0, j0 = i - i % nb, j - j % ng
            i1 = min(i0 + nb, self.n_beta + 2 * self.pad)
            j1 = min(j0 + ng, self.n_gamma)
            block = self._coefficients(i0, i1, j0, j1).tolist()
            for a, row in enumerate(block):
                for b, cell in enumerate(row):
                    self._cells[(i0 + a) * self.n_gamma + j0 + b] = cell
            c = self._cells[key]
        return c

    @functools.cached_property
    def coef(self):
        """Every cell's coefficients (n_beta + 2 pad, n_gamma, 4, 4, 4), built at once."""
        return self._coefficients(0, self.n_beta + 2 * self.pad, 0, self.n_gamma)

    @functools.cached_property
    def max_error(self):
        """Largest difference of the table to the far-field series at the cell centres."""
        bc = self.beta0 + (np.arange(self.n_beta) + 0.5) * self.h_beta
        gc = (np.arange(self.n_gamma) + 0.5) * self.h_gamma
        bb, gg = np.meshgrid(bc, gc, indexing='ij')
        d = np.stack([np.sin(bb) * np.cos(gg), np.sin(bb) * np.sin(gg), np.cos(bb)], axis=-1)
        ref = _series_jet(self._series, self.rho, bc, gc)[0]
        return float(np.max(np.abs(self.evaluate(d) - ref - _translation(d))))

    def covers(self, d1, d2, d3):
        """Whether the direction's ICR is beyond ``icr`` R (the table's band)."""
        return self.rho * math.hypot(d1, d2) > self.icr * self.radius * abs(d3)

    def evaluate(self, d):
        """(a1, a2, a3, ψ) (..., 4) from the table at unit directions d (..., 3) in the band."""
        d = np.asarray(d, dtype=float)
        flip = d[..., 2] < 0.0
        dd = np.where(flip[..., None], -d, d)
        beta = np.arctan2(np.hypot(dd[..., 0], dd[..., 1]), dd[..., 2])
        gamma = np.mod(np.arctan2(dd[..., 1], dd[..., 0]), 2.0 * math.pi)
        u, w = (beta - self.beta0) / self.h_beta + self.pad, gamma / self.h_gamma
        i = np.clip(np.floor(u).astype(int), 0, self.coef.shape[0] - 1)
        j = np.floor(w).astype(int) % self.n_gamma
        s, t = u - i, w - np.floor(w)
        c = self.coef[i, j]                            # (..., 4, 4, 4)
        sp = np.stack([np.ones_like(s), s, s * s, s ** 3], axis=-1)
        tp = np.stack([np.ones_like(t), t, t * t, t ** 3], axis=-1)
        out = np.einsum('...i,...kij,...j->...k', sp, c, tp)
        out[..., :3] *= np.where(flip, -1.0, 1.0)[..., None]
        return out + _translation(d)

    def evaluate1(self, d1, d2, d3):
        """(a1, a2, a3, ψ) at one unit direction (pure Python): table in the band, else exact."""
        rxy = math.hypot(d1, d2)
        if not self.rho * rxy > self.icr * self.radius * abs(d3):
            f = polygon_wrench1(self.edges, self.area, d1, d2, d3 / self.rho)
            return f[0], f[1], f[2] / self.rho, f[3]
        sign = 1.0
        if d3 < 0.0:
            d1, d2, d3, sign = -d1, -d2, -d3, -1.0
        u = (math.atan2(rxy, d3) - self.beta0) / self.h_beta + self.pad
        w = math.atan2(d2, d1) / self.h_gamma
        i, jf = int(u), math.floor(w)
        j = jf % self.n_gamma
        c = self._cell(i, j)
        s, t = u - i, w - jf
        out = []
        for r0, r1, r2, r3 in c:
            a0 = ((r0[3] * t + r0[2]) * t + r0[1]) * t + r0[0]
            a1 = ((r1[3] * t + r1[2]) * t + r1[1]) * t + r1[0]
            a2 = ((r2[3] * t + r2[2]) * t + r2[1]) * t + r2[0]
            a3 = ((r3[3] * t + r3[2]) * t + r3[1]) * t + r3[0]
            out.append(((a3 * s + a2) * s + a1) * s + a0)
        # Residual back to the full wrench: + (−v̂, 0) and + |v| (direction units).
        return (sign * out[0] - d1 * sign / rxy, sign * out[1] - d2 * sign / rxy,
                sign * out[2], out[3] + rxy)


def _translation(d):
    """Pure-translation part (−v̂, 0, |v|) of (a, ψ) at directions d (..., 3)."""
    rxy = np.hypot(d[..., 0], d[..., 1])
    safe = np.where(rxy > 0.0, rxy, 1.0)
    return np.stack([-d[..., 0] / safe, -d[..., 1] / safe, np.zeros_like(rxy), rxy], axis=-1)


def _points_in_polygon(vertices, x, y):
    """Even–odd rule point-in-polygon test, vectorised over points (x, y)."""
    inside = np.zeros(np.shape(x), dtype=bool)
    p = np.asarray(vertices, dtype=float)
    q = np.roll(p, -1, axis=0)
    for (ax, ay), (bx, by) in zip(p, q):
        cond = (ay > y) != (by > y)
        with np.errstate(divide='ignore', invalid='ignore'):
            xint = ax + (y - ay) * (bx - ax) / (by - ay)
        inside ^= cond & (x < xint)
    return inside
