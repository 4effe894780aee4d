"""
Coulomb friction of rotationally symmetric support distributions (paper §3.2–3.3).

Conventions
-----------
A body translating at speed ``v`` and spinning at ``ω`` is described by the
*velocity angle* ``β = atan2(R ω, v)`` in ``[0, π/2]`` (``R`` the object's
radius), so that ``ε = R ω / v = tan β`` is the paper's ratio ``ω/v`` made
dimensionless.  Using β instead of ε keeps both limits (pure slide β = 0, pure
spin β = π/2) finite and exact.

For a support whose normal load is ``M g`` in total the net friction force and
torque (eqs. 4–5) are::

    F = μ M g φ(β),        T = μ M g R τ(β),

with the dimensionless *force factor* φ (1 at β = 0, decreasing) and *torque
factor* τ (0 at β = 0, increasing to the mean support radius ρ̄ = ∫|r|dm / (M R)).

A thin ring of radius r averages the unit slip directions around its
circumference; with ``e = ω r / v`` and Landen's transformation the classical
forms ``[(1∓e) K(m) + (1±e) E(m)] / π`` with ``m = 4e/(1+e)²`` become::

    f(e) = 2 E(e²) / π,            t(e) = 2 e G(e²) / π          (e ≤ 1)
    f(e) = t(1/e),                 t(e) = f(1/e)                 (e > 1)

where ``G(n) = K(n) − (K(n) − E(n))/n``.  These are free of cancellation at
both ends and never evaluate K at a parameter that rounds to 1: the
complementary parameter ``1 − e²`` is formed as ``(a − b)(a + b)/a²`` from
the two velocity components.

A uniform disc has closed forms too.  With W(c) the mean distance of the disc's points from
the instantaneous centre of rotation at distance c R from its centre, φ = W'(c) and
τ = W − c W' (the slip directions are ∇ of the distance), and ΔW is the disc's potential of
1/r, which is classical; so with m = c² (ICR inside, c ≤ 1) or n = 1/c² (outside)::

    φ = 4 [(1+m) E(m) − (1−m) K(m)] / (3π c),   τ = 4 [(4−2m) E(m) − (1−m) K(m)] / (9π)
    φ = 4 [(1+n) E(n) − (1−n) K(n)] / (3π n),   τ = 4 c³ [(4n−2) E(n) + (1−n)(2−3n) K(n)] / (9π)

(:func:`disc_factors`; at c = 1 both give φ = 8/(3π), τ = 8/(9π)).  The brackets cancel to
O(m), O(m⁰) and O(n²) at the ends, so there their power series are summed instead.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.polynomial import chebyshev as npcheb
from numpy.polynomial import polynomial as npoly
from scipy import special

from .. import validate as check

__all__ = [
    'NARROWEST_ANNULUS',
    'NARROWEST_SEGMENT',
    'disc_factors',
    'ring_factors',
    'SupportDistribution',
    'Ring',
    'Annulus',
    'Disc',
    'RadialProfile',
    'make_support',
]

_TWO_OVER_PI = 2.0 / np.pi
#: Narrowest annulus [units of R]: its factors are the disc's less the hole's, which lose
#: ~1e-16/width to cancellation (5e-11 here); a thinner rim is a :class:`Ring`.
NARROWEST_ANNULUS = 1e-6
#: Narrowest segment between a profile's samples [units of R]: its exact sums lose
#: ~(1e-8/width)² to cancellation (~1e-10 here; a 1e-8-wide band of load was 360 % off).
NARROWEST_SEGMENT = 1e-3
# Gauss–Legendre nodes on [0, 1] used on each side of the singular radius.
_GL_N = 48
_gl_x, _gl_w = np.polynomial.legendre.leggauss(_GL_N)
_GL_U = 0.5 * (_gl_x + 1.0)
_GL_W = 0.5 * _gl_w


def _g_of_parameter(n, p):
    """G(n) = K(n) − (K(n) − E(n))/n for parameter n, given p = 1 − n exactly."""
    n = np.asarray(n, dtype=float)
    p = np.asarray(p, dtype=float)
    small = n <= 0.5
    out = np.empty(np.broadcast(n, p).shape)
    ns, ps = n[small], p[small]
    # D(n) = (K − E)/n = R_D(0, 1 − n, 1) / 3 is smooth at n = 0.
    out[small] = special.ellipk(ns) - special.elliprd(0.0, ps, 1.0) / 3.0
    nl, pl = n[~small], p[~small]
    with np.errstate(invalid='ignore'):
        pk = np.where(pl > 0.0, pl * special.ellipkm1(pl), 0.0)
    out[~small] = (special.ellipe(nl) - pk) / nl
    return out


def _speed_ratio(a, b):
    """
    Return (b ≤ a, r, 1 − r²) for speeds a, b ≥ 0, r the smaller over the larger (0 at rest).

    Both speeds are first scaled by the same power of two (exactly), so that neither the
    complement (big − small)(big + small)/big², free of cancellation, nor r overflows or
    underflows whatever their size.
    """
    a = check.real_array('a', a, low=0.0)
    b = check.real_array('b', b, low=0.0)
    try:
        a, b = np.broadcast_arrays(a, b)
    except ValueError as exc:
        raise ValueError(f'a and b must broadcast together: {exc}') from None
    slow = b <= a
    big = np.where(slow, a, b)
    small = np.where(slow, b, a)
    _, exponent = np.frexp(big)
    big, small = np.ldexp(big, -exponent), np.ldexp(small, -exponent)
    with np.errstate(invalid='ignore', divide='ignore'):
        r = np.where(big > 0.0, small / big, 0.0)
        p = np.where(big > 0.0, (big - small) * (big + small) / (big * big), 1.0)
    return slow, r, p


def ring_factors(a, b):
    """
    Force and torque factors of a thin ring.

    Parameters
    ----------
    a, b : array_like
        Non-negative translational speed ``v`` and rim speed ``ω r`` of the
        ring (any common unit; only their ratio matters).

    Returns
    -------
    f, t : ndarray
        ``F = μ N f`` along ``-v`` and ``T = μ N r t`` against ``ω`` for a
        ring carrying normal load ``N``.  ``f(0) = 1``, ``t(0) = 0``,
        ``f = t = 2/π`` at ``a = b`` and ``f → 0``, ``t → 1`` as ``a/b → 0``.

    """
    slow, r, p = _speed_ratio(a, b)  # slow: e = b/a ≤ 1
    n = r * r
    e_part = _TWO_OVER_PI * special.ellipe(n)
    g_part = _TWO_OVER_PI * r * _g_of_parameter(n, p)
    f = np.where(slow, e_part, g_part)
    t = np.where(slow, g_part, e_part)
    return f, t


def _disc_series(n):
    """
    Power-series coefficients (per π/2) of the disc's three brackets (module docstring).

    With K = (π/2) Σ k_j m^j and E = (π/2) Σ e_j m^j: P(m) = (1+m)E − (1−m)K from m¹ on,
    Q(m) = (4−2m)E − (1−m)K from m⁰ and S(n) = (4n−2)E + (1−n)(2−3n)K from n² on, so that
    each array is the series of P/m, Q and S/n².
    """
    e, _ = _series_coefficients(n + 2)
    k = e * (1.0 - 2.0 * np.arange(n + 3))      # e_j = k_j / (1 − 2j)

    def shift(x, j):
        return np.concatenate([np.zeros(j), x[:x.size - j]])
    p = e + shift(e, 1) - k + shift(k, 1)
    q = 4.0 * e - 2.0 * shift(e, 1) - k + shift(k, 1)
    s = 4.0 * shift(e, 1) - 2.0 * e + 2.0 * k - 5.0 * shift(k, 1) + 3.0 * shift(k, 2)
    return p[1:n + 1], q[:n], s[2:n + 2]


_DISC_SMALL = 0.25   # parameter below which the disc's brackets are summed as series


def disc_factors(a, b):
    """
    Force and torque factors of a uniform disc, in closed form (module docstring).

    Parameters
    ----------
    a, b : array_like
        Non-negative translational speed ``v`` and rim speed ``ω R`` (any common unit; only
        their ratio matters: the ICR lies ``a/b`` radii from the centre).

    Returns
    -------
    f, t : ndarray
        ``F = μ N f`` along ``-v`` and ``T = μ N R t`` against ``ω`` for a disc of radius R
        carrying normal load ``N`` uniformly.  ``f = 1, t = 0`` at ``b = 0`` (at rest too, as
        :func:`ring_factors`); ``f = 0``, ``t = 2/3`` at ``a = 0 < b``.

    """
    outside, r, p = _speed_ratio(a, b)  # ICR outside the disc (or on its rim): c = a/b ≥ 1
    inside = ~outside
    m = r * r
    p_m, q, s_n = np.empty(m.shape), np.empty(m.shape), np.empty(m.shape)
    low = m <= _DISC_SMALL
    ml = m[low]
    for out, series in zip((p_m, q, s_n), _DISC_SERIES):
        out[low] = npoly.polyval(ml, series)
    mh, ph = m[~low], p[~low]
    ell_e = special.ellipe(mh)
    with np.errstate(invalid='ignore'):     # (1 − m) K from 1 − m itself; 0 on the rim
        pk = np.where(ph > 0.0, ph * special.ellipkm1(ph), 0.0)
    p_m[~low] = _TWO_OVER_PI * ((1.0 + mh) * ell_e - pk) / mh
    q[~low] = _TWO_OVER_PI * ((4.0 - 2.0 * mh) * ell_e - pk)
    s_n[~low] = _TWO_OVER_PI * ((4.0 * mh - 2.0) * ell_e + (2.0 - 3.0 * mh) * pk) / (mh * mh)
    f = np.where(inside, r * p_m, p_m) * (2.0 / 3.0)
    t = np.where(inside, q, r * s_n) * (2.0 / 9.0)
    return f, t


# -- exact radial integrals of piecewise-polynomial loads -------------------------------------
#
# For a support whose load density is polynomial on ring intervals, φ and τ are sums of
#   F_j(ρ) = ∫_0^ρ r^j f(r tan β) dr (j = 1, 2) and T_j(ρ) = ∫_0^ρ r^j t(r tan β) dr (j = 2, 3)
# at the interval ends.  With the local ratio e = r tan β these are, below the singular radius
# r_c = cot β (e ≤ 1), ρ^(j+1) D(ρ tan β) with D(y) = y^(−j−1) ∫_0^y u^j g(u) du, and above it
# (e > 1, where f(e) = t(1/e) and t(e) = f(1/e)) z^(j+1) ∫ v^(−j−2) g̃(v) dv in v = z/r, z = cot β.
# The eight universal functions of one variable on [0, 1] are tabulated once: power series on
# [0, 1/2] (f = Σ a_n u^2n, t = Σ d_n u^(2n−1)), Chebyshev panels graded geometrically towards
# the logarithmic singularity at 1.  The divergent terms of the v-integrals (v^k, k ≤ 0, and
# log v) are integrated in closed form.

_SERIES_TERMS = 28  # |term| < 4^-n / n² < 1e-18 beyond, for arguments ≤ 1/2
_PANEL_DEGREE = 22  # Chebyshev degree per panel: error ~ (3 + √8)^-22 ≈ 1e-17
_PANELS = 34  # geometric panels in x = 1 − u down to 2^-34


def _series_coefficients(n):
    """Coefficients of f(u) = Σ a_k u^(2k) (k ≥ 0) and t(u) = Σ d_k u^(2k−1) (k ≥ 1)."""
    c = np.empty(n + 1)
    c[0] = 1.0
    for k in range(1, n + 1):
        c[k] = c[k - 1] * (2 * k - 1) / (2 * k)
    c2 = c * c
    a = c2 / (1.0 - 2.0 * np.arange(n + 1))
    d = np.zeros(n + 1)
    d[1:] = a[1:] - c2[1:] + c2[:-1]
    return a, d


_DISC_SERIES = _disc_series(_SERIES_TERMS)


def _ring_pair(u, x):
    """f(u), t(u) for 0 ≤ u ≤ 1 given x = 1 − u exactly (Carlson forms, no cancellation)."""
    p = x * (2.0 - x)  # 1 − u²
    rf = special.elliprf(0.0, p, 1.0)
    rd = special.elliprd(0.0, p, 1.0)
    return _TWO_OVER_PI * (rf - u * u * rd / 3.0), _TWO_OVER_PI * u * (rf - rd / 3.0)


class _RingMoments:
    """
    The eight universal radial integrals of the ring factors (built once, ~10 ms).

    Index ``i`` of the four integrands: (ring factor g, power j) = (f, 1), (f, 2), (t, 2),
    (t, 3); the first two make the force of a load linear in r times r, the last two the torque.
    """

    POWERS = (1, 2, 2, 3)

    def __init__(self):
        a, d = _series_coefficients(_SERIES_TERMS + 3)
        f_series = [(a[k], 2 * k) for k in range(_SERIES_TERMS + 3)]
        t_series = [(d[k], 2 * k - 1) for k in range(1, _SERIES_TERMS + 3)]
        self.direct_series, self.mirror_series, self.singular = [], [], []
        for i, j in enumerate(self.POWERS):
            g, g_mirror = (f_series, t_series) if i < 2 else (t_series, f_series)
            # D(y) = Σ c y^e / (e + j + 1): e is even (f) or odd (t): y^e0 · poly(y²).
            self.direct_series.append(
                (g[0][1], np.array([c / (e + j + 1) for c, e in g[:_SERIES_TERMS]]))
            )
            sing, reg = [], []
            for c, e in g_mirror:
                k = e - j - 1  # power of the antiderivative of v^(−j−2) g̃(v)
                (sing if k <= 0 else reg).append((c, k))
            self.singular.append(sing)
            self.mirror_series.append(
                (reg[0][1], np.array([c / k for c, k in reg[:_SERIES_TERMS]]))
            )
        self._build_panels()

    # -- series on [0, 1/2] ---------------------------------------------------------
    @staticmethod
    def _horner(series, y):
        e0, coefs = series
        y2 = y * y
        acc = np.full(y.shape, coefs[-1])
        for c in coefs[-2::-1]:
            acc = acc * y2 + c
        return acc * y**e0 if e0 else acc

    def _integrands(self, u, x):
        """Direct u^j g(u) and regular mirrored v^(−j−2) g̃(v) minus its singular terms."""
        f, t = _ring_pair(u, x)
        out = []
        for i, j in enumerate(self.POWERS):
            g, g_mirror = (f, t) if i < 2 else (t, f)
            out.append(u**j * g)
        for i, j in enumerate(self.POWERS):
            g_mirror = t if i < 2 else f
            val = u ** (-j - 2) * g_mirror
            for c, k in self.singular[i]:
                val = val - c * u ** (k - 1)
            out.append(val)
        return np.stack(out, axis=-1)

    def _build_panels(self):
        n = _PANEL_DEGREE
        theta = np.pi * (np.arange(n + 1) + 0.5) / (n + 1)
        nodes = np.cos(theta)  # Chebyshev points of the first kind on [−1, 1]
        basis = np.cos(np.outer(np.arange(n + 1), theta))  # T_k(node_i)
        edges = np.concatenate([[0.0], 0.5 ** np.arange(_PANELS, 0, -1)])  # in x = 1 − u
        half = np.full(1, 0.5)
        # Values at u = 1/2 from the series: C(1/2) = (1/2)^(j+1) D(1/2), and Rg(1/2).
        start = [0.5 ** (j + 1) * self._horner(self.direct_series[i], half)[0]
                 for i, j in enumerate(self.POWERS)]
        start += [self._horner(self.mirror_series[i], half)[0] for i in range(4)]
        value = np.array(start)
        coefs = np.empty((_PANELS, n + 2, 8))
        for p in range(_PANELS - 1, -1, -1):  # from x = 1/2 down to x = 0 (u up to 1)
            lo, hi = edges[p], edges[p + 1]
            hw = 0.5 * (hi - lo)
            x = lo + hw * (nodes + 1.0)
            vals = self._integrands(1.0 - x, x)  # (n+1, 8)
            cheb = (2.0 / (n + 1)) * basis @ vals
            cheb[0] *= 0.5
            # Cumulative in u: ∫_{1/2}^{u} = ∫_x^{1/2} dx' = value(hi) + hw ∫_s^1.
            anti = -hw * npcheb.chebint(cheb, lbnd=1.0, axis=0)
            anti[0] += value
            coefs[p] = anti
            value = npcheb.chebval(-1.0, anti)
        self.edges = edges
        self.coefs = coefs
        self.at_one = value  # C(1) and Rg(1)

    def _panels(self, u, which):
        """Clenshaw on the panels for 1/2 < u ≤ 1: columns ``which`` (0:4 or 4:8)."""
        x = 1.0 - u
        idx = np.clip(np.searchsorted(self.edges, x, side='right') - 1, 0, _PANELS - 1)
        lo, hi = self.edges[idx], self.edges[idx + 1]
        s = (2.0 * (x - lo) / (hi - lo) - 1.0)[:, None]
        c = self.coefs[:, :, which]
        b1 = np.zeros((u.size, 4))
        b2 = np.zeros((u.size, 4))
        for k in range(c.shape[1] - 1, 0, -1):
            b1, b2 = 2.0 * s * b1 - b2 + c[idx, k], b1
        return s * b1 - b2 + c[idx, 0]

    def direct(self, y):
        """D_i(y) = y^(−j−1) ∫_0^y u^j g(u) du for 0 ≤ y ≤ 1, shape (n, 4)."""
        return self._series_or_panels(y, self.direct_series, slice(0, 4),
                                      np.array(self.POWERS) + 1.0)

    def mirror(self, v):
        """Regular part Rg_i(v) of the antiderivative of v^(−j−2) g̃(v), 0 ≤ v ≤ 1."""
        return self._series_or_panels(v, self.mirror_series, slice(4, 8), None)

    def _series_or_panels(self, x, series, columns, powers):
        """Series below x = 1/2, the panels' columns above (divided by x^powers if given)."""
        out = np.empty((x.size, 4))
        low = x <= 0.5
        xl = x[low]
        for i in range(4):
            out[low, i] = self._horner(series[i], xl)
        xh = x[~low]
        if xh.size:
            out[~low] = self._panels(xh, columns)
            if powers is not None:
                out[~low] /= xh[:, None] ** powers
        return out


