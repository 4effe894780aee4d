"""
Benchmark: planar slides and inverse slides over a spread of shapes and twists, cold and warm.

Issue 19 asks that issue 11's targets (slide median ≤ 2 ms, solve_inverse median ≤ 20 ms)
hold over a spread, not the five twists and two shapes of ``bench_planar.py``.  The shapes:
the three the issue names (a barbell of mass ratio 0.65, a 14 × 6 cm rectangle, an L-shape),
then random barbells (mass ratio 0.2–0.8, length 8–20 cm), rectangles (5–20 cm, aspect
0.2–1) and convex polygons (5–8 vertices); the twists: centre-of-mass speed 0.2–1.2 m/s in
any direction, spin −25…25 rad/s; the goals: 5–50 cm in any direction, rotation −π…π.  Each
timed once on a twist or goal never slid before (the object's remembered slides and inverse
roots cleared); each *re-plan* then solves that goal moved by 3 % of its distance and
±0.02 rad, as a re-plan after a ±3 % speed error would, from the root just found.
*Cold* is the first slide and the first inverse of a freshly built object (its wrench table
and its equivalent disc's tables built on the way), *warm* every later one.
    python benchmarks/bench_planar_spread.py [shapes] [--seed S]
"""
from __future__ import annotations

import argparse
import math
import random
import statistics
import time

from impulse_ros.mechanics.planar.friction import polygon_centroid
from impulse_ros.mechanics.planar.object import PlanarObject

SLIDE_TARGET, INVERSE_TARGET = 2.0, 20.0   # [ms] issue 11's, over the spread (issue 19)


def centred(vertices):
    """Move the polygon so that its area centroid is the origin (the centre of mass)."""
    cx, cy = polygon_centroid(vertices)
    return [(float(x) - cx, float(y) - cy) for x, y in vertices]


def rectangle(w, h):
    return [(-w / 2, -h / 2), (w / 2, -h / 2), (w / 2, h / 2), (-w / 2, h / 2)]


L_SHAPE = centred([(0.0, 0.0), (0.1, 0.0), (0.1, 0.04), (0.04, 0.04), (0.04, 0.1), (0.0, 0.1)])


def shapes(count, rng):
    """[(name, maker)] of ``count`` shapes: the issue's three, then random ones."""
    out = [('barbell q=0.65', lambda: PlanarObject.barbell(0.2, 0.15, 0.65)),
           ('rectangle 14x6 cm', lambda: PlanarObject.polygon(rectangle(0.14, 0.06), 0.2)),
           ('L-shape', lambda: PlanarObject.polygon(L_SHAPE, 0.2))]
    while len(out) < count:
        kind = len(out) % 3
        if kind == 0:
            q, length = rng.uniform(0.2, 0.8), rng.uniform(0.08, 0.2)
            out.append((f'barbell q={q:.2f} L={100 * length:.0f} cm',
                        lambda q=q, length=length: PlanarObject.barbell(0.2, length, q)))
        elif kind == 1:
            w = rng.uniform(0.05, 0.2)
            h = w * rng.uniform(0.2, 1.0)
            out.append((f'rectangle {100 * w:.0f}x{100 * h:.0f} cm',
                        lambda w=w, h=h: PlanarObject.polygon(rectangle(w, h), 0.2)))
        else:
            n = rng.randint(5, 8)
            a, b = rng.uniform(0.03, 0.08), rng.uniform(0.02, 0.06)
            angles = sorted(rng.uniform(0.0, 2.0 * math.pi) for _ in range(n))
            verts = centred([(a * math.cos(t), b * math.sin(t)) for t in angles])
            out.append((f'convex {n}-gon', lambda v=verts: PlanarObject.polygon(v, 0.2)))
    return out


def twist(rng):
    """Draw a body twist: speed 0.2–1.2 m/s in any direction, spin −25…25 rad/s."""
    v, h = rng.uniform(0.2, 1.2), rng.uniform(-math.pi, math.pi)
    return v * math.cos(h), v * math.sin(h), rng.uniform(-25.0, 25.0)


def goal(rng):
    """Draw a body-frame goal: 5–50 cm in any direction, rotation −π…π."""
    d, h = rng.uniform(0.05, 0.5), rng.uniform(-math.pi, math.pi)
    return d * math.cos(h), d * math.sin(h), rng.uniform(-math.pi, math.pi)


