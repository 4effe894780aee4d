"""
The paper's inverse-sliding method, kept faithfully as a baseline (§3.6, Fig. 4).

Every probe is a forward integration of the equations of motion; the
solution is bracketed with the level curves' bounds (eqs. 27–28): it lies
left of v0 = v0_d and below ω0 = ω0_α.  A probe tells on which side of each
level curve it lies.  Inner bisection along v0 finds the x_f = d level curve
at a given ω0; comparing θ_f there with α eliminates the part of that level
curve above or below the intersection.  Convergence is linear, as the paper
says.  Used by the benchmarks and as an independent cross-check.
"""

from __future__ import annotations

import math

from .sliding import integrate_slide, SlidingObject
from .. import validate as check

__all__ = ['forward_by_integration', 'paper_bisection']


class _OutOfProbes(Exception):
    """The probe budget of :func:`paper_bisection` is spent."""


def forward_by_integration(obj: SlidingObject, v0, omega0):
    """(x_f [m], θ_f [rad]) for (v0 [m/s], ω0 [rad/s]) by integrating eqs. 6–9, ~1e-10."""
    tr = integrate_slide(obj, v0, omega0, n=4, rtol=1e-10, s_end=14.0)
    return float(tr.x[-1]), float(tr.theta[-1])


def paper_bisection(
    obj: SlidingObject, distance, rotation, rtol=1e-9, max_probes=100000, trace=None
):
    """
    (v0 [m/s], ω0 [rad/s], probes) solving the inverse sliding problem by the paper's bisection.

    ``distance`` [m] ≥ 0 and ``rotation`` [rad] are the goal; ``rtol`` in
    (0, 0.5] the relative width at which a bisection stops; ``max_probes`` ≥ 1
    caps the forward integrations in total (inner and outer bisections
    together): the answer is the current bracket's midpoint when it runs out.
    ``trace``, if a list, receives every probe as (v0, ω0, x_f, θ_f).
    """
    check.instance('obj', obj, SlidingObject)
    d = check.nonnegative('distance', distance, 'm')
    rot = check.real('rotation', rotation, 'rad')
    rtol = check.real('rtol', rtol, '', 0.0, 0.5, low_open=True)
    max_probes = check.count('max_probes', max_probes, low=1)
    if trace is not None and not isinstance(trace, list):
        raise TypeError(f'trace must be a list or None; got {type(trace).__name__}')
    a = abs(rot)
    sign = 1.0 if rot >= 0 else -1.0
    mu_g = obj.mu_g
    v_d = math.sqrt(2.0 * mu_g * d)  # eq. 27
    w_a = math.sqrt(a / obj.pure_spin_constant) if a > 0 else 0.0  # eq. 28
    if a == 0.0 or d == 0.0:
        return v_d, sign * w_a, 0
    probes = 0

    def probe(v, w):
        """One forward integration: which side of each level curve (v, w) lies on."""
        nonlocal probes
        if probes >= max_probes:
            raise _OutOfProbes
        probes += 1
        x, th = forward_by_integration(obj, v, w)
        if trace is not None:
            trace.append((v, w, x, th))
        return x, th

    def bisect_until(lo, hi, scale, above):
        """Bisect [lo, hi] while wider than rtol·scale, probes remain and floats can split it."""
        while hi - lo > rtol * scale and probes < max_probes:
            mid = 0.5 * (lo + hi)
            if not lo < mid < hi:
                break
            try:
                if above(mid):
                    hi = mid
                else:
                    lo = mid
            except _OutOfProbes:
                break
        return 0.5 * (lo + hi)

    def on_level_curve(w):
        return bisect_until(0.0, v_d, v_d, lambda v: probe(v, w)[0] > d)

    w = bisect_until(0.0, w_a, w_a, lambda w: probe(on_level_curve(w), w)[1] > a)
    return on_level_curve(w), sign * w, probes
