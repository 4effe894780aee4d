"""
Reachable sets: which goals one strike reaches directly, off a cushion, by a carom, by any.

The paper's last open question (§6): does striking one object with another add anything?
Over a grid of goal poses on an air-hockey table, each goal is asked four times, with the
scene's exact models and no errors: is there one clear strike that brings the object to
rest there directly (:func:`~..mechanics.shapes.single_strike_for`, held to
:func:`~..mechanics.scene.check_strike`), by a bank shot off one or two cushions
(:func:`~..mechanics.scene.shots.plan_bank_shots`), by a carom with a neighbour as the cue
(:func:`~..mechanics.scene.shots.plan_caroms`), or by any of them?  Twice: with a striker
that reaches the whole table, and with one that reaches the third of it nearest the robot
(``x ≤ x_min + L/3``).  Where several modes reach a goal, the error bounds of their strikes
under :data:`STUDY_ERRORS` are compared (the direct one proved, §5.3; through a contact
sampled at the corners of the error box).

``python -m impulse_ros.atlas.reachable`` prints the shares and the bound ratios;
``impulse-plot --only reachable_sets`` draws ``reachable_sets.png``.  Goals are spread over
processes (one per core); the answer does not depend on how many.
"""
from __future__ import annotations

import argparse
from concurrent.futures import ProcessPoolExecutor
from dataclasses import replace
import math
import os
import sys

import numpy as np

from .. import config
from ..mechanics import ErrorModel, InfeasibleStrike, Pose2D
from ..mechanics.scene import check_strike
from ..mechanics.scene.clearance import check_start
from ..mechanics.scene.shots import plan_bank_shots, plan_caroms, play_shot, ShotRefused
from ..mechanics.shapes import error_bounds_for, single_strike_for

__all__ = ['MODES', 'STUDY_ERRORS', 'study', 'study_values', 'summary', 'third_reach', 'main']

#: The modes asked for each goal, in the order of the figure's columns.
MODES = ('direct', 'bank', 'carom', 'any')
#: The errors the bounds are compared under: μ ± 5 %, striker speed ± 2 %, direction ± 0.01 rad.
STUDY_ERRORS = ErrorModel(friction_spread=0.05, speed_error=0.02, direction_error=0.01)
#: The study's table: the shipped air-hockey table, the puck at the origin, a second puck
#: (the cue a carom strikes) near the robot's end and a post beside the middle.
LAYOUT = {'ring': ('ring', 0.03165, 0.03, -0.55, 0.1), 'post': ('disc', 0.02, 0.05, 0.25, 0.0)}


def study_values():
    """Return the study's parameter values: the shipped air-hockey table and :data:`LAYOUT`."""
    values = config.load_yaml([config.default_config(), config.default_config('air_hockey.yaml')])
    values['neighbours.names'] = list(LAYOUT)
    for name, (support, radius, mass, x, y) in LAYOUT.items():
        for spec in config.neighbour_specs(name):
            values.setdefault(spec.name, spec.default)
        values.update({f'neighbours.{name}.support': support,
                       f'neighbours.{name}.radius': radius, f'neighbours.{name}.mass': mass,
                       f'neighbours.{name}.initial_x': x, f'neighbours.{name}.initial_y': y,
                       f'neighbours.{name}.initial_theta': 0.0})
    return values


def third_reach(table):
    """Return the reach polygon of the third of ``table`` with the least x (the robot's end)."""
    x0, y0, x1, y1 = table.bounds
    xr = x0 + (x1 - x0) / 3.0
    return ((x0, y0), (xr, y0), (xr, y1), (x0, y1))


def _goals(table, step, angles, clearance):
    """Return the grid of goal poses over ``table``, ``clearance`` [m] in from the cushions."""
    x0, y0, x1, y1 = table.bounds
    xs = np.arange(x0 + clearance, x1 - clearance + 1e-9, step)
    ys = np.arange(y0 + clearance, y1 - clearance + 1e-9, step)
    yaws = [2.0 * math.pi * k / angles for k in range(angles)]
    return [(float(x), float(y), t) for t in yaws for y in ys for x in xs]


def _ask(obj, striker, start, goal, world, tol):
    """Return {mode: bounds or None} for one goal in one world (None: that mode cannot)."""
    out = {}
    try:
        plan = single_strike_for(obj, striker, start, goal)
        clear = check_strike(obj, striker, plan, ErrorModel(), world).clear
        out['direct'] = error_bounds_for(obj, striker, plan, STUDY_ERRORS) if clear else None
    except (InfeasibleStrike, ValueError):
        out['direct'] = None
    for mode, planner in (('bank', plan_bank_shots), ('carom', plan_caroms)):
        try:
            shot, _ = planner(obj, striker, start, goal, ErrorModel(), world, angle_tolerance=tol)
        except (ShotRefused, ValueError):
            out[mode] = None
            continue
        # The same shot's bounds under the errors (None when a corner would touch anything).
        out[mode] = _shot_bounds(obj, striker, start, world, shot)
    return out


def _shot_bounds(obj, striker, start, world, shot):
    """Return the shot's position bound under :data:`STUDY_ERRORS` (inf: not clear then)."""
    bodies = {shot.struck: world.neighbours[shot.struck]} if shot.struck in (
        world.neighbours or {}) else {}
    bodies['object'] = (obj, start)
    rest = replace(world, neighbours={n: v for n, v in world.neighbours.items()
                                      if n not in bodies})
    verdict, bounds = play_shot(shot, striker, STUDY_ERRORS, rest, bodies)
    return bounds if verdict.clear else math.inf


