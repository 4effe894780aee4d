"""
Benchmark: rearranging a table — goals for four objects at once, placed in turn.

Each trial lays four ring pucks at random on an air-hockey table (1.96 × 1.04 m; the puck and
three neighbours, 0.15 m or more apart, 0.1 m or more from the cushions) and gives every one of
them a random goal (0.15 m or more from the other goals, 0.1 m from the cushions), all at
once, on the ROS-free loop of the nodes (:class:`VirtualTable`, the planner's
:class:`~impulse_ros.goal.TableGoals`: goals kept per object, ordered, placed one at a time).
Counted over the trials, noise-free and on the real table (the tracker and the unknown table
of ``bench_real_table.py``, learning on): trials with every object placed (%), objects placed
(%), strikes per placed object, placed objects disturbed (struck back after another object's
strike pushed them off their goal; target 0 noise-free), unplanned contacts (target 0
noise-free) and the wall time of the planner's steps that sent a strike, per strike (median,
90th percentile), with what the objects that were not placed ended on.

    python benchmarks/bench_rearrange.py [--trials N] [--seed S]
"""
from __future__ import annotations

import argparse
from collections import Counter
import math
import os
import statistics
import sys
import time

from impulse_ros import config
from impulse_ros.goal import GoalState
from impulse_ros.virtual_table import AT_ONCE, VirtualTable
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from bench_scene import BOUNDS, DEFAULTS, TRACKER, UNKNOWN_TABLE  # noqa: E402, I100

OBJECTS = ('puck', 'n1', 'n2', 'n3')
R = 0.03165
#: [s] of simulated time a trial may take (four goals, each a few strikes).
TRIAL_TIME = 400.0


def _spread(rng, count, apart):
    """Return ``count`` random points on the table, ``apart`` [m] from each other."""
    out = []
    while len(out) < count:
        x = rng.uniform(BOUNDS[0] + 0.1, BOUNDS[2] - 0.1)
        y = rng.uniform(BOUNDS[1] + 0.1, BOUNDS[3] - 0.1)
        if all(math.hypot(x - px, y - py) > apart for px, py in out):
            out.append((x, y))
    return out


def layout(rng):
    """Return parameter values of the table with the four objects at random, and the goals."""
    starts = _spread(rng, len(OBJECTS), 0.15)
    values = {'table.bounds': list(BOUNDS), 'object.radius': R,
              'neighbours.names': list(OBJECTS[1:]),
              'sim.initial_x': starts[0][0], 'sim.initial_y': starts[0][1]}
    for name, (x, y) in zip(OBJECTS[1:], starts[1:]):
        for spec in config.neighbour_specs(name):
            values[spec.name] = spec.default
        values.update({f'neighbours.{name}.radius': R, f'neighbours.{name}.initial_x': x,
                       f'neighbours.{name}.initial_y': y})
    goals = [(x, y, rng.uniform(-math.pi, math.pi)) for x, y in _spread(rng, len(OBJECTS), 0.15)]
    return values, dict(zip(OBJECTS, goals))


class _Timed(VirtualTable):
    """The virtual table, timing the planner's steps that sent a strike."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.strike_times, self._sent = [], False

    def _on_strike(self, command):
        self._sent = True
        super()._on_strike(command)

    def step(self):
        self._sent = False
        t = time.perf_counter()
        super().step()
        if self._sent:
            self.strike_times.append(time.perf_counter() - t)


def trial(values, goals, noisy):
    """Run one trial; return its counts."""
    planner = dict(DEFAULTS, **values, **{'planner.learn': noisy})
    sim = dict(DEFAULTS, **values, **(TRACKER if noisy else {}),
               **(UNKNOWN_TABLE if noisy else {}))
    vt = _Timed(planner, sim, preparer=AT_ONCE)    # as the node's own thread prepares
    for name, goal in goals.items():
        vt.goals.on_goal(name, vt.t, f'{name}-goal', *goal)
    while vt.t < TRIAL_TIME:
        vt.step()
        logics = vt.goals.logics
        if all(logics[n].task.state.terminal for n in goals) and not vt.goals.moving_besides(None):
            vt.settle(0.3)                       # a displaced object would be struck back now
            if all(logics[n].task.state.terminal for n in goals):
                break
    cfg = vt.goals.first.config
    placed = [n for n in goals if vt.goals.logics[n].task.state is GoalState.SUCCEEDED and
              _within(vt.puck.state_of(n)[0], goals[n], cfg)]
    ends = Counter(vt.goals.logics[n].task.reason.split(';')[0].split(':')[0]
                   for n in goals if n not in placed)
    restores = sum(1 for s in vt.status_log if '-restore' in s.goal_id and
                   s.state is GoalState.PLANNING and s.reason.startswith('restoring'))
    return {'placed': placed, 'strikes': _strikes(vt), 'restores': restores,
            'unplanned': vt.unplanned, 'times': vt.strike_times, 'ends': ends,
            'all': len(placed) == len(goals)}


def _strikes(vt):
    """Return the strikes the trial struck (each task counted once)."""
    seen = {}
    for task in vt.statuses:
        seen[id(task)] = task.strikes
    return sum(seen.values())


def _within(pose, goal, cfg):
    return math.hypot(pose.x - goal[0], pose.y - goal[1]) <= cfg.position_tolerance and \
        abs(math.atan2(math.sin(pose.theta - goal[2]), math.cos(pose.theta - goal[2]))) <= \
        cfg.angle_tolerance


def run(label, trials, seed, noisy):
    """Run ``trials`` trials; print the counts; return the placed-disturbed and contact counts."""
    rng = np.random.default_rng(seed)
    rows = [trial(*layout(rng), noisy) for _ in range(trials)]
    objects = trials * len(OBJECTS)
    placed = sum(len(r['placed']) for r in rows)
    strikes = sum(r['strikes'] for r in rows)
    times = sorted(t for r in rows for t in r['times'])
    disturbed = sum(r['restores'] for r in rows)
    unplanned = sum(r['unplanned'] for r in rows)
    print(f'{label}: every object placed in {sum(r["all"] for r in rows)}/{trials} trials '
          f'({100.0 * sum(r["all"] for r in rows) / trials:.0f} %); objects placed '
          f'{placed}/{objects} ({100.0 * placed / objects:.1f} %), '
          f'{strikes / max(placed, 1):.2f} strikes per placed object; placed objects disturbed '
          f'{disturbed}; unplanned contacts {unplanned} in {strikes} strikes; planning per '
          f'strike median {statistics.median(times) * 1e3:.0f} ms, 90th percentile '
          f'{np.percentile(times, 90) * 1e3:.0f} ms')
    ends = sum((r['ends'] for r in rows), Counter())
    for reason, count in ends.most_common(5):
        print(f'    {count:3d} × not placed: {reason}')
    return disturbed, unplanned


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument('--trials', type=int, default=50)
    parser.add_argument('--seed', type=int, default=5)
    args = parser.parse_args(argv)
    clean = run('noise-free', args.trials, args.seed, noisy=False)
    run('real table (tracker, unknown table, learning)', args.trials, args.seed, noisy=True)
    met = clean == (0, 0)
    print(f'targets (noise-free: placed objects disturbed 0, unplanned contacts 0): '
          f'{"met" if met else "NOT met"}')
    return 0 if met else 1


if __name__ == '__main__':
    sys.exit(main())
