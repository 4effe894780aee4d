"""
Benchmark: a real table — unknown friction and restitution, a noisy tracker — learning off and on.

Runs the planner's goal logic against the simulated table on a fake clock
(:mod:`impulse_ros.virtual_table`: the same classes the two nodes wrap), so
hundreds of goals take seconds and every run is reproducible.  Scenarios:

* ``mismatch``: table μ 0.32, e 0.35, μ_s 0.42; planner at the shipped
  0.25 / 0.5 / 0.3; tracker σ 0.5 mm / 0.005 rad, 5 % dropouts at 50 Hz.
* ``double``: table μ 0.36, e 0.28 (the predicted distance is 2× too long).

For each: 100 random goals 0.1–0.6 m apart, learning off beside learning on.
Prints the share reached, strikes per goal (all, and after the first 5
goals), the share reached in one strike, strikes the sim refused (a moving
puck), non-terminal goals, and how fast the model converged.  Targets
(issue 10): ≥ 99 % reached; after 5 goals ≥ 80 % in one strike, mean ≤ 1.3.

``--object box`` or ``barbell`` runs the same table with a non-symmetric object (issue 11),
whose goals often need two strikes even on a known table: the targets are then ≥ 99 %
reached with learning on, and after 5 goals a mean within 10 % of the strikes the same goals
take with the true table known (measured in the same run).

    python benchmarks/bench_real_table.py [--goals N] [--seed S] [--object ring|box|barbell]
"""
from __future__ import annotations

import argparse
import math
import statistics
import time

from impulse_ros import config
from impulse_ros.virtual_table import VirtualTable
import numpy as np

DEFAULTS = {s.name: s.default for s in config.OBJECT + config.PLANNER + config.SIM}
TRACKER = {'sim.pose_noise.position': 5e-4, 'sim.pose_noise.angle': 5e-3,
           'sim.pose_dropout': 0.05, 'sim.publish_rate': 50.0}
SCENARIOS = {
    'mismatch': {'surface.friction': 0.32, 'striker.restitution': 0.35, 'striker.friction': 0.42},
    'double': {'surface.friction': 0.36, 'striker.restitution': 0.28},
}
OBJECTS = {
    'ring': {},
    'box': {'object.support': 'polygon', 'object.mass': 0.2},
    'barbell': {'object.support': 'barbell', 'object.mass': 0.2, 'object.length': 0.12,
                'object.mass_ratio': 0.3, 'object.radius': 0.02},
}
WARM_UP = 5   #: goals before the one-strike target applies
CONVERGED = 0.02   #: the model has converged once its gain (1 + e)²/μ stays this close


def random_goals(n, seed, box=1.0):
    """Goals 0.1–0.6 m from the previous one, inside ±box m, any yaw."""
    rng = np.random.default_rng(seed)
    out, x, y = [], 0.0, 0.0
    while len(out) < n:
        heading, dist = rng.uniform(-math.pi, math.pi), rng.uniform(0.1, 0.6)
        gx, gy = x + dist * math.cos(heading), y + dist * math.sin(heading)
        if abs(gx) <= box and abs(gy) <= box:
            out.append((gx, gy, rng.uniform(-math.pi, math.pi)))
            x, y = gx, gy
    return out


def gain(mu, e):
    """Rest distance per striker speed² of a sticking strike, up to a constant: (1 + e)²/μ."""
    return (1.0 + e) ** 2 / mu


def run(table, learn, goals, shape=None, known=False):
    """
    One configuration; returns the outcomes and the model's gain error after each goal.

    ``known``: the planner is given the true table (the baseline of the planar targets).
    """
    shape = shape or {}
    planner = dict(DEFAULTS, **shape, **{'planner.learn': learn}, **(table if known else {}))
    sim = dict(DEFAULTS, **shape, **TRACKER, **table)
    vt = VirtualTable(planner, sim)
    vt.settle(0.5)
    true_gain = gain(sim['surface.friction'], sim['striker.restitution'])
    outcomes, gain_errors = [], []
    for goal in goals:
        outcomes.append(vt.run_goal(*goal))
        est = vt.logic.estimator.estimate() if learn else None
        if est is None:
            mu, e = planner['surface.friction'], planner['striker.restitution']
        else:
            mu, e = est.friction, est.restitution
        gain_errors.append(abs(gain(mu, e) / true_gain - 1.0))
    return outcomes, gain_errors, vt