def _chunk(values, goals):
    """Return rows for ``goals``: position [m] and per world and mode the bound (nan: none)."""
    obj = config.make_object(values).warm_up()
    striker = config.make_striker(values)
    start = Pose2D(values['sim.initial_x'], values['sim.initial_y'], values['sim.initial_theta'])
    full = config.make_world(values, config.neighbours_at_start(values))
    worlds = {'full': full, 'third': replace(full, reach=third_reach(full.table))}
    tol = values['goal.angle_tolerance']
    rows = []
    for g in goals:
        goal = Pose2D(*g)
        row = {'x_m': g[0], 'y_m': g[1], 'theta_rad': g[2]}
        if _blocked_goal(obj, goal, full):
            rows.append(None)
            continue
        for label, world in worlds.items():
            for mode, b in _ask(obj, striker, start, goal, world, tol).items():
                row[f'{label}_{mode}_m'] = math.nan if b is None else (
                    math.inf if b is math.inf else b.position)
        rows.append(row)
    return rows


def _blocked_goal(obj, goal, world):
    """Whether the object cannot rest at ``goal`` at all (on a neighbour, at the start)."""
    return check_start(obj, goal, world) < world.margin or math.hypot(goal.x, goal.y) < 0.05


def study(values=None, step=0.1, angles=1, workers=None):
    """
    Return the study's rows (one dict per goal a body can rest at) over the table's grid.

    Each row holds x_m, y_m, theta_rad and, per world ('full', 'third') and mode, the
    position bound [m] under :data:`STUDY_ERRORS` of the mode's strike (nan: the mode cannot
    reach the goal; inf: it can, but some error would touch a neighbour).
    """
    values = values or study_values()
    table = config.make_world(values, {}).table
    goals = _goals(table, step, angles, 0.06)
    workers = workers or os.cpu_count() or 1
    parts = [goals[k::workers] for k in range(workers)]
    if workers == 1:
        done = [_chunk(values, parts[0])]
    else:
        with ProcessPoolExecutor(workers) as pool:
            done = list(pool.map(_chunk, [values] * workers, parts))
    order = {g: i for i, g in enumerate(goals)}
    rows = [r for part in done for r in part if r is not None]
    return sorted(rows, key=lambda r: order[(r['x_m'], r['y_m'], r['theta_rad'])])


def reached(row, world, mode):
    """Whether ``mode`` reaches the row's goal in ``world`` ('any': one of the three does)."""
    if mode == 'any':
        return any(reached(row, world, m) for m in MODES[:-1])
    return not math.isnan(row[f'{world}_{mode}_m'])


def summary(rows):
    """Return the shares {world: {mode: share}} and the bound ratios through each contact."""
    shares = {w: {m: sum(reached(r, w, m) for r in rows) / len(rows) for m in MODES}
              for w in ('full', 'third')}
    ratios = {}
    for mode in ('bank', 'carom'):
        both = [r[f'full_{mode}_m'] / r['full_direct_m'] for r in rows
                if reached(r, 'full', mode) and reached(r, 'full', 'direct')
                and r['full_direct_m'] > 0.0]
        ratios[mode] = both
    return shares, ratios


def _print(rows, out=None):
    out = out or sys.stdout
    shares, ratios = summary(rows)
    print(f'{len(rows)} goals on the table', file=out)
    for world, label in (('full', 'striker reaches the whole table'),
                         ('third', 'striker reaches the third nearest the robot')):
        cells = ', '.join(f'{m} {100.0 * s:.1f} %' for m, s in shares[world].items())
        print(f'  {label}: {cells}', file=out)
        only = {m: sum(reached(r, world, m) and not any(
            reached(r, world, o) for o in MODES[:-1] if o != m) for r in rows) / len(rows)
            for m in MODES[:-1]}
        print('    reached by that mode alone: ' + ', '.join(
            f'{m} {100.0 * s:.1f} %' for m, s in only.items()), file=out)
    for mode, rs in ratios.items():
        finite = [r for r in rs if math.isfinite(r)]
        if not finite:
            print(f'  {mode}: no goal reached both ways', file=out)
            continue
        q = np.percentile(finite, [50, 90])
        through = 'cushion' if mode == 'bank' else 'carom'
        print(f'  error bound through a {through}: {q[0]:.1f}× the direct strike bound '
              f'(median), {q[1]:.1f}× (90th percentile) over {len(finite)} goals both reach; '
              f'{len(rs) - len(finite)} more where an error would touch a neighbour', file=out)


def main(argv=None):
    """Print the study's shares and bound ratios (``python -m impulse_ros.atlas.reachable``)."""
    ap = argparse.ArgumentParser(prog='python -m impulse_ros.atlas.reachable',
                                 description=__doc__.split('\n\n')[0].strip())
    ap.add_argument('--step', type=float, default=0.1, help='grid step in x and y [m]')
    ap.add_argument('--angles', type=int, default=1, help='goal orientations')
    ap.add_argument('--workers', type=int, default=None, help='processes (default: cores)')
    args = ap.parse_args(argv)
    rows = study(step=args.step, angles=args.angles, workers=args.workers)
    _print(rows)
    return 0


if __name__ == '__main__':
    sys.exit(main())
