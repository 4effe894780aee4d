"""
Benchmark: our inverse sliding solver vs the paper's bisection, on the same goals.

Prints medians measured in this run, so the ratio does not depend on the machine:
    python benchmarks/bench_mechanics.py [--baseline-goals N] [--profile-samples 4 10 20 40]

It also times the construction of objects on tabulated pressure profiles
(``support='profile'``), the part of the constructor that depends on the number
of samples (issue 8: 196 s for 40 samples before the exact per-interval integration),
and ``warm_up`` (the β-flow's master trajectories, by quadrature) against the same flow
integrated as an ODE by adaptive DOP853 with a scalar right-hand side, the method it replaced.
"""

from __future__ import annotations

import argparse
import math
import statistics
import time

from impulse_ros.mechanics import paper_bisection, SlideTable, SlidingObject
import numpy as np
from scipy.integrate import solve_ivp

#: the shapes whose flows are timed: the shipped puck, the paper's disc, a flywheel, an annulus
FLOW_SHAPES = {
    'puck (ring, solid-cylinder inertia)': {'mass': 0.17, 'radius': 0.038, 'support': 'ring'},
    'disc': {'mass': 0.1, 'radius': 0.05, 'support': 'disc'},
    'flywheel (ring, I = 1.5 M R²)': {'mass': 0.1, 'radius': 0.05, 'support': 'ring',
                                      'inertia': 1.5 * 0.1 * 0.05 ** 2},
    'annulus': {'mass': 0.2, 'radius': 0.04, 'support': 'annulus',
                'support_inner_radius': 0.025},
}


def _median_us(fn, repeat):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times) * 1e6


def profile_builds(samples):
    """Time SlidingObject construction on an n-sample profile (fresh table each time)."""
    for n in samples:
        radii = np.linspace(0.0, 0.05, n)
        pressures = 1.0 + 0.5 * np.sin(100.0 * radii) + 0.3 * (np.arange(n) % 2)
        SlideTable.for_shape.cache_clear()
        t0 = time.perf_counter()
        obj = SlidingObject(0.1, 0.05, support='profile', support_profile=(radii, pressures))
        build = time.perf_counter() - t0
        print(
            f'  profile of {n:3d} samples: built in {build:.3f} s ({obj.table.x.size} nodes, '
            f'{len(obj.support.kinks)} kinks, interpolation error estimate '
            f'{obj.table.error_estimate:.1e})'
        )


def ode_flow(table, span=1e9):
    """Integrate each flow interval by DOP853 from its middle to 1e-12 of its fixed points."""
    def rhs(_, y):
        a, b = table.coefficients_unchecked(min(max(y[0], 0.0), 0.5 * math.pi))
        return [-float(b) / float(a)]
    roots, _ = table.fixed_points()
    for lo, hi in zip(roots[:-1], roots[1:]):
        def near(_, y, lo=lo, hi=hi):
            return min(y[0] - lo, hi - y[0]) - 1e-12 * max(1.0, hi)
        near.terminal = True
        for direction in (-1.0, 1.0):
            solve_ivp(rhs, (0.0, direction * span), [0.5 * (lo + hi)], method='DOP853',
                      rtol=1e-10, atol=1e-14, dense_output=True, events=near)


def flow_builds():
    """Time warm_up on a fresh table of each shape against :func:`ode_flow` on the same table."""
    for label, kw in FLOW_SHAPES.items():
        table = SlidingObject(friction=0.25, **kw).table
        fresh = SlideTable(table.support, table.kappa)
        t0 = time.perf_counter()
        fresh.warm_up()
        ours = time.perf_counter() - t0
        t0 = time.perf_counter()
        ode_flow(table)
        base = time.perf_counter() - t0
        print(f'  {label}: warm_up {ours * 1e3:.0f} ms, the flow as an ODE {base * 1e3:.0f} ms '
              f'({base / ours:.0f}x)')


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        '--baseline-goals',
        type=int,
        default=1,
        help='goals solved by the paper bisection (~1000 forward integrations, ~90 s each)',
    )
    ap.add_argument(
        '--profile-samples',
        type=int,
        nargs='*',
        default=[4, 10, 20, 40],
        help='sample counts of the tabulated pressure profiles to build',
    )
    args = ap.parse_args(argv)
    print('tabulated pressure profiles:')
    profile_builds(args.profile_samples)
    print('the β-flow (master trajectories for trajectories; built once per support and κ):')
    flow_builds()
    goals = [(0.3, 0.5), (0.6, 1.0), (1.0, 4.0), (0.2, 8.0), (1.5, 0.2)]
    SlideTable.for_shape.cache_clear()
    t0 = time.perf_counter()
    obj = SlidingObject(0.1, 0.05, support='disc', friction=0.25)  # the paper's disc (Fig. 2)
    build = time.perf_counter() - t0
    print(
        f'per-object precomputation (table of X, Θ, T; {obj.table.x.size} nodes, '
        f'interpolation error estimate {obj.table.error_estimate:.1e}): {build * 1e3:.0f} ms'
    )

    ours = statistics.median(_median_us(lambda g=g: obj.solve_inverse(*g), 2000) for g in goals)
    fwd = statistics.median(
        _median_us(lambda g=g: obj.slide(*obj.solve_inverse(*g)), 2000) for g in goals
    )
    print(f'solve_inverse median: {ours:.2f} µs    slide (forward) median: {fwd - ours:.2f} µs')

    base_times, worst_ours, worst_base = [], 0.0, 0.0
    for d, a in goals[: args.baseline_goals]:
        t0 = time.perf_counter()
        vb, wb, probes = paper_bisection(obj, d, a, rtol=1e-9)
        base_times.append(time.perf_counter() - t0)
        xb, tb = obj.slide(vb, wb)
        xo, to = obj.slide(*obj.solve_inverse(d, a))
        worst_base = max(worst_base, abs(xb / d - 1), abs(tb / a - 1))
        worst_ours = max(worst_ours, abs(xo / d - 1), abs(to / a - 1))
        print(
            f'  goal d={d} m α={a} rad: bisection {base_times[-1] * 1e3:.0f} ms over '
            f'{probes} forward integrations'
        )
    if not base_times:
        return 0
    base = statistics.median(base_times) * 1e6
    print(
        f'paper bisection median: {base / 1e3:.0f} ms   (relative accuracy: ours '
        f'{worst_ours:.1e}, '
        f'bisection {worst_base:.1e})'
    )
    print(
        f'speed-up ratio (bisection / ours): {base / ours:,.0f}x   target ≥ 1000x, ours ≤ 100 µs'
    )
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