_MOMENTS = None


def _moments():
    """Return the shared :class:`_RingMoments` (built on first use)."""
    global _MOMENTS
    if _MOMENTS is None:
        _MOMENTS = _RingMoments()
    return _MOMENTS


@dataclass(frozen=True)
class SupportDistribution:
    """
    A rotationally symmetric distribution of the normal load.

    Subclasses describe the weight density ``w(ρ)`` over the radius
    ``ρ = r / R`` in ``[0, 1]``; the load fractions sum to one.  All methods
    are dimensionless and vectorised over β.
    """

    def force_torque(self, beta):
        """Force factor φ(β) and torque factor τ(β) (see module docstring)."""
        raise NotImplementedError

    @property
    def breakpoints(self):
        """Velocity angles where φ, τ are not smooth (a support edge meets e = 1)."""
        raise NotImplementedError

    def moment(self, k):
        """Load-weighted mean of ρ**k."""
        raise NotImplementedError

    @property
    def key(self):
        """Hashable identity, used to share precomputed tables."""
        raise NotImplementedError


@dataclass(frozen=True)
class Ring(SupportDistribution):
    """All load on the circle ρ = radius (1 = the rim), like a hockey puck's edge."""

    radius: float = 1.0

    def __post_init__(self):
        object.__setattr__(
            self, 'radius', check.real('ring radius', self.radius, 'R', 0.0, 1.0, low_open=True)
        )

    def force_torque(self, beta):
        beta = _check_beta(beta)
        f, t = ring_factors(np.cos(beta), self.radius * np.sin(beta))
        return f, self.radius * t

    @property
    def breakpoints(self):
        return (float(np.arctan2(1.0, self.radius)),)

    def moment(self, k):
        return self.radius ** check.count('k', k, low=0, high=8)

    @property
    def key(self):
        return ('ring', self.radius)


