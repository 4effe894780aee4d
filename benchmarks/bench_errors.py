"""
Benchmark: the error analysis of a symmetric object's strike, on a spread of strikes.

Random strikes (three objects, three strikers, goals 0.05–0.8 m away in any direction with any
turn up to ±3 rad) under five error models (a learnt table's, wide and narrow boxes, a normal
model, a direction error of 0.3 rad): ``error_bounds`` per strike (median, 90th percentile),
against its 81 direction offsets played one at a time through the checked ``impact`` and
``slide`` (in the same run: the least a strike-by-strike sweep costs); then the §5.4 policy
constants of models not met before (``policy_constants``), and a plan under two learnt
models (``plan_goal``) once their constants are known: its strikes (what a strike waits for)
and with its report (the first strike's bounds and the verdict, deferred by ``GoalPlan``).

    python benchmarks/bench_errors.py [--strikes N] [--seed S]
"""
from __future__ import annotations

import argparse
import math
import statistics
import time

from impulse_ros import config
from impulse_ros.mechanics import (error_bounds, ErrorModel, impact, plan_goal, plan_strike,
                                   Pose2D, SlidingObject, Striker)
from impulse_ros.mechanics import policy
import numpy as np

MODELS = (ErrorModel(0.0029, 0.0, 0.0027), ErrorModel(0.1, 0.05, 0.02),
          ErrorModel(0.05, 0.02, 0.01, 'normal'), ErrorModel(0.0, 0.0, 0.3),
          ErrorModel(0.02, 0.01, 0.005))
#: The direction offsets of the analysis's sweep (``error_bounds(samples=81)``).
PLAYED = 81


def _bodies():
    values = config.load_yaml(config.default_config())
    objs = [config.make_object(values), SlidingObject(0.03, 0.03165, support='ring', friction=0.2),
            SlidingObject(0.05, 0.02, support='disc', friction=0.3)]
    strikers = [config.make_striker(values), Striker(friction=0.05, restitution=0.9),
                Striker(friction=0.8, restitution=0.2)]
    return [o.warm_up() for o in objs], strikers


def _cases(rng, count):
    objs, strikers = _bodies()
    start = Pose2D(0.1, -0.2, 0.3)
    out = []
    while len(out) < count:
        i = len(out)
        obj, striker, model = objs[i % 3], strikers[(i // 3) % 3], MODELS[i % len(MODELS)]
        d, h, turn = rng.uniform(0.05, 0.8), rng.uniform(-math.pi, math.pi), rng.uniform(-3, 3)
        goal = Pose2D(start.x + d * math.cos(h), start.y + d * math.sin(h), start.theta + turn)
        try:
            out.append((obj, striker, plan_strike(obj, striker, start, goal), model))
        except ValueError:            # outside the cone or above the speed limit
            continue
    return out


def _one_by_one(obj, striker, plan, model):
    """Play PLAYED strikes of the plan's direction range one at a time (the baseline)."""
    dmax = model.box().direction_error
    for delta in np.linspace(-dmax, dmax, PLAYED):
        c, s = math.cos(delta), math.sin(delta)
        x, y = plan.strike.velocity
        try:
            hit = impact(obj, striker, (plan.start.x, plan.start.y), plan.strike.contact,
                         (c * x - s * y, s * x + c * y), 1e-6)
        except ValueError:
            continue
        obj.slide(hit.speed, hit.omega)


def _timed(fn, *args):
    t = time.perf_counter()
    fn(*args)
    return time.perf_counter() - t


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument('--strikes', type=int, default=150)
    parser.add_argument('--seed', type=int, default=1)
    args = parser.parse_args(argv)
    cases = _cases(np.random.default_rng(args.seed), args.strikes)
    for case in cases[:10]:
        error_bounds(*case)             # warm: numpy's first calls
    ours = sorted(_timed(error_bounds, *c) for c in cases)
    base = sorted(_timed(_one_by_one, *c) for c in cases)
    med, p90 = statistics.median(ours), ours[int(0.9 * len(ours))]
    print(f'error_bounds over {len(cases)} random strikes: median {med * 1e3:.2f} ms, 90th '
          f'percentile {p90 * 1e3:.2f} ms; its {PLAYED} offsets played one at a time: '
          f'median {statistics.median(base) * 1e3:.2f} ms ({statistics.median(base) / med:.1f}x)')
    obj, striker = cases[0][0], cases[0][1]
    times = []
    for model in (ErrorModel(0.0029, 0.0, 0.0033), ErrorModel(0.01, 0.0, 0.0047),
                  ErrorModel(0.05, 0.02, 0.01)):
        times.append(_timed(policy.policy_constants, obj, striker, model))
    print(f'policy_constants of a new uniform model (21 shapes): median '
          f'{statistics.median(times) * 1e3:.1f} ms over {len(times)} models')
    cfg = config.make_goal_config(config.load_yaml(config.default_config()))
    tol = {'position_tolerance': cfg.position_tolerance, 'angle_tolerance': cfg.angle_tolerance,
           'max_strikes': cfg.max_strikes}
    goals = [Pose2D(0.3 + 0.02 * (i % 10), 0.1 * math.sin(i), 0.5 * math.cos(i))
             for i in range(20)]
    start = Pose2D(0.0, 0.0, 0.0)
    # A learnt table's model (one strike is within tolerance), and a wider one (the tracker's
    # σ in the direction error, an uncertain speed: the bound asks for an approach strike).
    for learnt in (ErrorModel(0.0029, 0.0, 0.0027), ErrorModel(0.004, 0.006, 0.0039)):
        plan_goal(obj, striker, start, goals[0], learnt, **tol)

        def strikes(goal, model=learnt):
            return plan_goal(obj, striker, start, goal, model, **tol)
        n = statistics.median(len(strikes(g).strikes) for g in goals)
        for what, fn in (('its strikes (what a strike waits for)', strikes),
                         ('with its report (bounds, verdict)', lambda g: strikes(g).resolve())):
            plans = sorted(_timed(fn, g) for g in goals)
            print(f'plan_goal under μ ±{learnt.friction_spread:g}, speed ±{learnt.speed_error:g}, '
                  f'direction ±{learnt.direction_error:g} rad (its constants known; a median '
                  f'{n:g} strikes), '
                  f'{what}, {len(goals)} goals of bench_loop.py: median '
                  f'{statistics.median(plans) * 1e3:.2f} ms, max {plans[-1] * 1e3:.2f} ms')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