def report(name, learn, outcomes, gain_errors, vt, wall):
    """Print one row block; returns the figures as a dict."""
    n = len(outcomes)
    reached = sum(o.state.value == 'succeeded' for o in outcomes)
    later = outcomes[WARM_UP:]
    strikes_later = [o.strikes for o in later if o.state.value == 'succeeded']
    one = sum(o.strikes == 1 for o in later if o.state.value == 'succeeded')
    moving = sum('sliding' in r.text for r in vt.refusals)
    open_goals = sum(not o.state.terminal for o in outcomes)
    converged = next((i + 1 for i, g in enumerate(gain_errors)
                      if all(x < CONVERGED for x in gain_errors[i:])), None)
    figures = {
        'reached': reached / n, 'mean_strikes': statistics.mean(o.strikes for o in outcomes),
        'mean_strikes_later': statistics.mean(strikes_later) if strikes_later else math.nan,
        'one_strike_later': one / max(len(later), 1), 'moving': moving, 'open': open_goals,
        'refused': len(vt.refusals), 'converged': converged,
    }
    print(f'  learning {"on " if learn else "off"}: reached {reached}/{n} '
          f'({figures["reached"]:.0%}), strikes mean {figures["mean_strikes"]:.2f}; after '
          f'{WARM_UP} goals mean {figures["mean_strikes_later"]:.2f}, one strike '
          f'{figures["one_strike_later"]:.0%}; strikes at a moving puck {moving}; '
          f'non-terminal {open_goals}; {wall:.1f} s')
    if learn:
        est = vt.logic.estimator.estimate()
        print(f'      model μ {est.friction:.4f} ± {est.friction_sigma:.4f}, e '
              f'{est.restitution:.4f} ± {est.restitution_sigma:.4f}, μ_s '
              f'{est.striker_friction:.3f} ± {est.striker_friction_sigma:.3f}; gain within '
              f'{CONVERGED:.0%} from goal {converged} on, median error after goal 3 '
              f'{statistics.median(gain_errors[3:]):.2%}')
    failures = [o.reason for o in outcomes if o.state.value != 'succeeded']
    for reason in failures[:3]:
        print(f'      not reached: {reason}')
    return figures


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    ap.add_argument('--goals', type=int, default=100)
    ap.add_argument('--seed', type=int, default=7)
    ap.add_argument('--object', choices=sorted(OBJECTS), default='ring')
    args = ap.parse_args(argv)
    goals = random_goals(args.goals, args.seed)
    shape = OBJECTS[args.object]
    planar = bool(shape)
    ok = True
    for name, table in SCENARIOS.items():
        print(f'{name} ({args.object}): table ' + ', '.join(f'{k} {v}' for k, v in table.items()))
        rows = {}
        for learn in (False, True):
            t0 = time.perf_counter()
            outcomes, gain_errors, vt = run(table, learn, goals, shape)
            rows[learn] = report(name, learn, outcomes, gain_errors, vt, time.perf_counter() - t0)
        on = rows[True]
        ok &= on['reached'] >= 0.99 and on['moving'] == 0 and on['open'] == 0
        if planar:
            t0 = time.perf_counter()
            outcomes, gain_errors, vt = run(table, False, goals, shape, known=True)
            print('  the true table known:', end='')
            known = report(name, False, outcomes, gain_errors, vt, time.perf_counter() - t0)
            ok &= on['mean_strikes_later'] <= 1.1 * known['mean_strikes_later']
        elif name == 'mismatch':
            ok &= on['one_strike_later'] >= 0.8 and on['mean_strikes_later'] <= 1.3
        else:
            ok &= on['converged'] is not None and on['converged'] <= 3
        off = rows[False]
        print(f'  ratio off/on of mean strikes: '
              f'{off["mean_strikes"] / on["mean_strikes"]:.2f}×')
    print('targets met' if ok else 'targets NOT met')
    return 0 if ok else 1


if __name__ == '__main__':
    raise SystemExit(main())