@dataclass(frozen=True)
class _Segments(SupportDistribution):
    """
    Piecewise-linear pressure p(ρ) on ring intervals; load density w = p(ρ) ρ.

    On each interval w = α ρ + γ ρ² is a polynomial, so φ and τ are exact sums
    of the universal integrals of :class:`_RingMoments` at the interval ends
    (no quadrature in ρ).  Smoothness in β: the ring factors carry a
    (1 − e) log|1 − e| term at e = 1, so φ and τ are analytic except where the
    singular radius r_c = cot β crosses a point where w is not smooth.  Where
    w jumps (an edge with p ≠ 0) they are C¹ with a (Δβ)² log|Δβ| term
    (:attr:`breakpoints`); where only its slope jumps (an interior sample, or
    an edge with p = 0) they are C² with a (Δβ)³ log|Δβ| term (:attr:`kinks`),
    which a cubic table resolves to 1e-11 with a mildly graded grid.  A sample
    where the slope does not change is no singular point at all.
    """

    nodes: tuple = ()
    pressures: tuple = ()
    _norm: float = field(init=False, repr=False, compare=False, default=1.0)

    def __post_init__(self):
        object.__setattr__(self, '_norm', self._raw_moment(0))

    def _raw_moment(self, k):
        # ∫ p(ρ) ρ^(k+1) dρ exactly for linear p on each segment.
        r = np.asarray(self.nodes, dtype=float)
        p = np.asarray(self.pressures, dtype=float)
        r0, r1, p0, p1 = r[:-1], r[1:], p[:-1], p[1:]
        slope = (p1 - p0) / (r1 - r0)
        c0 = p0 - slope * r0
        j = k + 1
        terms = c0 * _int_pow(r0, r1, j) + slope * _int_pow(r0, r1, j + 1)
        return float(np.sum(terms))

    def moment(self, k):
        return self._raw_moment(check.count('k', k, low=0, high=8)) / self._norm

    def _singular_radii(self):
        """Radii where w jumps (edges with p > 0) and where only its slope jumps."""
        r = np.asarray(self.nodes, dtype=float)
        p = np.asarray(self.pressures, dtype=float)
        slope = np.diff(p) / np.diff(r)
        scale = max(float(np.max(np.abs(slope))), float(np.max(p)))
        jumps, kinks = [], []
        for i, ri in enumerate(r):
            if ri <= 0.0:
                continue  # r_c = 0 is pure spin, a fixed point of every table
            if i in (0, len(r) - 1):
                (jumps if p[i] > 0.0 else kinks).append(float(ri))
            elif abs(slope[i] - slope[i - 1]) > 1e-13 * scale:
                kinks.append(float(ri))
        return jumps, kinks

    @property
    def breakpoints(self):
        return tuple(float(np.arctan2(1.0, r)) for r in self._singular_radii()[0])

    @property
    def kinks(self):
        """Velocity angles where φ, τ are C² but not C³ (slope of the load jumps)."""
        return tuple(float(np.arctan2(1.0, r)) for r in self._singular_radii()[1])

    @property
    def key(self):
        return ('segments', self.nodes, self.pressures)

    def force_torque(self, beta):
        beta = _check_beta(beta)
        shape = np.shape(beta)
        beta = np.atleast_1d(beta).ravel()
        c, s = np.cos(beta)[:, None], np.sin(beta)[:, None]
        r = np.asarray(self.nodes, dtype=float)[None, :]
        p = np.asarray(self.pressures, dtype=float)
        gamma = np.diff(p) / np.diff(r[0])
        alpha = p[:-1] - gamma * r[0, :-1]
        mom = _moments()
        powers = np.array(_RingMoments.POWERS, dtype=float)
        rs = r * s
        below = rs <= c  # local ratio e = r tan β ≤ 1
        shape2 = np.broadcast(rs, c).shape
        anti = np.empty(shape2 + (4,))  # F_1, F_2, T_2, T_3 at every node
        rb = np.broadcast_to(r, shape2)
        cb = np.broadcast_to(c, shape2)
        sb = np.broadcast_to(s, shape2)
        y = np.where(cb[below] > 0.0, rs[below] / np.where(cb[below] > 0.0, cb[below], 1.0), 0.0)
        anti[below] = rb[below][:, None] ** (powers + 1.0) * mom.direct(y)
        above = ~below
        if np.any(above):
            ra, ca, sa = rb[above], cb[above], sb[above]
            z = ca / sa  # cot β < r ≤ 1 here, so s > 0
            v = z / ra
            reg = mom.mirror(v)
            at_one = mom.at_one[:4] + mom.at_one[4:]  # D(1) + Rg(1)
            with np.errstate(divide='ignore', invalid='ignore'):
                logv = np.where(z > 0.0, np.log(np.where(z > 0.0, v, 1.0)), 0.0)
            for i, j in enumerate(_RingMoments.POWERS):
                zj = z ** (j + 1)
                val = zj * (at_one[i] + sum(cc / k for cc, k in mom.singular[i] if k < 0))
                val = val - zj * reg[:, i]
                for cc, k in mom.singular[i]:
                    if k < 0:
                        val = val - (cc / k) * z ** (j + 1 + k) * ra ** (-k)
                    else:
                        val = val - cc * zj * logv
                anti[above, i] = val
        delta = np.diff(anti, axis=1)  # (β, interval, 4)
        phi = delta[..., 0] @ alpha + delta[..., 1] @ gamma
        tau = delta[..., 2] @ alpha + delta[..., 3] @ gamma
        return (phi / self._norm).reshape(shape), (tau / self._norm).reshape(shape)


