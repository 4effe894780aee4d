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

``--hostile`` (issue 15) runs instead, for each of ring, barbell and box, 50 goals on a hostile
table: a bad tracker (20 % outliers, 30 % dropouts, 0.1 s latency, σ 1 mm / 0.01 rad at
50 Hz), an unknown table (μ 0.36, e 0.28 against the planner's 0.25 / 0.5), a bump every ten
goals (the object teleported a few cm, any yaw, as ``sim/set_pose`` does) and the friction
raised ×1.25 (0.36 → 0.45) before goal 25, none of it told to the planner.  It prints per
object the share reached (target ≥ 95 %), strikes per goal, strikes that reached a moving
object (from the sim's truth), refusals by reason, exceptions (targets: none escaping the goal
logic, none caught by it), the learnt μ, e, μ_s with σ and their z-scores against the truth,
the estimator's rejected observations, and for μ the share of goals (from the fourth after the
change on) at which the truth lies within 1σ / 2σ / 3σ; then one PASS/FAIL line.

    python benchmarks/bench_real_table.py [--goals N] [--seed S] [--object ring|box|barbell]
    python benchmarks/bench_real_table.py --hostile [--goals N] [--seed S] [--object ...]
                                          [--plan-latency S]
"""
from __future__ import annotations

import argparse
from collections import Counter
import math
import statistics
import time
import traceback

from impulse_ros import config
from impulse_ros.mechanics import Pose2D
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


# -- the hostile table (issue 15) -------------------------------------------------------------
HOSTILE_TRACKER = {'sim.pose_noise.position': 1e-3, 'sim.pose_noise.angle': 0.01,
                   'sim.pose_dropout': 0.3, 'sim.pose_latency': 0.1, 'sim.pose_outliers': 0.2,
                   'sim.publish_rate': 50.0}
HOSTILE_TABLE = {'surface.friction': 0.36, 'striker.restitution': 0.28}
HOSTILE_GOALS = 50
BUMP_EVERY = 10               #: goals between bumps
BUMP = (0.02, 0.05)           #: [m] range of a bump's displacement (its yaw: any)
CHANGE_AT = 25                #: the friction changes before this goal (1-based)
CHANGE_FACTOR = 1.25          #: ... by this factor
SETTLE_AFTER_CHANGE = 3       #: goals after the change before μ's coverage counts
HOSTILE_REACHED = 0.95        #: target share reached


def bump(vt, rng):
    """Teleport the object a few cm in a random direction, to a random yaw."""
    pose = vt.puck.pose
    heading, dist = rng.uniform(-math.pi, math.pi), rng.uniform(*BUMP)
    target = Pose2D(pose.x + dist * math.cos(heading), pose.y + dist * math.sin(heading),
                    rng.uniform(-math.pi, math.pi))
    vt.bump(target)
    return target


def hostile_goal(vt, goal, record):
    """Run one goal; an exception out of the loop is recorded (and the run goes on)."""
    try:
        out = vt.run_goal(*goal)
    except Exception as exc:  # noqa: B902 - counted and reported, never swallowed silently
        record['escaped'].append(''.join(traceback.format_exception_only(type(exc), exc)))
        record['traces'].append(traceback.format_exc())
        return None
    if out.reason.startswith('internal error'):
        record['internal'].append(out.reason)
    return out


def run_hostile(shape, goals, seed, plan_latency):
    """One object on the hostile table; returns the figures."""
    planner = dict(DEFAULTS, **shape)
    sim = dict(DEFAULTS, **shape, **HOSTILE_TRACKER, **HOSTILE_TABLE)
    vt = VirtualTable(planner, sim, plan_latency=plan_latency)
    vt.settle(0.5)
    rng = np.random.default_rng(seed + 1)
    record = {'escaped': [], 'internal': [], 'traces': []}
    outcomes, estimates, truths = [], [], []
    mu = sim['surface.friction']
    for i, goal in enumerate(goals, start=1):
        if i == CHANGE_AT:
            mu *= CHANGE_FACTOR
            vt.set_table(friction=mu)
        if i > 1 and (i - 1) % BUMP_EVERY == 0:
            bump(vt, rng)
        outcomes.append(hostile_goal(vt, goal, record))
        estimates.append(vt.logic.estimator.estimate())
        truths.append(mu)
    truth = {'μ': mu, 'e': sim['striker.restitution'], 'μ_s': sim['striker.friction']}
    return {'vt': vt, 'outcomes': outcomes, 'estimates': estimates, 'truths': truths,
            'truth': truth, **record}


def coverage(estimates, truths, start):
    """Shares of the goals from ``start`` (0-based) at which the true μ is within 1, 2, 3 σ."""
    z = [abs(e.friction - t) / e.friction_sigma if e.friction_sigma > 0 else math.inf
         for e, t in zip(estimates[start:], truths[start:])]
    return [sum(x <= k for x in z) / max(len(z), 1) for k in (1, 2, 3)]


def report_hostile(name, fig, wall):
    """Print one object's block; returns whether it met the targets."""
    vt, outcomes = fig['vt'], fig['outcomes']
    n = len(outcomes)
    done = [o for o in outcomes if o is not None]
    reached = sum(o.state.value == 'succeeded' for o in done)
    strikes = statistics.mean(o.strikes for o in done) if done else math.nan
    by_key = Counter(r.key for r in vt.refusals)
    exceptions = len(fig['escaped']) + len(fig['internal'])
    print(f'{name}: reached {reached}/{n} ({reached / n:.0%}), strikes per goal {strikes:.2f}, '
          f'strikes at a moving object {vt.moving_strikes}, refusals '
          f'{dict(sorted(by_key.items())) or 0}, exceptions {len(fig["escaped"])} escaped + '
          f'{len(fig["internal"])} internal; {wall:.0f} s')
    est, truth = fig['estimates'][-1], fig['truth']
    rows = (('μ', est.friction, est.friction_sigma), ('e', est.restitution,
            est.restitution_sigma), ('μ_s', est.striker_friction, est.striker_friction_sigma))
    print('    learnt ' + '; '.join(
        f'{k} {v:.4f} ± {sd:.4f} (truth {truth[k]:.3g}, z {(v - truth[k]) / sd:+.2f})'
        if sd > 0 else f'{k} {v:.4f} (not learnt)' for k, v, sd in rows)
        + f'; {est.updates} updates')
    rejected = vt.logic.estimator.rejected
    print(f'    rejected observations: {dict(sorted(rejected.items())) or 0}')
    start = CHANGE_AT - 1 + SETTLE_AFTER_CHANGE
    c3 = 1.0
    if n > start:
        c1, c2, c3 = coverage(fig['estimates'], fig['truths'], start)
        print(f'    μ after the change (goals {start + 1}–{n}): truth within 1σ {c1:.0%}, '
              f'2σ {c2:.0%}, 3σ {c3:.0%}')
    honest = c3 == 1.0 and all(abs(v - truth[k]) <= 3.0 * sd for k, v, sd in rows if sd > 0)
    for key in sorted(by_key):
        print(f'    refused ({key}), e.g.: {next(r.text for r in vt.refusals if r.key == key)}')
    for reason in [o.reason for o in done if o.state.value != 'succeeded'][:3]:
        print(f'    not reached: {reason}')
    for text in (fig['escaped'] + fig['internal'])[:3]:
        print(f'    exception: {text.strip()[:300]}')
    return (reached / n >= HOSTILE_REACHED and exceptions == 0 and vt.moving_strikes == 0
            and honest)


