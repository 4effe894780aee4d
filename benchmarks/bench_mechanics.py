"""
Benchmark: our inverse sliding solver vs the paper's bisection, on the same goals.

Prints medians measured in this run, so the ratio does not depend on the machine:
    python benchmarks/bench_mechanics.py [--baseline-goals N]
"""

from __future__ import annotations

import argparse
import statistics
import time

from impulse_ros.mechanics import paper_bisection, SlideTable, SlidingObject


def _median_us(fn, repeat):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times) * 1e6


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        '--baseline-goals',
        type=int,
        default=1,
        help='goals solved by the paper bisection (~1000 forward integrations, ~90 s each)',
    )
    args = ap.parse_args(argv)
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