def _check_beta(beta):
    """Velocity angles β [rad] in [0, π/2] as a float array."""
    return check.real_array('beta', beta, low=0.0, high=0.5 * np.pi, unit='rad')


def _int_pow(a, b, j):
    """∫_a^b ρ^(j) dρ for integer j ≥ 0."""
    return (b ** (j + 1) - a ** (j + 1)) / (j + 1)


class Annulus(_Segments):
    """
    Uniform pressure between ρ = inner and ρ = 1 (a disc when inner = 0).

    Its factors are the whole disc's less the hole's (a disc of radius ρ_i carrying ρ_i² of
    the load, its torque arm ρ_i), both in closed form (:func:`disc_factors`).
    """

    def __init__(self, inner=0.0):
        inner = check.real('inner', inner, 'R', 0.0, 1.0 - NARROWEST_ANNULUS)
        super().__init__(nodes=(inner, 1.0), pressures=(1.0, 1.0))

    @property
    def inner(self):
        return self.nodes[0]

    def force_torque(self, beta):
        beta = _check_beta(beta)
        c, s = np.cos(beta), np.sin(beta)
        phi, tau = disc_factors(c, s)
        ri = self.inner
        if ri > 0.0:
            phi_i, tau_i = disc_factors(c, ri * s)
            phi = (phi - ri * ri * phi_i) / (1.0 - ri * ri)
            tau = (tau - ri ** 3 * tau_i) / (1.0 - ri * ri)
        return phi, tau


