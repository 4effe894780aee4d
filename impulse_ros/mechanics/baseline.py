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

__all__ = ['forward_by_integration', 'paper_bisection']


def forward_by_integration(obj: SlidingObject, v0, omega0):
    """(x_f, θ_f) by integrating eqs. 6–9 (no table), to ~1e-10 relative."""
    tr = integrate_slide(obj, v0, omega0, n=4, rtol=1e-10, s_end=14.0)
    return float(tr.x[-1]), float(tr.theta[-1])


def paper_bisection(
    obj: SlidingObject, distance, rotation, rtol=1e-9, max_probes=100000, trace=None
):
    """
    (v0, ω0, probes) solving the inverse sliding problem by the paper's bisection.

    ``trace``, if a list, receives every probe as (v0, ω0, x_f, θ_f).
    """
    d, a = float(distance), abs(float(rotation))
    sign = 1.0 if rotation >= 0 else -1.0
    mu_g = obj.friction * obj.gravity
    v_d = math.sqrt(2.0 * mu_g * d)  # eq. 27
    w_a = math.sqrt(a / obj.pure_spin_constant) if a > 0 else 0.0  # eq. 28
    if a == 0.0 or d == 0.0:
        return v_d, sign * w_a, 0
    probes = 0

    def probe(v, w):
        """One forward integration: which side of each level curve (v, w) lies on."""
        nonlocal probes
        probes += 1
        x, th = forward_by_integration(obj, v, w)
        if trace is not None:
            trace.append((v, w, x, th))
        return x, th

    def on_level_curve(w):
        lo, hi = 0.0, v_d
        while hi - lo > rtol * v_d:
            mid = 0.5 * (lo + hi)
            if probe(mid, w)[0] > d:
                hi = mid
            else:
                lo = mid
        return 0.5 * (lo + hi)

    w_lo, w_hi = 0.0, w_a
    while w_hi - w_lo > rtol * w_a and probes < max_probes:
        w = 0.5 * (w_lo + w_hi)
        if probe(on_level_curve(w), w)[1] > a:
            w_hi = w
        else:
            w_lo = w
    w = 0.5 * (w_lo + w_hi)
    return on_level_curve(w), sign * w, probes
