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
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy import special

__all__ = [
    'ring_factors',
    'SupportDistribution',
    'Ring',
    'Annulus',
    'Disc',
    'RadialProfile',
    'make_support',
]

_TWO_OVER_PI = 2.0 / np.pi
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
    a, b = np.broadcast_arrays(np.asarray(a, dtype=float), np.asarray(b, dtype=float))
    slow = b <= a  # e = b/a ≤ 1
    big = np.where(slow, a, b)
    small = np.where(slow, b, a)
    with np.errstate(invalid='ignore', divide='ignore'):
        r = np.where(big > 0.0, small / big, 0.0)
        p = np.where(big > 0.0, (big - small) * (big + small) / (big * big), 1.0)
    n = r * r
    e_part = _TWO_OVER_PI * special.ellipe(n)
    g_part = _TWO_OVER_PI * r * _g_of_parameter(n, p)
    f = np.where(slow, e_part, g_part)
    t = np.where(slow, g_part, e_part)
    return f, t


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

    def force_torque(self, beta):
        beta = np.asarray(beta, dtype=float)
        f, t = ring_factors(np.cos(beta), self.radius * np.sin(beta))
        return f, self.radius * t

    @property
    def breakpoints(self):
        return (float(np.arctan2(1.0, self.radius)),)

    def moment(self, k):
        return self.radius**k

    @property
    def key(self):
        return ('ring', self.radius)


@dataclass(frozen=True)
class _Segments(SupportDistribution):
    """Piecewise-linear pressure p(ρ) on segments; load density w = p(ρ) ρ."""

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
        return self._raw_moment(k) / self._norm

    @property
    def breakpoints(self):
        return tuple(float(np.arctan2(1.0, r)) for r in self.nodes if r > 0.0)

    @property
    def key(self):
        return ('segments', self.nodes, self.pressures)

    def force_torque(self, beta):
        shape = np.shape(beta)
        beta = np.atleast_1d(np.asarray(beta, dtype=float)).ravel()
        c, s = np.cos(beta)[:, None, None], np.sin(beta)[:, None, None]
        r = np.asarray(self.nodes, dtype=float)
        p = np.asarray(self.pressures, dtype=float)
        r0, r1 = r[:-1][None, :, None], r[1:][None, :, None]
        p0, p1 = p[:-1][None, :, None], p[1:][None, :, None]
        # Singular radius where the local ratio e = ρ tan β equals one; grade
        # the nodes quadratically towards it (or towards the nearer edge).
        with np.errstate(divide='ignore'):
            rc = np.where(s > 0.0, c / np.where(s > 0.0, s, 1.0), np.inf)
        split = np.clip(rc, r0, r1)
        u = _GL_U[None, None, :]
        wq = _GL_W[None, None, :]
        phi = np.zeros(beta.shape)
        tau = np.zeros(beta.shape)
        for lo, hi in ((r0, split), (split, r1)):
            length = hi - lo
            toward_hi = hi is split
            rho = hi - length * u * u if toward_hi else lo + length * u * u
            jac = 2.0 * length * u * wq
            pres = p0 + (p1 - p0) * (rho - r0) / (r1 - r0)
            f, t = ring_factors(np.broadcast_to(c, rho.shape), rho * s)
            load = pres * rho * jac
            phi += np.sum(load * f, axis=(1, 2))
            tau += np.sum(load * rho * t, axis=(1, 2))
        return (phi / self._norm).reshape(shape), (tau / self._norm).reshape(shape)


def _int_pow(a, b, j):
    """∫_a^b ρ^(j) dρ for integer j ≥ 0."""
    return (b ** (j + 1) - a ** (j + 1)) / (j + 1)


class Annulus(_Segments):
    """Uniform pressure between ρ = inner and ρ = 1 (a disc when inner = 0)."""

    def __init__(self, inner=0.0):
        super().__init__(nodes=(float(inner), 1.0), pressures=(1.0, 1.0))

    @property
    def inner(self):
        return self.nodes[0]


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
        r = np.asarray(radii, dtype=float)
        p = np.asarray(pressures, dtype=float)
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
        if np.any(p < 0.0) or not np.any(p > 0.0):
            raise ValueError('support profile: pressures must be ≥ 0 and not all zero')
        super().__init__(nodes=tuple(r.tolist()), pressures=tuple(p.tolist()))


def make_support(kind, inner_ratio=0.0, profile=None):
    """Support distribution from the public names 'ring', 'disc', 'annulus', 'profile'."""
    if isinstance(kind, SupportDistribution):
        return kind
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