class Disc(Annulus):
    """Uniform pressure over the whole base (an annulus with no hole)."""

    def __init__(self):
        super().__init__(0.0)


class RadialProfile(_Segments):
    """
    Tabulated pressure p(r) (any unit), linear between samples.

    ``radii`` are in units of the object radius R (0 ≤ r ≤ 1, increasing);
    ``pressures`` are non-negative and not all zero.  The load density is
    p(r)·2πr, so a finite pressure at the centre carries no load there.
    """

    def __init__(self, radii, pressures):
        r = _profile_array('radii', radii)
        p = _profile_array('pressures', pressures)
        if r.ndim != 1 or r.shape != p.shape or r.size < 2:
            raise ValueError(
                'support profile: radii and pressures must be 1-D of equal length ≥ 2'
            )
        if not (np.all(np.isfinite(r)) and np.all(np.isfinite(p))):
            raise ValueError('support profile: radii and pressures must be finite')
        if r[0] < 0.0 or r[-1] > 1.0 or np.any(np.diff(r) <= 0.0):
            raise ValueError(
                'support profile: radii must increase strictly within [0, 1] (units of radius)'
            )
        gap = np.diff(r)
        if np.any(gap < NARROWEST_SEGMENT):
            i = int(np.argmin(gap))
            raise ValueError(
                f'support profile: radii must be at least {NARROWEST_SEGMENT:g} of the radius '
                f'apart (a narrower segment is beyond the exact sums); got {gap[i]:.3g} after '
                f'{r[i]:.6g}'
            )
        if np.any(p < 0.0) or not np.any(p > 0.0):
            raise ValueError('support profile: pressures must be ≥ 0 and not all zero')
        super().__init__(nodes=tuple(r.tolist()), pressures=tuple(p.tolist()))