def main_hostile(args):
    """Run ``--hostile``: every object (or ``--object``) on the hostile table."""
    goals = random_goals(args.goals or HOSTILE_GOALS, args.seed)
    names = [args.object] if args.object else ['ring', 'barbell', 'box']
    print(f'hostile table: {HOSTILE_TABLE}, tracker {HOSTILE_TRACKER}; bump every '
          f'{BUMP_EVERY} goals, μ ×{CHANGE_FACTOR} before goal {CHANGE_AT}; plan latency '
          f'{args.plan_latency:g} s; {len(goals)} goals, seed {args.seed}')
    verdicts = {}
    for name in names:
        t0 = time.perf_counter()
        fig = run_hostile(OBJECTS[name], goals, args.seed, args.plan_latency)
        verdicts[name] = report_hostile(name, fig, time.perf_counter() - t0)
    ok = all(verdicts.values())
    print(('PASS' if ok else 'FAIL') + f': reached ≥ {HOSTILE_REACHED:.0%}, no exception, no '
          'strike at a moving object, learnt values within 3σ at the end and μ within 3σ '
          f'from {SETTLE_AFTER_CHANGE} goals after the change on — '
          + ', '.join(f'{k} {"met" if v else "NOT met"}' for k, v in verdicts.items()))
    return 0 if ok else 1


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    ap.add_argument('--goals', type=int, default=None)
    ap.add_argument('--seed', type=int, default=7)
    ap.add_argument('--object', choices=sorted(OBJECTS), default=None)
    ap.add_argument('--hostile', action='store_true', help='the hostile table of issue 15')
    ap.add_argument('--plan-latency', type=float, default=0.0,
                    help='[s] of clock time each plan takes (--hostile only)')
    args = ap.parse_args(argv)
    if args.hostile:
        return main_hostile(args)
    args.goals = 100 if args.goals is None else args.goals
    args.object = args.object or 'ring'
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
