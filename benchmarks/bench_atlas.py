"""
Benchmark: the atlas on Dask — one worker against two, goals per second, the shipped atlas.

1. Scaling: the same goals (ring puck of the shipped configuration with the demo's error
   model, a grid over the 1.2 m square round the start) on an embedded cluster of one
   worker process and of two; the ratio of their times (target ≥ 1.8 on two cores).  Cluster
   start-up is not counted: each run is timed from the first task submitted to the last
   chunk written.  Beside it, in the same run, what the machine itself gives: a pure-Python
   loop in one process against two at once (on a shared machine, two cores may not give 2×).
2. Goals per second on two workers for the ring puck and for the shipped 12 × 4 cm box.
3. With ``--full``: the atlas of the shipped configuration at 2 cm × 16 yaws (57 600 goals),
   timed as a user runs it (``impulse-atlas --step 0.02 --angles 16``).

    python benchmarks/bench_atlas.py [--step S] [--angles A] [--full]
"""
from __future__ import annotations

import argparse
import multiprocessing
import os
import subprocess
import sys
import tempfile
import time

from impulse_ros import config
from impulse_ros.atlas.goals import chunks, default_region, grid, warm_up
from impulse_ros.atlas.run import make_client, run
from impulse_ros.mechanics import Pose2D

NOISE = {'planner.error.friction_spread': 0.05, 'planner.error.speed': 0.02,
         'planner.error.direction': 0.01}
BOX = {'object.support': 'polygon', 'object.mass': 0.2}


def timed(values, goals, workers, chunk=16):
    """
    Return (warm-up, goals) seconds of ``workers`` processes for ``goals``.

    The warm-up is each worker's building of its tables and policy constants (all at once,
    :func:`warm_up`); the goals' time is the run after it.  Cluster start-up is not counted.
    """
    client = make_client(workers=workers)
    try:
        client.wait_for_workers(workers)
        with tempfile.TemporaryDirectory() as out:
            t0 = time.perf_counter()
            client.run(warm_up, values)
            t1 = time.perf_counter()
            run(client, values, (0.0, 0.0, 0.0), chunks(goals, chunk), out,
                {'bench': workers, 'n': len(goals)}, log=open(os.devnull, 'w'))
            return t1 - t0, time.perf_counter() - t1
    finally:
        client.close()


def _spin(n=20_000_000):
    t0 = time.perf_counter()
    s = 0
    for i in range(n):
        s += i
    return time.perf_counter() - t0


def machine_ratio():
    """Return how much faster two busy processes finish two loops than one does (≤ 2)."""
    with multiprocessing.get_context('spawn').Pool(2) as pool:
        alone = pool.apply(_spin)
        t0 = time.perf_counter()
        pool.map(_spin, [20_000_000] * 2)
        both = time.perf_counter() - t0
    return 2.0 * alone / both


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    ap.add_argument('--step', type=float, default=0.1)
    ap.add_argument('--angles', type=int, default=8)
    ap.add_argument('--full', action='store_true', help='also the 2 cm × 16 yaws atlas')
    args = ap.parse_args(argv)
    puck = dict(config.load_yaml(config.default_config()), **NOISE)
    start = Pose2D(0.0, 0.0, 0.0)
    goals = grid(default_region(puck, start), args.step, args.angles)
    before = machine_ratio()
    (w1, one), (w2, two) = timed(puck, goals, 1), timed(puck, goals, 2)
    machine = 0.5 * (before + machine_ratio())
    ratio = one / two
    print(f'ring puck, {len(goals)} goals: 1 worker {one:.1f} s ({len(goals) / one:.1f} goals/s), '
          f'2 workers {two:.1f} s ({len(goals) / two:.1f} goals/s): {ratio:.2f}× '
          f'(target ≥ 1.8×: {"met" if ratio >= 1.8 else "NOT met"}); with the warm-up '
          f'({w1:.1f} s, {w2:.1f} s: each worker builds its tables once) '
          f'{(w1 + one) / (w2 + two):.2f}×; the machine itself gives {machine:.2f}× (two busy '
          'processes against one)')
    box = dict(puck, **BOX)
    few = grid(default_region(box, start), 2 * args.step, max(args.angles // 2, 1))
    w, seconds = timed(box, few, 2, chunk=4)
    print(f'box, {len(few)} goals: 2 workers {seconds:.1f} s ({len(few) / seconds:.2f} goals/s; '
          f'warm-up {w:.1f} s)')
    if args.full:
        with tempfile.TemporaryDirectory() as out:
            t0 = time.perf_counter()
            p = subprocess.run([sys.executable, '-m', 'impulse_ros.atlas', '--step', '0.02',
                                '--angles', '16', '--out', out], capture_output=True, text=True)
            print(f'shipped atlas at 2 cm × 16 yaws: {time.perf_counter() - t0:.0f} s, '
                  f'{p.stdout.strip().splitlines()[-1] if p.returncode == 0 else p.stderr}')
    return 0 if ratio >= 1.8 else 1


if __name__ == '__main__':
    sys.exit(main())