def _profile_array(name, value):
    """Return a profile column as floats (non-finite entries: the caller's message)."""
    if isinstance(value, (str, bytes)) or value is None:
        raise TypeError(f'support profile: {name} must be an array of numbers; got {value!r}')
    arr = np.asarray(value)
    if arr.dtype.kind not in 'iuf':
        raise TypeError(f'support profile: {name} must be an array of numbers; got {value!r}')
    return arr.astype(float)


def make_support(kind, inner_ratio=0.0, profile=None):
    """Support distribution from the public names 'ring', 'disc', 'annulus', 'profile'."""
    if isinstance(kind, SupportDistribution):
        return kind
    if not isinstance(kind, str):
        raise TypeError(f'support must be a name or a SupportDistribution; got {kind!r}')
    if kind == 'ring':
        return Ring(1.0)
    if kind == 'disc':
        return Disc()
    if kind == 'annulus':
        if not (0.0 <= inner_ratio < 1.0):
            raise ValueError(
                f'support_inner_radius must be in [0, radius); got ratio {inner_ratio!r}'
            )
        return Annulus(inner_ratio)
    if kind == 'profile':
        if profile is None:
            raise ValueError("support='profile' needs support_profile=(radii, pressures)")
        return RadialProfile(*profile)
    raise ValueError(f"support must be 'ring', 'disc', 'annulus' or 'profile'; got {kind!r}")
