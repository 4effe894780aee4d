"""
Benchmark: bank shots and caroms — how long the inverse takes, how often it lands, how exactly.

Random goals on the air-hockey table (1.96 × 1.04 m, cushions e 0.8 μ 0.2, object contacts
e 0.9 μ 0.1), 0.1 m or more from the cushions, from a start at random: for a ring puck, a bank
shot off each single cushion, off two cushions (each ordered pair), and a carom with a second
ring puck as the cue, 0.15–0.5 m behind it at a cut of up to 60° (with the goal's yaw, and
with the yaw left free: a carom turns its target only through the contact's friction); for a
12 × 4 cm box, a bank shot off each single cushion.  Per
kind: the share of the asked shots that are solved (a strike the striker can give, landing
within 1e-6 m), the largest landing residual of the scene's own play of the strike found, and
the solve time (median, 90th percentile), against ``Scene.simulate`` of one shot in the same
run (how many simulations a solve costs).

    python benchmarks/bench_shots.py [--goals N] [--seed S]
"""
from __future__ import annotations

import argparse
import math
import statistics
import sys
import time

from impulse_ros.mechanics import PlanarObject, Pose2D, SlidingObject, Striker
from impulse_ros.mechanics.scene import Scene, Table, World
from impulse_ros.mechanics.scene import shots
import numpy as np

BOUNDS = (-0.98, -0.52, 0.98, 0.52)
PUCK = SlidingObject(0.03, 0.03165, support='ring', friction=0.2)
BOX = PlanarObject.polygon([(-0.06, -0.02), (0.06, -0.02), (0.06, 0.02), (-0.06, 0.02)], 0.2,
                           friction=0.25)
STRIKER = Striker()
WORLD = World(Table(BOUNDS, 0.8, 0.2), {}, 0.02, None, 0.005, 0.9, 0.1)


def _point(rng, inset=0.1):
    return (rng.uniform(BOUNDS[0] + inset, BOUNDS[2] - inset),
            rng.uniform(BOUNDS[1] + inset, BOUNDS[3] - inset))


def _pose(rng):
    return Pose2D(*_point(rng), rng.uniform(-math.pi, math.pi))


def _cue(rng, start, goal):
    """Return a cue pose behind ``start`` (a cut of up to 60° from the goal), or None."""
    away = math.atan2(start.y - goal.y, start.x - goal.x) + rng.uniform(-1.0, 1.0) * math.pi / 3
    d = rng.uniform(0.15, 0.5)
    cue = Pose2D(start.x + d * math.cos(away), start.y + d * math.sin(away), 0.0)
    x0, y0, x1, y1 = BOUNDS
    inside = x0 + 0.05 < cue.x < x1 - 0.05 and y0 + 0.05 < cue.y < y1 - 0.05
    return cue if inside and math.hypot(goal.x - cue.x, goal.y - cue.y) > 0.1 else None


def _solve(ask):
    """Return (solved, residual [m], seconds) of one shot asked by ``ask()``."""
    t = time.perf_counter()
    try:
        shot = ask()
    except shots.ShotRefused:
        return False, math.nan, time.perf_counter() - t
    return True, shot.residual[0], time.perf_counter() - t


def kind(label, asks, sim_time):
    """Run ``asks`` (callables); print the share solved, the residuals and the times."""
    rows = [_solve(ask) for ask in asks]
    solved = [r for r in rows if r[0]]
    times = sorted(r[2] for r in rows)
    worst = max((r[1] for r in solved), default=math.nan)
    print(f'{label}: {len(solved)}/{len(rows)} solved, landing residual ≤ {worst:.1e} m; solve '
          f'median {statistics.median(times) * 1e3:.0f} ms, 90th percentile '
          f'{np.percentile(times, 90) * 1e3:.0f} ms ({statistics.median(times) / sim_time:.0f} '
          f'simulations of one shot)')
    return worst


def _sim_time(obj, rng):
    """Return the median time [s] of one simulated strike of ``obj`` alone on the table."""
    scene = Scene(WORLD.table)
    scene.add('o', obj, Pose2D(0.0, 0.0, 0.3))
    out = []
    for _ in range(30):
        a = rng.uniform(-math.pi, math.pi)
        t = time.perf_counter()
        scene.simulate({'o': (2.0 * math.cos(a), 2.0 * math.sin(a), rng.uniform(-20, 20))})
        out.append(time.perf_counter() - t)
    return statistics.median(out)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument('--goals', type=int, default=20)
    parser.add_argument('--seed', type=int, default=11)
    args = parser.parse_args(argv)
    rng = np.random.default_rng(args.seed)
    PUCK.warm_up()
    BOX.warm_up()
    puck_sim, box_sim = _sim_time(PUCK, rng), _sim_time(BOX, rng)
    print(f'Scene.simulate of one shot alone on the table: puck {puck_sim * 1e3:.1f} ms, box '
          f'{box_sim * 1e3:.1f} ms (median of 30)')
    walls = [w.name for w in WORLD.table.walls]
    cases = [(_pose(rng), _pose(rng)) for _ in range(args.goals)]
    tol = {'angle_tolerance': 1e-6}
    caroms = [(s, g, c) for (s, g), c in zip(cases, [_cue(rng, s, g) for s, g in cases])
              if c is not None]
    worst = [
        kind('puck, one cushion', [lambda s=s, g=g, w=w: shots.bank_shot(
            PUCK, STRIKER, s, g, WORLD, (w,), **tol) for s, g in cases for w in walls],
            puck_sim),
        kind('puck, two cushions', [lambda s=s, g=g, w=w: shots.bank_shot(
            PUCK, STRIKER, s, g, WORLD, w, **tol) for s, g in cases[:args.goals // 2]
            for w in shots.cushion_orders(WORLD.table) if len(w) == 2], puck_sim),
        kind('puck, carom with a second puck', [lambda s=s, g=g, c=c: shots.carom(
            PUCK, c, PUCK, s, g, STRIKER, WORLD, **tol) for s, g, c in caroms], puck_sim),
        kind('puck, carom, the goal orientation left free', [lambda s=s, g=g, c=c: shots.carom(
            PUCK, c, PUCK, s, g, STRIKER, WORLD, angle_tolerance=math.pi)
            for s, g, c in caroms], puck_sim),
        kind('box, one cushion', [lambda s=s, g=g, w=w: shots.bank_shot(
            BOX, STRIKER, s, g, WORLD, (w,), **tol) for s, g in cases[:args.goals // 2]
            for w in walls], box_sim)]
    ok = all(not w > 1e-6 for w in worst)
    print(f'target (every solved shot lands within 1e-6 m): {"met" if ok else "NOT met"}')
    return 0 if ok else 1


if __name__ == '__main__':
    sys.exit(main())
