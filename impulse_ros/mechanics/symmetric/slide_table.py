"""
Dimensionless slide tables of rotationally symmetric objects (paper §3).

Scaling (why one table per shape suffices)
------------------------------------------
With ``u = v`` and ``w = R ω`` and the dimensionless time ``t' = μ g t`` the
equations of motion (6)–(9) read::

    du/dt' = −φ(β),        dw/dt' = −κ τ(β),        κ = M R² / I,

where ``β = atan2(w, u)``.  Writing ``u + i w = λ e^{iβ}`` and ``σ = −ln λ``::

    dβ/dσ = −B(β)/A(β),    A = φ cos β + κ τ sin β,   B = κ τ cos β − φ sin β.

The rest distance and rotation are homogeneous of degree two in (v0, R ω0)::

    x_f = λ0² X(β0) / (μ g),     θ_f = λ0² Θ(β0) / (μ g R),     t_f = λ0 T(β0) / (μ g)

and, shifting the autonomous flow along itself, X, Θ and T satisfy the *linear*
first-order equations ``B X' + 2 A X = cos β``, ``B Θ' + 2 A Θ = sin β`` and
``B T' + A T = 1``.  Their singular points are the zeros of B: the fixed
points of the flow of β.  β = 0 (spin has died, pure slide) and β = π/2 (pure
spin) always are; a stable interior zero β* means spin and slide die with the
fixed ratio tan β* (the uniform disc: v/Rω → 0.653).  Where B > 0 throughout
(a hockey puck: solid-cylinder inertia on a ring) every motion ends as pure
slide, the spin dying first in ratio; where B < 0 throughout it ends as pure
spin.  On a thin ring of radius r_s, B ≈ (κ ρ_s − 1/(2 ρ_s)) (π/2 − β) next to pure
spin (ρ_s = r_s/R), so pure spin attracts exactly when I ≥ 2 M r_s² (a flywheel on
its rim: I ≥ 2 M R²; at I = 1.5 M R² the motion ends at v/Rω = 0.776 instead).
Integrating each equation away from the attractor is stable; Radau IIA
collocation (L-stable, for the stiffness next to the fixed points) on a grid
graded towards fixed points and support breakpoints makes the tables exact to
~1e-10, and the spline through them is checked by halving.
"""

from __future__ import annotations

import bisect
import functools
import math

import numpy as np
from scipy import interpolate, optimize

from .support import SupportDistribution
from .. import validate as check

__all__ = ['SlideTable', 'HALF_PI', 'EXACT_GRID', 'GUESS_GRID', 'check_grid']

HALF_PI = 0.5 * math.pi
FLOW_RATIO = 1.003  #: growth of the flow grid's steps away from a special point
FLOW_LOG = math.log(FLOW_RATIO)
#: (largest step [rad], growth of the steps away from a singular point) of a table's grid:
#: exact to ~1e-10 (every slide of a symmetric object) ...
EXACT_GRID = (2.5e-3, 1.03)
#: ... or to ~1e-7 on ~10x fewer nodes, for a table that only seeds an iteration (the
#: equivalent disc of a non-symmetric object, whose own slides are another model anyway).
GUESS_GRID = (2e-2, 1.3)


def check_grid(grid):
    """
    Return a table grid (largest step [rad] in [1e-4, 0.1], growth in [1.01, 2]) as floats.

    The finest (1e-4, 1.01): ~5e4 nodes, 3.5 s and 0.25 GB for a 40-sample profile, exact to
    ~1e-14; (1e-5, 1.001) took 42 s and 1.7 GB, and rounding made it no better than the default.
    """
    try:
        if not isinstance(grid, (tuple, list, np.ndarray)):
            raise TypeError     # a string, or a set (whose order is arbitrary)
        max_step, growth = grid
    except (TypeError, ValueError):
        raise TypeError(f'grid must be (largest step [rad], growth); got {grid!r}') from None
    return (check.real('grid largest step', max_step, 'rad', 1e-4, 0.1),
            check.real('grid growth', growth, '', 1.01, 2.0))


