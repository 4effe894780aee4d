"""
Learning the contacts from shots: how fast the cushions' and the objects' e and μ converge.

Random clear one-cushion bank shots (a ring puck on an air-hockey table) and caroms (one puck
struck into another) are planned on what the estimator believes, played by the scene's
simulation with the true contacts (cushion e 0.65, μ 0.3 against a prior of 0.8, 0.2; objects
e 0.75, μ 0.15 against 0.9, 0.1), and their rests, with tracker noise (0.2 mm, 2 mrad), fed to
:class:`~impulse_ros.goal.contacts.ContactEstimator`.  Printed after 1, 3 and all shots: each
estimate's error, its σ, and the error in σ; and the median update time.  The prior's error is
the baseline.  Usage: ``bench_contacts.py [shots] [seed]`` (default 12 shots, seed 1).
"""
import math
import statistics
import sys
import time

from impulse_ros.goal.contacts import ContactEstimator, ShotNoise, ShotRecord
from impulse_ros.mechanics import ErrorModel, Pose2D, SlidingObject, Striker
from impulse_ros.mechanics.scene import shots
from impulse_ros.mechanics.scene import Table, World
import numpy as np

PUCK = SlidingObject(0.03, 0.03165, support='ring', friction=0.2).warm_up()
STRIKER = Striker()
PRIOR = World(Table((-0.98, -0.52, 0.98, 0.52), 0.8, 0.2), {}, 0.02, None, 0.005, 0.9, 0.1)
TRUTH = PRIOR.with_contacts((0.65, 0.3), (0.75, 0.15))
NOISE = ShotNoise(2e-4, 2e-3, 2e-4, 2e-3, 0.01, 0.01, 0.0, 0.005, 0.003)
CHECKPOINTS = (1, 3)


def bank_record(est, rng):
    """Return the record of a random clear bank shot planned on ``est``, or None."""
    start = Pose2D(rng.uniform(-0.6, 0.6), rng.uniform(-0.3, 0.3), rng.uniform(-3, 3))
    goal = Pose2D(rng.uniform(-0.6, 0.6), rng.uniform(-0.3, 0.3), 0.0)
    world = est.world(PRIOR, 0.0)
    try:
        shot, _ = shots.plan_bank_shots(PUCK, STRIKER, start, goal, ErrorModel(), world,
                                        angle_tolerance=math.pi, name='puck', cushions=(1,))
    except shots.ShotRefused:
        return None
    return ShotRecord(world, {'puck': (PUCK, start)}, 'puck', 'puck', STRIKER,
                      shot.plan.strike, shot.plan.contacts)


def carom_record(est, rng):
    """Return the record of a random carom planned on ``est``, or None."""
    cue = Pose2D(rng.uniform(-0.6, -0.2), rng.uniform(-0.3, 0.3), 0.0)
    start = Pose2D(cue.x + rng.uniform(0.15, 0.3), cue.y + rng.uniform(-0.1, 0.1), 0.0)
    goal = Pose2D(start.x + rng.uniform(0.1, 0.4), start.y + rng.uniform(-0.15, 0.15), 0.0)
    world = est.world(PRIOR, 0.0)
    try:
        shot = shots.carom(PUCK, cue, PUCK, start, goal, STRIKER, world,
                           angle_tolerance=math.pi, cue_name='cue', name='puck')
    except shots.ShotRefused:
        return None
    return ShotRecord(world, {'cue': (PUCK, cue), 'puck': (PUCK, start)}, 'cue', 'puck',
                      STRIKER, shot.plan.strike, shot.plan.contacts)


def observed(record, rng):
    """Return the target's true rest, with tracker noise."""
    out = shots.play_strike(TRUTH, record.bodies, record.struck, STRIKER, record.strike)
    p = out.poses[record.target]
    return Pose2D(p.x + rng.normal(0.0, 2e-4), p.y + rng.normal(0.0, 2e-4),
                  p.theta + rng.normal(0.0, 2e-3))


def run(label, make, indices, count, rng):
    """Learn from ``count`` shots of ``make``; print the checkpoints of ``indices``."""
    est = ContactEstimator((0.8, 0.2), (0.9, 0.1))
    truth = TRUTH.table.restitution, TRUTH.table.friction, TRUTH.restitution, TRUTH.friction
    names = ('e', 'μ')
    prior = est.values()
    print(f'{label}: prior error ' + ', '.join(
        f'{n} {abs(prior[j] - truth[j]):.3f}' for n, j in zip(names, indices)))
    times, learnt, rejected = [], 0, 0
    while learnt < count:
        record = make(est, rng)
        if record is None:
            continue
        t = time.perf_counter()
        why = est.update(record, observed(record, rng), NOISE)
        times.append(time.perf_counter() - t)
        if why is not None:
            rejected += 1
            continue
        learnt += 1
        if learnt in CHECKPOINTS or learnt == count:
            values, sigmas = est.values(), est.sigmas()
            print(f'  after {learnt:2d}: ' + ', '.join(
                f'{n} {values[j]:.4f} ± {sigmas[j]:.4f} (error {abs(values[j] - truth[j]):.4f}'
                f' = {abs(values[j] - truth[j]) / sigmas[j]:.1f}σ)'
                for n, j in zip(names, indices)))
    print(f'  {rejected} shots refused; update median {statistics.median(times) * 1e3:.0f} ms')


def main():
    count = int(sys.argv[1]) if len(sys.argv) > 1 else 12
    seed = int(sys.argv[2]) if len(sys.argv) > 2 else 1
    rng = np.random.default_rng(seed)
    run('cushion, from one-cushion bank shots', bank_record, (0, 1), count, rng)
    run('objects, from caroms', carom_record, (2, 3), count, rng)


if __name__ == '__main__':
    main()
