"""
``impulse-atlas``: what can my robot do on this table?  Every goal of a grid, answered.

Reads the parameter YAML the nodes read (``--params-file``, layered when given twice: the
object, surface, striker, error model, tolerances, table and neighbours), plans every goal of
a grid over ``--region`` (default: the table, or a 1.2 m square round the start on an endless
one) every ``--step`` metres at ``--angles`` yaws, or of a ``--goals`` file, from
``--start``; and answers for each the paper's questions (§5.4): one strike no / maybe (a) /
maybe (b) / yes, several strikes maybe / eventually / yes (with the bound, or the expected
strikes and their 99th percentile), the plan's strikes, its first striker speed and how it
gets there (direct, routed, bank, carom, or blocked with the reason), and with ``--mc N``
the share of N closed-loop runs under the error model that reach the goal.  Runs on Dask:
an embedded local cluster (one worker process per core) or ``--scheduler
tcp://host:8786``.  Writes
``DIR/atlas.parquet`` and the figures; a killed run resumes from the chunks written.
"""
from __future__ import annotations

import collections
import os
import sys
import time

from .goals import chunks, default_region, grid, world_of
from .. import config
from ..cli import OneLineParser
from ..goal.logic import goal_problem
from ..mechanics import Pose2D

__all__ = ['main']


def _parser():
    ap = OneLineParser(prog='impulse-atlas', description=__doc__.splitlines()[1])
    ap.add_argument('--params-file', action='append', default=None,
                    help='parameter YAML (default: shipped); twice to layer a scene over it')
    ap.add_argument('--start', nargs=3, type=float, metavar=('X', 'Y', 'THETA'),
                    help='start pose [m m rad] (default: sim.initial_* of the file)')
    ap.add_argument('--region', nargs=4, type=float, metavar=('X0', 'Y0', 'X1', 'Y1'),
                    help='goals inside this box [m] (default: the table, or 1.2 m round the '
                         'start)')
    ap.add_argument('--step', type=float, default=0.05, help='grid step in x and y [m]')
    ap.add_argument('--angles', type=int, default=8, help='goal yaws per position')
    ap.add_argument('--goals', help='file of goals instead of a grid: x y theta per line')
    ap.add_argument('--mc', type=int, default=0,
                    help='closed-loop Monte Carlo runs per goal (0: none)')
    ap.add_argument('--seed', type=int, default=0, help='seeds every Monte Carlo run')
    ap.add_argument('--out', default='atlas', help='output folder (resumed if it exists)')
    ap.add_argument('--scheduler', help='address of a running Dask scheduler (tcp://host:port)')
    ap.add_argument('--workers', type=int, default=None,
                    help='worker processes of the embedded cluster (default: one per core)')
    ap.add_argument('--chunk', type=int, default=32, help='goals per task')
    ap.add_argument('--no-figures', action='store_true', help='write the table only')
    return ap


def _goals(args, values, start):
    if args.goals:
        goals = _goal_file(args.goals)
    else:
        region = tuple(args.region) if args.region else default_region(values, start)
        goals = grid(region, args.step, args.angles)
    if not goals:
        raise ValueError(f'--goals {args.goals} holds no goal' if args.goals else
                         'the grid holds no goal')
    return goals


def _goal_file(path):
    """Return the goals of a file: x y theta per line (commas allowed, # comments)."""
    try:
        with open(path) as fh:
            lines = list(fh)
    except OSError as exc:
        raise ValueError(f'cannot read --goals {path}: {exc.strerror}') from None
    goals = []
    for number, line in enumerate(lines, 1):
        row = line.replace(',', ' ').split()
        if not row or row[0].startswith('#'):
            continue
        try:
            x, y, theta = map(float, row)
        except ValueError:
            raise ValueError(f'--goals {path} line {number}: must be x y theta (three '
                             f'numbers); got {line.strip()!r}') from None
        problem = goal_problem(x, y, theta)
        if problem:
            raise ValueError(f'--goals {path} line {number}: {problem}')
        goals.append(Pose2D(x, y, theta))
    return goals


def _check(args):
    if args.mc < 0 or args.chunk < 1 or (args.workers is not None and args.workers < 1):
        raise ValueError('--mc must be ≥ 0, --chunk and --workers ≥ 1')


def summary(columns, seconds, workers):
    """Return the run's summary line."""
    n = len(columns['goal'])
    single = collections.Counter(columns['single'])
    multi = collections.Counter(columns['multi'])

    def shares(counter, names):
        return ', '.join(f'{name} {100 * counter[name] / max(n, 1):.0f} %' for name in names)
    return (f'atlas: {n} goals in {seconds:.1f} s ({n / seconds:.1f} goals/s, {workers} '
            f'workers); one strike: {shares(single, ("yes", "maybe", "no"))}; several: '
            f'{shares(multi, ("yes", "eventually", "maybe", "no"))}')


def main(argv=None):
    args = _parser().parse_args(argv)
    try:
        _check(args)
        values = config.load_yaml(args.params_file or [config.default_config()])
        s = args.start or [values[f'sim.initial_{a}'] for a in ('x', 'y', 'theta')]
        start = Pose2D(*s)
        goals = _goals(args, values, start)
    except ValueError as exc:
        print(f'impulse-atlas: error: {exc}', file=sys.stderr)
        return 2
    from .run import make_client, run

    settings = {'values': values, 'start': list(start), 'goals': [list(g) for g in goals],
                'mc': args.mc, 'seed': args.seed, 'chunk': args.chunk}
    t0 = time.perf_counter()
    try:
        client = make_client(args.scheduler, args.workers)
    except (ValueError, OSError) as exc:     # an address it cannot parse, or cannot reach
        print(f'impulse-atlas: error: --scheduler {args.scheduler}: {exc}', file=sys.stderr)
        return 2
    try:
        workers = len(client.scheduler_info()['workers'])
        columns = run(client, values, start, chunks(goals, args.chunk), args.out, settings,
                      args.mc, args.seed)
    except ValueError as exc:
        print(f'impulse-atlas: error: {exc}', file=sys.stderr)
        return 2
    finally:
        client.close()
    seconds = time.perf_counter() - t0
    print(f"{os.path.join(args.out, 'atlas.parquet')} ({len(columns['goal'])} rows)")
    if not args.no_figures:
        from .figures import draw_all
        for path in draw_all(args.out, columns, world_of(values)):
            print(f'{path} (800×600 px)')
    print(summary(columns, seconds, workers), flush=True)
    return 0


if __name__ == '__main__':
    sys.exit(main())