# Four-point Gauss–Lobatto on [0, 1] (exact to degree 5): the ends are the grid's own nodes.
_LOBATTO_X = np.array([0.5 - 0.5 / math.sqrt(5.0), 0.5 + 0.5 / math.sqrt(5.0)])
_LOBATTO_W = np.array([1.0 / 12.0, 5.0 / 12.0, 5.0 / 12.0])
# Radau IIA, three stages (order 5, L-stable): nodes and coefficient matrix.
_S6 = math.sqrt(6.0)
_RADAU_C = np.array([(4.0 - _S6) / 10.0, (4.0 + _S6) / 10.0, 1.0])
_RADAU_A = np.array(
    [
        [(88.0 - 7.0 * _S6) / 360.0, (296.0 - 169.0 * _S6) / 1800.0, (-2.0 + 3.0 * _S6) / 225.0],
        [(296.0 + 169.0 * _S6) / 1800.0, (88.0 + 7.0 * _S6) / 360.0, (-2.0 - 3.0 * _S6) / 225.0],
        [(16.0 - _S6) / 36.0, (16.0 + _S6) / 36.0, 1.0 / 9.0],
    ]
)


class SlideTable:
    """
    Dimensionless X(β), Θ(β), T(β) for one support and κ = M R²/I.

    Built once (``SlideTable.for_shape`` caches it; 0.02–0.1 s on :data:`EXACT_GRID`,
    depending on the support's quadrature, ~10 ms on :data:`GUESS_GRID`); evaluation is a
    binary search and a cubic.  ``grid`` is (largest step [rad], growth of the steps away
    from a singular point).  ``error_estimate`` is the largest difference between the table
    and the same table built on every other node (an upper bound of the interpolation error,
    which shrinks ~16× per halving).
    """

    def __init__(self, support: SupportDistribution, kappa: float, grid=EXACT_GRID):
        self.support = check.instance('support', support, SupportDistribution)
        self.kappa = check.real('kappa', kappa, '', 1e-3 * (1 - 1e-12), 1e3 * (1 + 1e-12))
        max_step, growth = check_grid(grid)
        self.mean_radius = support.moment(1)
        self._build(max_step, growth)

    # -- flow -------------------------------------------------------------
    def coefficients(self, beta):
        """A(β), B(β) of the module docstring (vectorised, β in [0, π/2] rad)."""
        return self.coefficients_unchecked(check.real_array('beta', beta, 0.0, HALF_PI, 'rad'))

    def coefficients_unchecked(self, beta):
        """:meth:`coefficients` without the argument check (internal callers)."""
        beta = np.asarray(beta, dtype=float)
        phi, tau = self.support.force_torque(beta)
        c, s = np.cos(beta), np.sin(beta)
        return phi * c + self.kappa * tau * s, self.kappa * tau * c - phi * s

    def _reliable(self, beta):
        """|B| well above its rounding error (so 1/B has the right sign)."""
        phi, tau = self.support.force_torque(np.atleast_1d(beta))
        c, s = np.cos(beta), np.sin(beta)
        b = self.kappa * tau * c - phi * s
        scale = np.abs(self.kappa * tau * c) + np.abs(phi * s)
        return np.abs(b) > 1e-9 * np.maximum(scale, 1e-300)

    def fixed_points(self):
        """Zeros of B in [0, π/2] with the flow direction between them."""
        grid = np.linspace(0.0, HALF_PI, 2049)[1:-1]
        _, b = self.coefficients_unchecked(grid)
        # A root may fall on a grid node exactly (the disc at κ = 3: B(π/4) = 0 in closed form).
        roots = [0.0] + grid[b == 0.0].tolist()
        for i in np.nonzero(np.sign(b[:-1]) * np.sign(b[1:]) < 0)[0]:
            roots.append(
                optimize.brentq(
                    lambda x: float(self.coefficients_unchecked(x)[1]),
                    grid[i],
                    grid[i + 1],
                    xtol=1e-15,
                    rtol=1e-15,
                )
            )
        roots = sorted(roots) + [HALF_PI]
        signs = []
        for lo, hi in zip(roots[:-1], roots[1:]):
            signs.append(float(np.sign(np.median(b[(grid > lo) & (grid < hi)]))))
        return roots, signs

    # -- construction ------------------------------------------------------
    _K = np.array([2.0, 2.0, 1.0])

    @staticmethod
    def _graded(c0, c1, g0, g1, h_max, ratio, kinks=(False, False)):
        """
        Nodes from c0 to c1 whose steps grow with the distance to the nearest singular point.

        The singular points lie ``g0`` before c0 and ``g1`` beyond c1 (a fixed
        point next to a reliable start, or 0 at a breakpoint); steps are capped
        at ``h_max``; they grow by ``ratio`` a step.  Next to a breakpoint they start at
        1e-13 and grow geometrically (a C⁰ or C¹ point of the coefficients).  At a *kink*
        (``kinks[0]`` / ``kinks[1]`` for the ends c0 / c1: A and B are C² with a
        (Δβ)³ log|Δβ| term) a cubic on a step h at distance x errs by about
        h⁴/(64 x), so the steps are h = min(h_max, c x^¼) with h = h_max at
        x = 0.05: an error ≲ 1e-11 everywhere for ~15 extra nodes a side.
        """
        length = abs(c1 - c0)
        c_kink = h_max / 0.8**0.25

        def side(g, kink):
            out, x = [0.0], 0.0
            while x < 0.5 * length:
                if kink:
                    x += min(h_max, c_kink * max(x, c_kink ** (4.0 / 3.0)) ** 0.25)
                else:
                    x += min(h_max, max((g + x) * (ratio - 1.0), 1e-13))
                out.append(x)
            out = np.array(out)
            return out[out < 0.5 * length]

        t = np.unique(
            np.concatenate([side(g0, kinks[0]), length - side(g1, kinks[1])[::-1], [length]])
        )
        return c0 + math.copysign(1.0, c1 - c0) * t

    def _collocate(self, nodes, y0):
        """
        Solve B y' + K A y = h at ``nodes`` by Radau IIA steps between them.

        The equation is linear, so each step is an affine map y → g y + s whose
        stage systems are solved for all steps at once, with A and B evaluated
        at every stage point in one vectorised call.
        """
        step = np.diff(nodes)
        beta = nodes[:-1, None] + _RADAU_C[None, :] * step[:, None]
        a, b = self.coefficients_unchecked(beta)
        h = np.stack([np.cos(beta), np.sin(beta), np.ones_like(beta)])  # (component, step, stage)
        q = self._K[:, None, None] * a[None] / b[None]
        p = h / b[None]
        lhs = (
            np.eye(3)[None, None]
            + step[None, :, None, None] * _RADAU_A[None, None] * q[:, :, None, :]
        )
        rhs = np.stack(
            [np.ones_like(p), step[None, :, None] * np.einsum('ik,cnk->cni', _RADAU_A, p)], axis=-1
        )
        stage = np.linalg.solve(lhs, rhs)
        gain, shift = stage[:, :, 2, 0].T.tolist(), stage[:, :, 2, 1].T.tolist()
        ys = [list(map(float, y0))]
        for g, s in zip(gain, shift):
            y = ys[-1]
            ys.append([g[0] * y[0] + s[0], g[1] * y[1] + s[1], g[2] * y[2] + s[2]])
        return ys

    def _value_at_fixed_point(self, p):
        a, _ = self.coefficients_unchecked(p)
        return np.array([math.cos(p), math.sin(p), 1.0]) / (self._K * float(a))

    def _build(self, max_step, growth):
        roots, signs = self.fixed_points()
        self.stable_points = [
            r
            for i, r in enumerate(roots)
            if (i > 0 and signs[i - 1] < 0) or (i < len(signs) and signs[i] > 0)
        ]
        breaks = sorted({b for b in self.support.breakpoints if 0.0 < b < HALF_PI})
        kinks = sorted(
            {b for b in getattr(self.support, 'kinks', ()) if 0.0 < b < HALF_PI} - set(breaks)
        )
        singular = sorted(breaks + kinks)
        pieces = []  # (beta nodes increasing, values (n, 3))
        for (lo, hi), sign in zip(zip(roots[:-1], roots[1:]), signs):
            # B > 0: β decreases along the flow, so lo attracts; integrate lo → hi.
            start, end = (lo, hi) if sign > 0 else (hi, lo)
            direction = 1.0 if end > start else -1.0
            b0 = self._first_reliable(start, end)
            b1 = self._first_reliable(end, start)
            cuts = (
                [b0]
                + [
                    x
                    for x in (singular if direction > 0 else singular[::-1])
                    if min(b0, b1) < x < max(b0, b1)
                ]
                + [b1]
            )
            # Next to the attractor the solution is on its slow manifold (see _approach).
            y = self._approach(start, b0, self._value_at_fixed_point(start))
            nodes, values = [start], [self._value_at_fixed_point(start)]
            for i, (c0, c1) in enumerate(zip(cuts[:-1], cuts[1:])):
                grid = self._graded(
                    c0,
                    c1,
                    abs(b0 - start) if i == 0 else 0.0,
                    abs(end - b1) if i == len(cuts) - 2 else 0.0,
                    max_step,
                    growth,
                    kinks=(c0 in kinks, c1 in kinks),
                )
                ys = self._collocate(grid, y)
                nodes += list(grid if i == 0 else grid[1:])
                values += ys if i == 0 else ys[1:]
                if c1 in breaks:  # close the smooth piece at the breakpoint; start a new one
                    pieces.append(self._piece(nodes, values))
                    nodes, values = [c1], [values[-1]]
                y = ys[-1]
            nodes.append(end)
            values.append(self._value_at_fixed_point(end))
            pieces.append(self._piece(nodes, values))
        pieces.sort(key=lambda pc: pc[0][0])
        self._assemble(pieces)
        self._roots, self._flows = roots, None  # master trajectories: built by warm_up

    def warm_up(self):
        """
        Build the master trajectories of the β-flow now (0.03–1 s), not on first use.

        Only :meth:`angle_path` (trajectories) needs them; a node that plays
        trajectories calls this at start-up so that no strike waits for it.
        """
        if self._flows is None:
            self._flows = self._build_flow(self._roots)
        return self

    def _build_flow(self, roots, span=1e9):
        """
        One master trajectory b(s) of dβ/dσ = −B/A per flow interval, by quadrature.

        The flow is autonomous, so the velocity angle after σ from β0 is b(S(β0) + σ) with
        S(β) = ∫_mid^β −A/B dβ' the inverse of b: any trajectory is a shift of these.  S is
        summed by Gauss–Lobatto on a grid graded geometrically (:data:`FLOW_RATIO`) towards
        the fixed points, to within 1e-12 of them where S diverges, and towards the support's
        breakpoints and kinks, with A and B evaluated at every node in one vectorised call;
        b is the cubic Hermite spline through (S_k, β_k) with the exact slopes −B/A.  The
        puck's algebraic approach to β = 0 is cut where |S| exceeds ``span``.
        """
        singular = set(self.support.breakpoints) | set(getattr(self.support, 'kinks', ()))
        flows = []
        for lo, hi in zip(roots[:-1], roots[1:]):
            gap = 1e-12 * max(1.0, hi)
            beta, step = self._flow_grid(lo, hi, gap, sorted(x for x in singular if lo < x < hi))
            inner = beta[:-1, None] + _LOBATTO_X[None] * step[:, None]
            a, b = self.coefficients_unchecked(np.concatenate([beta, inner.ravel()]))
            with np.errstate(divide='ignore', invalid='ignore'):
                rate = -b / a                                      # dβ/dσ
                slope = 1.0 / rate                                 # dS/dβ
            n = beta.size
            ds = step * (_LOBATTO_W[0] * (slope[:n - 1] + slope[1:n])
                         + slope[n:].reshape(-1, 2) @ _LOBATTO_W[1:3])
            mid = int(np.searchsorted(beta, 0.5 * (lo + hi)))
            first, s = self._flow_outward(ds, mid, span)
            beta, rate = beta[first:first + s.size], rate[first:first + s.size]
            along = slice(None, None, 1 if s[-1] > s[0] else -1)   # S is strictly monotone
            path = interpolate.CubicHermiteSpline(s[along], beta[along], rate[along],
                                                  extrapolate=False)
            flows.append((lo, hi, path, beta, s))
        return flows

    @staticmethod
    def _flow_outward(ds, mid, span):
        """
        Return (first node, S at the nodes kept), S summed outwards from node ``mid`` (S = 0).

        ``ds`` are the steps' increments of S; the sum on each side stops before the first
        increment that is not finite or has not the sign of the middle one (B at its rounding
        error next to a fixed point) or where |S| would exceed ``span``.
        """
        sign = np.sign(ds[mid])

        def side(inc):
            total = np.cumsum(inc)
            good = np.minimum.accumulate(
                np.isfinite(total) & (np.sign(inc) == sign) & (np.abs(total) <= span))
            return total[good]
        right, left = side(ds[mid:]), -side(ds[:mid][::-1])
        return mid - left.size, np.concatenate([left[::-1], [0.0], right])

    @staticmethod
    def _flow_grid(lo, hi, gap, singular):
        """
        Nodes in [lo + gap, hi − gap] and their steps, graded towards every special point.

        Between consecutive special points (the fixed points lo and hi, the interval's middle,
        the ``singular`` points) the distance to the nearer end grows by :data:`FLOW_RATIO`
        a step from ``gap`` to half the piece.
        """
        points = sorted({lo, 0.5 * (lo + hi), hi, *singular})
        nodes = []
        for p, q in zip(points[:-1], points[1:]):
            half = 0.5 * (q - p)
            grow = (np.geomspace(gap, half, int(math.log(half / gap) / FLOW_LOG) + 2)
                    if half > gap else np.array([half]))
            left = p + grow if p == lo else np.concatenate([[p], p + grow])
            right = q - grow[::-1] if q == hi else np.concatenate([q - grow[::-1], [q]])
            nodes.append(np.concatenate([left[:-1], right]))
        beta = np.unique(np.concatenate(nodes))
        return beta, np.diff(beta)

    def angle_path(self, beta0, sigma):
        """Velocity angle after log-speed drop σ (array, ≥ 0) from β0 [rad]."""
        beta0 = check.real('beta0', beta0, 'rad', 0.0, HALF_PI)
        sigma = check.real_array('sigma', sigma, low=0.0)
        for lo, hi, path, b_inc, s_inc in self.warm_up()._flows:
            if lo < beta0 < hi:
                s0 = float(np.interp(beta0, b_inc, s_inc))
                for _ in range(2):  # Newton on the cubic path: S(β0) to rounding
                    slope = float(path(s0, 1))
                    if slope != 0.0:
                        s0 = min(
                            max(s0 - (float(path(s0)) - beta0) / slope, path.x[0]), path.x[-1]
                        )
                return path(np.clip(s0 + sigma, path.x[0], path.x[-1]))
        return np.full(sigma.shape, float(beta0))  # a fixed point: the angle never changes

    def _first_reliable(self, point, toward):
        """Nearest offset from a fixed point where B can be trusted (at most half-way)."""
        sign = 1.0 if toward > point else -1.0
        half = abs(toward - point) / 2
        off = np.geomspace(1e-10, 1e-1, 91)
        off = off[off < half]
        # All offsets in one call: a support's factors cost about as much for one as for 91.
        good = np.nonzero(self._reliable(point + sign * off))[0] if off.size else []
        if len(good):
            return point + sign * float(off[good[0]])
        return point + sign * (half if off.size < 91 else 0.1)

    def _approach(self, p, x, y_p):
        """
        Solution at x next to the attractor p, by one implicit-Euler step from p.

        Exact for the slow manifold up to O((x − p)² y''); unconditionally
        stable, so it also holds where B' is infinite (a ring whose attractor
        sits on its own e = 1 singularity) and homogeneous errors would hardly
        decay.
        """
        a, b = (float(z) for z in self.coefficients_unchecked(x))
        h = np.array([math.cos(x), math.sin(x), 1.0])
        r = b / (x - p)
        return (h + r * y_p) / (self._K * a + r)

    @staticmethod
    def _piece(nodes, values):
        x = np.asarray(nodes, dtype=float)
        v = np.asarray(values, dtype=float)
        order = np.argsort(x)
        x, v = x[order], v[order]
        keep = np.concatenate([[True], np.diff(x) > 0])
        return x[keep], v[keep]

    def _assemble(self, pieces):
        xs, coefs, coarse_err = [], [], 0.0
        for x, v in pieces:
            spline = interpolate.CubicSpline(x, v, axis=0)
            if x.size >= 8:
                coarse = interpolate.CubicSpline(x[::2], v[::2], axis=0)
                scale = np.maximum(np.abs(v).max(axis=0), 1e-300)
                coarse_err = max(
                    coarse_err, float(np.max(np.abs(coarse(x[1::2]) - v[1::2]) / scale))
                )
            xs.append(x[:-1])
            coefs.append(spline.c)  # (4, n-1, 3)
        self.error_estimate = coarse_err
        self.x = np.concatenate(xs + [np.array([HALF_PI])])
        self.c = np.concatenate(coefs, axis=1)
        self._xl = self.x.tolist()
        self._cl = self.c.transpose(1, 2, 0).tolist()  # per interval: 3 × 4
        vals = self.evaluate(np.clip(self.x, 0.0, HALF_PI))
        x_n, th_n = vals[:, 0], vals[:, 1]
        with np.errstate(divide='ignore'):
            q = np.where(x_n > 0, th_n / np.where(x_n > 0, x_n, 1.0), np.inf)
        q[0] = 0.0
        q[-1] = np.inf
        if not np.all(np.diff(q[:-1]) > 0):
            # Seen only where the support or κ is extreme enough to defeat the table's grid.
            raise ValueError(f'θ_f/x_f is not monotone in the velocity angle for the support '
                             f'{self.support!r} at κ = M R²/I = {self.kappa:.6g}: no slide table '
                             f'for this support and inertia')
        self._ratiol = q.tolist()

    # -- evaluation --------------------------------------------------------
    def evaluate(self, beta):
        """X, Θ, T at β (array, [0, π/2] rad) as an (..., 3) array."""
        return self.evaluate_unchecked(check.real_array('beta', beta, 0.0, HALF_PI, 'rad'))

    def evaluate_unchecked(self, beta):
        """:meth:`evaluate` of a float array already in [0, π/2] (internal callers)."""
        i = np.clip(np.searchsorted(self.x, beta, side='right') - 1, 0, self.c.shape[1] - 1)
        s = (beta - self.x[i])[..., None]
        c = self.c[:, i, :]
        return ((c[0] * s + c[1]) * s + c[2]) * s + c[3]

    def evaluate_scalar(self, beta):
        """Scalar X, Θ, T at one β in [0, π/2] rad (pure Python, ~µs)."""
        return self.scalar(check.real('beta', beta, 'rad', 0.0, HALF_PI))

    def scalar(self, beta):
        """:meth:`evaluate_scalar` without the argument check (internal callers)."""
        beta = min(max(beta, 0.0), HALF_PI)
        i = min(max(bisect.bisect_right(self._xl, beta) - 1, 0), len(self._cl) - 1)
        s = beta - self._xl[i]
        return tuple(((c[0] * s + c[1]) * s + c[2]) * s + c[3] for c in self._cl[i])

    def angle_for_ratio(self, q):
        """β with Θ(β)/X(β) = q ≥ 0 (q = ∞ gives π/2)."""
        q = check.as_float('q', q)
        if not q >= 0.0:
            raise ValueError(f'q must be ≥ 0 (or inf); got {q!r}')
        return self.angle_for_ratio_unchecked(q)

    def angle_for_ratio_unchecked(self, q):
        """:meth:`angle_for_ratio` without the argument check."""
        if q <= 0.0:
            return 0.0
        if math.isinf(q):
            return HALF_PI
        i = bisect.bisect_right(self._ratiol, q) - 1
        i = min(max(i, 0), len(self._cl) - 1)
        cx, ct = self._cl[i][0], self._cl[i][1]
        h = [ct[k] - q * cx[k] for k in range(4)]
        width = self._xl[i + 1] - self._xl[i]
        q0, q1 = self._ratiol[i], self._ratiol[i + 1]
        s = width * ((q - q0) / (q1 - q0) if math.isfinite(q1) else 0.5)
        for _ in range(30):
            val = ((h[0] * s + h[1]) * s + h[2]) * s + h[3]
            der = (3.0 * h[0] * s + 2.0 * h[1]) * s + h[2]
            step = val / der if der != 0.0 else 0.0
            s_new = min(max(s - step, 0.0), width)
            if abs(s_new - s) <= 1e-16 * max(1.0, self._xl[i]):
                s = s_new
                break
            s = s_new
        return self._xl[i] + s

    @staticmethod
    def for_shape(support: SupportDistribution, kappa: float, grid=EXACT_GRID) -> 'SlideTable':
        """
        Shared table for a support shape, κ and grid (cached: built once per shape).

        The grid is checked first (:func:`check_grid`), so a list or an array serves as the
        pair it holds.
        """
        return _shared_table(support, kappa, check_grid(grid))


@functools.lru_cache(maxsize=64)
def _shared_table(support, kappa, grid):
    """Return :meth:`SlideTable.for_shape`'s table (a pure memo of the constructor)."""
    return SlideTable(support, kappa, grid)