def timed_ms(fn):
    t0 = time.perf_counter()
    fn()
    return (time.perf_counter() - t0) * 1e3


def nudged(g, rng):
    """Return a re-plan's goal: ``g`` moved by 3 % of its distance, any way, and ±0.02 rad."""
    d, h = 0.03 * math.hypot(g[0], g[1]), rng.uniform(-math.pi, math.pi)
    return g[0] + d * math.cos(h), g[1] + d * math.sin(h), g[2] + rng.uniform(-0.02, 0.02)


def measure(make, rng, twists, goals, nudge):
    """
    (cold slide, cold inverse, [warm slides], [warm inverses], [re-plans], failures) [ms].

    Warm inverses solve goals never solved before (the object's remembered slides and
    roots forgotten first); each re-plan then solves its goal :func:`nudged` by ``nudge``.
    """
    cold_slide = timed_ms(lambda: make().slide(*twist(rng)))
    obj = make()
    cold_inverse = timed_ms(lambda: obj.solve_inverse(*goal(rng)))
    slides, inverses, replans, failed = [], [], [], 0
    for _ in range(twists):
        tw = twist(rng)
        obj.recent_slides.clear()
        slides.append(timed_ms(lambda: obj.slide(*tw)))
    for _ in range(goals):
        g = goal(rng)
        obj.recent_slides.clear()
        obj.recent_roots.clear()
        try:
            inverses.append(timed_ms(lambda: obj.solve_inverse(*g)))
            near = nudged(g, nudge)
            replans.append(timed_ms(lambda: obj.solve_inverse(*near)))
        except ValueError:
            failed += 1
    return cold_slide, cold_inverse, slides, inverses, replans, failed


def _line(label, values):
    v = sorted(values)
    return (f'{label} median {statistics.median(v):.2f} ms, 90th percentile '
            f'{v[int(0.9 * (len(v) - 1))]:.2f} ms, max {v[-1]:.2f} ms over {len(v)}')


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    ap.add_argument('shapes', nargs='?', type=int, default=12)
    ap.add_argument('--seed', type=int, default=1)
    ap.add_argument('--twists', type=int, default=10)
    ap.add_argument('--goals', type=int, default=5)
    args = ap.parse_args(argv)
    rng, nudge = random.Random(args.seed), random.Random(args.seed + 1)
    cold_s, cold_i, warm_s, warm_i, replan, failed = [], [], [], [], [], 0
    for name, make in shapes(args.shapes, rng):
        cs, ci, ws, wi, rp, f = measure(make, rng, args.twists, args.goals, nudge)
        cold_s.append(cs)
        cold_i.append(ci)
        warm_s += ws
        warm_i += wi
        replan += rp
        failed += f
        print(f'{name}: cold slide {cs:.1f} ms, cold inverse {ci:.1f} ms; warm slide median '
              f'{statistics.median(ws):.2f} ms, inverse median '
              f'{statistics.median(wi) if wi else math.nan:.1f} ms, re-plan median '
              f'{statistics.median(rp) if rp else math.nan:.1f} ms', flush=True)
    print(_line('warm slide', warm_s))
    print(_line('warm solve_inverse', warm_i) + f' ({failed} goals without an answer)')
    print(_line('re-plan solve_inverse (the goal just solved, moved 3 % and ±0.02 rad)',
                replan))
    print(_line('cold slide (a fresh object)', cold_s))
    print(_line('cold solve_inverse (a fresh object)', cold_i))
    ok = statistics.median(warm_s) <= SLIDE_TARGET and statistics.median(warm_i) <= INVERSE_TARGET
    cold = statistics.median(cold_s) <= SLIDE_TARGET and \
        statistics.median(cold_i) <= INVERSE_TARGET
    print(f'targets (slide median ≤ {SLIDE_TARGET:g} ms, solve_inverse median ≤ '
          f'{INVERSE_TARGET:g} ms over the spread): warm {"met" if ok else "NOT met"}, cold '
          f'{"met" if cold else "NOT met"} (absolute times on a shared machine)')
    return 0 if ok and cold else 1


if __name__ == '__main__':
    raise SystemExit(main())
