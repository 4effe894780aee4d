"""
Benchmark: a scene's simulation (several bodies, cushions, impacts) against a small-step one.

Random scenes on an air-hockey table (1.96 × 1.04 m, cushions e 0.8 μ 0.2, object contacts
e 0.9 μ 0.1): 3–5 ring pucks with one struck at 0.5–3 m/s toward another, and scenes with a
barbell and a box among pucks.  For each, ``Scene.simulate`` is timed (median over the scenes
with at most five contacts, targets ≤ 5 ms for discs and ≤ 50 ms with barbells and polygons),
and on a spread of them the independent small-step reference of the tests
(``test/scene_brute_force.py``: fixed steps, bisection, a numerically integrated Routh impact)
plays the same scene: the largest difference of the rest poses, whether the contacts agree,
and the time ratio in this run.

Then the planner in a scene (``--goals``, default 100): random goals for the puck on the same
table with four ring pucks as neighbours at random (10 layouts; goals 0.1 m or more from the
cushions, where a striker head of 2 cm fits beside the puck all round), on the ROS-free loop of the
nodes (:class:`VirtualTable`), noise-free and on the real table (the tracker and the unknown
table of ``bench_real_table.py``, learning on): goals reached (of those a clear plan exists
for), strikes per goal, unplanned contacts (target 0 noise-free, ≤ 1 % with noise), neighbours
displaced, goals refused with their reasons; then the same on the real table with each goal
for any of the five objects (``neighbours/<name>/goal_pose``).

    python benchmarks/bench_scene.py [--scenes N] [--seed S] [--reference K] [--goals G]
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
from impulse_ros.mechanics import PlanarObject, Pose2D, SlidingObject
from impulse_ros.mechanics.scene import Scene, Table
from impulse_ros.virtual_table import VirtualTable
import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', 'test'))
import scene_brute_force as reference  # noqa: E402

BOUNDS = (-0.98, -0.52, 0.98, 0.52)
PUCK = SlidingObject(0.17, 0.03165, support='ring', friction=0.25)
BOX = PlanarObject.polygon([(-0.07, -0.03), (0.07, -0.03), (0.07, 0.03), (-0.07, 0.03)], 0.2)
BARBELL = PlanarObject.barbell(0.2, 0.15, 0.65, end_radius=0.02)


def _shapes(body):
    """Return the reference's own description of a body's contact geometry."""
    out = []
    for sh in body.contact_shapes():
        if hasattr(sh, 'r'):
            out.append(reference.circle(sh.x, sh.y, sh.r))
        else:
            out.append(reference.polygon(sh.vertices))
    return out


def random_scene(rng, bodies):
    """Place ``bodies`` at random without overlap; strike the first toward the second."""
    while True:
        scene = Scene(Table(BOUNDS, 0.8, 0.2), 0.9, 0.1)
        try:
            for k, body in enumerate(bodies):
                x = rng.uniform(BOUNDS[0] + 0.15, BOUNDS[2] - 0.15)
                y = rng.uniform(BOUNDS[1] + 0.15, BOUNDS[3] - 0.15)
                scene.add(f'b{k}', body, Pose2D(x, y, rng.uniform(-math.pi, math.pi)))
        except ValueError:
            continue
        a, b = scene.poses['b0'], scene.poses['b1']
        heading = math.atan2(b.y - a.y, b.x - a.x) + rng.uniform(-0.15, 0.15)
        speed = rng.uniform(0.5, 3.0)
        strike = {'b0': (speed * math.cos(heading), speed * math.sin(heading),
                         rng.uniform(-10.0, 10.0))}
        return scene, strike


def timed(scene, strike):
    """Return (seconds, outcome) of one simulation."""
    t = time.perf_counter()
    out = scene.simulate(strike)
    return time.perf_counter() - t, out


def compare(scene, strike):
    """Return (seconds of the reference, largest rest-pose difference [m], events agree)."""
    bodies = [(n, scene.bodies[n], scene.poses[n], _shapes(scene.bodies[n])) for n in scene.names]
    t = time.perf_counter()
    ref = reference.simulate(bodies, strike, scene.restitution, scene.friction,
                             table=(scene.table.bounds, scene.table.restitution,
                                    scene.table.friction))
    took = time.perf_counter() - t
    out = scene.simulate(strike)
    diff = max(math.hypot(out.poses[n].x - ref.poses[n][0], out.poses[n].y - ref.poses[n][1])
               for n in scene.names)
    same = [(e.kind, tuple(e.names)) for e in out.events] == \
        [(e['kind'], tuple(e['names'])) for e in ref.events]
    return took, diff, same


def run(label, make, n, n_reference, rng):
    """Time ``n`` scenes from ``make``; compare ``n_reference`` of them with the reference."""
    times, contacts, rows = [], [], []
    for i in range(n):
        scene, strike = random_scene(rng, make(rng))
        took, out = timed(scene, strike)
        if len(out.events) <= 5:
            times.append(took)
            contacts.append(len(out.events))
        if i < n_reference:
            ref_took, diff, same = compare(scene, strike)
            rows.append((took, ref_took, diff, same))
    med = statistics.median(times)
    print(f'{label}: simulate median {med * 1e3:.2f} ms (max {max(times) * 1e3:.1f} ms) over '
          f'{len(times)} scenes with ≤ 5 contacts (mean {statistics.mean(contacts):.1f})')
    if rows:
        ratio = statistics.median(r[1] / r[0] for r in rows)
        print(f'  against the small-step reference on {len(rows)} of them: largest rest-pose '
              f'difference {max(r[2] for r in rows):.2e} m, contacts agree in '
              f'{sum(r[3] for r in rows)}/{len(rows)}, the reference {ratio:.0f}× slower')
    return med


DEFAULTS = {s.name: s.default for s in
            config.OBJECT + config.PLANNER + config.SIM + config.SCENE}
TRACKER = {'sim.pose_noise.position': 5e-4, 'sim.pose_noise.angle': 5e-3,
           'sim.pose_dropout': 0.05, 'sim.publish_rate': 50.0}
UNKNOWN_TABLE = {'surface.friction': 0.32, 'striker.restitution': 0.35, 'striker.friction': 0.42}
NEIGHBOURS = ('n1', 'n2', 'n3', 'n4')


def layout(rng):
    """Parameter values of a table with four ring pucks at random, clear of the start."""
    values = {'table.bounds': list(BOUNDS), 'object.radius': 0.03165,
              'neighbours.names': list(NEIGHBOURS)}
    placed = [(0.0, 0.0)]
    for name in NEIGHBOURS:
        for spec in config.neighbour_specs(name):
            values[spec.name] = spec.default
        values[f'neighbours.{name}.radius'] = 0.03165
        while True:
            x, y = rng.uniform(BOUNDS[0] + 0.1, BOUNDS[2] - 0.1), \
                rng.uniform(BOUNDS[1] + 0.1, BOUNDS[3] - 0.1)
            if all(math.hypot(x - px, y - py) > 0.15 for px, py in placed):
                break
        placed.append((x, y))
        values[f'neighbours.{name}.initial_x'] = x
        values[f'neighbours.{name}.initial_y'] = y
    return values


def loop(label, goals, rng, noisy, subjects=('puck',)):
    """
    Run ``goals`` random goals over 10 layouts; print what the issue's table counts.

    Each goal is for one of ``subjects`` at random (the puck, or the neighbours too), clear of
    where every other object lies then.
    """
    per = max(goals // 10, 1)
    outcomes, refused, times = [], Counter(), []
    for _ in range(10):
        values = layout(rng)
        planner = dict(DEFAULTS, **values, **{'planner.learn': noisy})
        sim = dict(DEFAULTS, **values, **(TRACKER if noisy else {}),
                   **(UNKNOWN_TABLE if noisy else {}))
        vt = VirtualTable(planner, sim)
        vt.settle(0.5)
        for _ in range(per):
            subject = subjects[int(rng.integers(len(subjects)))]
            others = [vt.puck.state_of(n)[0] for n in ('puck', *NEIGHBOURS) if n != subject]
            while True:   # room for the striker's head all round (R + 2 r_s + margin < 0.1 m)
                gx, gy = rng.uniform(BOUNDS[0] + 0.1, BOUNDS[2] - 0.1), \
                    rng.uniform(BOUNDS[1] + 0.1, BOUNDS[3] - 0.1)
                if all(math.hypot(gx - p.x, gy - p.y) > 0.08 for p in others):
                    break
            t = time.perf_counter()
            out = vt.run_goal(gx, gy, rng.uniform(-math.pi, math.pi), subject=subject)
            times.append((time.perf_counter() - t) / max(out.strikes, 1))
            outcomes.append(out)
            if out.state.value != 'succeeded':
                refused[out.reason.split(';')[0]] += 1
            vt.settle(0.5)
    n = len(outcomes)
    ok = [o for o in outcomes if o.state.value == 'succeeded']
    blocked = [o for o in outcomes if o.reason.startswith('blocked')]
    contacts = sum(o.contacts for o in outcomes)
    strikes = sum(o.strikes for o in outcomes)
    print(f'{label}: {len(ok)}/{n - len(blocked)} reached of the goals with a clear plan '
          f'({len(blocked)} refused as blocked), {statistics.mean(o.strikes for o in ok):.2f} '
          f'strikes per reached goal; unplanned contacts {contacts} in {strikes} strikes '
          f'({100 * contacts / max(strikes, 1):.1f} %); other objects displaced in '
          f'{sum(o.displaced > 1e-6 for o in outcomes)} goals; wall time per strike median '
          f'{statistics.median(times) * 1e3:.0f} ms')
    for reason, count in refused.most_common(6):
        print(f'    {count:3d} × {reason}')
    return contacts / max(strikes, 1)


def region_figure():
    """Print the rest region against the position disc for the shipped puck (docs/scene.md)."""
    from impulse_ros.mechanics import error_bounds, ErrorModel, plan_strike, Striker
    puck = SlidingObject(0.17, 0.038, support='ring')
    plan = plan_strike(puck, Striker(), Pose2D(0.0, 0.0, 0.0), Pose2D(0.4, 0.1, 0.5))
    b = error_bounds(puck, Striker(), plan, ErrorModel(0.1, 0.05, 0.02))
    print(f'error region of a {plan.distance:.2f} m strike (μ ± 10 %, speed ± 5 %, direction '
          f'± 0.02 rad): disc radius {b.position * 1e3:.0f} mm, region '
          f'{(b.along[1] - b.along[0]) * 1e3:.0f} × {(b.across[1] - b.across[0]) * 1e3:.1f} mm '
          f'(along × across)')


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument('--scenes', type=int, default=60)
    parser.add_argument('--seed', type=int, default=3)
    parser.add_argument('--reference', type=int, default=5)
    parser.add_argument('--goals', type=int, default=100)
    args = parser.parse_args(argv)
    rng = np.random.default_rng(args.seed)
    region_figure()
    PUCK.warm_up()
    timed(*random_scene(rng, [PUCK, PUCK, PUCK]))    # the first slide builds the tables
    discs = run('3–5 ring pucks', lambda r: [PUCK] * int(r.integers(3, 6)), args.scenes,
                args.reference, rng)
    mixed = run('a barbell, a box and pucks',
                lambda r: [BARBELL, BOX] + [PUCK] * int(r.integers(1, 4)) if r.random() < 0.5
                else [BOX, BARBELL] + [PUCK] * int(r.integers(1, 4)), args.scenes // 2,
                args.reference, rng)
    ok = discs <= 5e-3 and mixed <= 50e-3
    print(f'targets (discs ≤ 5 ms, barbells and polygons ≤ 50 ms): {"met" if ok else "NOT met"}')
    if args.goals:
        clean = loop('noise-free', args.goals, rng, noisy=False)
        noisy = loop('real table (tracker, unknown table, learning)', args.goals, rng, True)
        every = loop('goals for any of the five objects, real table', args.goals, rng, True,
                     ('puck', *NEIGHBOURS))
        met = clean == 0.0 and noisy <= 0.01 and every <= 0.01
        print(f'targets (unplanned contacts 0 noise-free, ≤ 1 % with noise): '
              f'{"met" if met else "NOT met"}')
        ok = ok and met
    return 0 if ok else 1


if __name__ == '__main__':
    sys.exit(main())
