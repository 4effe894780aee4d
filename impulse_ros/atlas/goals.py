"""
The atlas's work, without Dask: the grid of goals, its chunks, and one goal's answers.

A chunk is a list of (index, goal) pairs; :func:`evaluate_chunk` answers each goal from the
parameter values alone (it builds the object, striker, error model and world itself, once per
process, so a worker on another machine needs nothing but the values), each goal on fresh
copies of the bodies (nothing remembered of another goal), and every random draw of a goal is
seeded by (seed, goal index): the answers do not depend on the chunking or on which worker
ran them.  Units are in the column names: ``_m``, ``_rad``, ``_mps`` (m/s).
"""
from __future__ import annotations

import dataclasses
import functools
import math

import numpy as np

from .. import config
from ..mechanics import InfeasibleStrike, Pose2D, wrap_angle
from ..mechanics.scene import Blocked, plan_goal_in_world
from ..mechanics.scene.shots import unplanned
from ..mechanics.shapes import prepare_plans
from ..sim import SimulatedPuck
from ..sim.puck import PUCK

__all__ = ['COLUMNS', 'MAX_GOALS', 'chunks', 'default_region', 'evaluate_chunk', 'grid', 'warm_up',
           'world_of']

#: The atlas's columns, in order, with their types ('f' float, 'i' int, 's' text).
COLUMNS = (('goal', 'i'), ('x_m', 'f'), ('y_m', 'f'), ('theta_rad', 'f'),
           ('single', 's'), ('single_case', 's'), ('multi', 's'), ('strikes_bound', 'i'),
           ('expected_strikes', 'f'), ('strikes_p99', 'i'), ('strikes', 'i'),
           ('striker_speed_mps', 'f'), ('mode', 's'), ('success', 'f'), ('reason', 's'))
SQUARE = 1.2   #: [m] side of the default region on an endless table, centred on the start
#: Most goals a grid may hold (the shipped table at 2 cm × 16 yaws is 81 536; each goal costs
#: memory before the first is planned).
MAX_GOALS = 2_000_000


def default_region(values, start: Pose2D):
    """Return (x_min, y_min, x_max, y_max) [m]: the table, or a square round the start."""
    world = world_of(values)
    if world.table is not None:
        return tuple(world.table.bounds)
    h = 0.5 * SQUARE
    return (start.x - h, start.y - h, start.x + h, start.y + h)


def grid(region, step, angles):
    """
    Return the goals of a grid: positions every ``step`` [m] inside ``region``, ``angles`` yaws.

    Positions are the centres of the ``step`` cells that fit (a goal on a cushion is not a
    goal); the yaws are 2πk/angles wrapped to (−π, π], 0 first.  Ordered by yaw, then y, x.
    """
    x0, y0, x1, y1 = region
    if not (step > 0.0 and x1 > x0 and y1 > y0 and angles >= 1):
        raise ValueError(f'the grid needs step > 0, a region of positive size and angles ≥ 1; '
                         f'got step {step}, region {region}, angles {angles}')
    nx, ny = max(int((x1 - x0) / step + 1e-9), 1), max(int((y1 - y0) / step + 1e-9), 1)
    if nx * ny * angles > MAX_GOALS:
        raise ValueError(f'the grid (step {step:g} m, {angles} angles over {region}) holds '
                         f'{nx * ny * angles:.3g} goals, more than {MAX_GOALS}: a coarser '
                         f'step, fewer angles or a smaller region')
    xs = x0 + 0.5 * (x1 - x0 - (nx - 1) * step) + step * np.arange(nx)
    ys = y0 + 0.5 * (y1 - y0 - (ny - 1) * step) + step * np.arange(ny)
    yaws = [wrap_angle(2.0 * math.pi * k / angles) for k in range(angles)]
    return [Pose2D(float(x), float(y), th) for th in yaws for y in ys for x in xs]


def chunks(goals, size):
    """Split ``goals`` into chunks of ``size``: [[(index, goal), …], …], in order."""
    indexed = list(enumerate(goals))
    return [indexed[k:k + size] for k in range(0, len(indexed), size)]


def evaluate_chunk(values, start, items, mc=0, seed=0):
    """
    Answer every goal of a chunk; return the columns ({name: list}) of :data:`COLUMNS`.

    ``values``: the parameter values (:func:`config.load_yaml`); ``start``: (x, y, θ);
    ``items``: [(index, (x, y, θ))]; ``mc``: closed-loop Monte Carlo trials per goal (0: none,
    the success column is NaN).  Each goal is answered on fresh copies of the bodies
    (:meth:`~..mechanics.Body.fresh_copy`): what they built serves every chunk of the process,
    what they remember of other goals none.
    """
    models = _models(values)
    start = Pose2D(*start)
    rows = [evaluate_goal(_fresh(models), start, Pose2D(*goal), index, mc, seed)
            for index, goal in items]
    return {name: [r[name] for r in rows] for name, _ in COLUMNS}


def world_of(values):
    """Return the world the values describe: the table, the neighbours where they start."""
    return config.make_world(values, config.neighbours_at_start(values))


def warm_up(values):
    """
    Build in this process what every goal of ``values`` needs: tables, policy constants.

    Run once on every worker before the chunks (:func:`.run.run`), so that no chunk waits for
    it and the time of the chunks is the time of the goals.
    """
    m = _models(values)
    prepare_plans(m['obj'], m['striker'], m['model'])


def _models(values):
    """
    Return what planning needs from the values: object, striker, model, world, tolerances.

    Built once per process for the same values (:func:`_built`): a planar object's strike
    table takes 0.2–0.8 s, which every chunk paid again.
    """
    return _built(_frozen(values))


def _frozen(values):
    """Return the values as a hashable key: sorted (name, value) pairs, lists as tuples."""
    return tuple(sorted((k, tuple(v) if isinstance(v, list) else v) for k, v in values.items()))


@functools.lru_cache(maxsize=4)
def _built(key):
    """Build :func:`_models`'s dictionary from its key (a pure memo of the construction)."""
    values = {k: list(v) if isinstance(v, tuple) else v for k, v in key}
    return {'obj': config.make_object(values).warm_up(), 'striker': config.make_striker(values),
            'model': config.make_error_model(values, 'planner.error.'),
            'world': world_of(values),
            'tol': {'position_tolerance': values['goal.position_tolerance'],
                    'angle_tolerance': values['goal.angle_tolerance'],
                    'max_strikes': values['planner.max_strikes']},
            'values': values}


def _fresh(models):
    """Return ``models`` with fresh copies of the object and of the world's neighbours."""
    world = models['world']
    if world.neighbours:
        world = dataclasses.replace(world, neighbours={
            name: (body.fresh_copy(), pose) for name, (body, pose) in world.neighbours.items()})
    return dict(models, obj=models['obj'].fresh_copy(), world=world)


def plan(models, start, goal):
    """Return the planner's GoalPlan for ``goal`` from ``start`` (in the scene, if any)."""
    m = models
    return plan_goal_in_world(m['obj'], m['striker'], start, goal, m['model'], m['world'],
                              name=PUCK, **m['tol'])


def evaluate_goal(models, start, goal, index, mc=0, seed=0):
    """Return one goal's row: its verdicts, its plan, and with ``mc`` its success rate."""
    row = {'goal': index, 'x_m': goal.x, 'y_m': goal.y, 'theta_rad': goal.theta,
           'single': 'no', 'single_case': '', 'multi': 'no', 'strikes_bound': 0,
           'expected_strikes': math.nan, 'strikes_p99': 0, 'strikes': 0,
           'striker_speed_mps': math.nan, 'mode': '', 'success': math.nan, 'reason': ''}
    try:
        goal_plan = plan(models, start, goal)
    except Blocked as exc:
        row.update(mode='blocked', reason=str(exc), success=0.0 if mc else math.nan)
        return row
    except (InfeasibleStrike, ValueError, ArithmeticError) as exc:
        row.update(mode='none', reason=str(exc), success=0.0 if mc else math.nan)
        return row
    v = goal_plan.verdict
    row.update(single=v.single, single_case=v.single_case or '', multi=v.multi,
               strikes_bound=int(v.strikes_bound or 0),
               expected_strikes=math.nan if v.expected_strikes is None
               else float(v.expected_strikes),
               strikes_p99=int(v.strikes_p99 or 0), strikes=len(goal_plan.strikes),
               striker_speed_mps=float(goal_plan.strikes[0].strike.speed)
               if goal_plan.strikes else 0.0,   # a goal where the object lies needs none
               mode=goal_plan.mode, reason=v.reason)
    if mc:
        row['success'] = success_rate(models, start, goal, mc,
                                      np.random.SeedSequence([seed, index]))
    return row


def success_rate(models, start, goal, trials, seeds):
    """
    Return the share of ``trials`` closed-loop runs that end within tolerance.

    Each run is the planner's loop on the sim: plan from where the object lies, strike with
    errors drawn from the error model (the sim's, :class:`SimulatedPuck`), play the whole
    scene, again until ``max_strikes``; a run that touches anything no plan meant to touch
    fails.  ``seeds``: a ``numpy.random.SeedSequence`` (one child per trial).
    """
    m = models
    neighbours = dict(m['world'].neighbours or {})
    # One sim for every trial (its warm-up rehearses a strike): each trial puts every object
    # back where it started and draws from its own seed.
    puck = SimulatedPuck(m['obj'], m['striker'], start, m['model'])
    if not m['world'].empty:
        puck.set_surroundings(m['world'].table, neighbours, m['values']['scene.restitution'],
                              m['values']['scene.friction'])
    reached = 0
    for child in seeds.spawn(trials):
        puck.rng = np.random.default_rng(int(child.generate_state(1)[0]))
        puck.teleport(start)
        for name, (_, pose) in neighbours.items():
            puck.teleport(pose, name)
        puck.contacts = []
        reached += _one_run(m, puck, goal, m['tol'])
    return reached / trials


def _one_run(models, puck, goal, tol):
    """Return 1 when the closed loop on ``puck`` reaches ``goal`` untouched, else 0."""
    for _ in range(tol['max_strikes']):
        pose = puck.pose
        if pose.distance_to(goal) <= tol['position_tolerance'] and \
                pose.angle_error(goal) <= tol['angle_tolerance']:
            return 1
        try:
            first = plan(models, pose, goal).strikes[0]
            _, duration = puck.strike(0.0, first.strike.contact, first.strike.velocity)
        except (InfeasibleStrike, ValueError, ArithmeticError):
            return 0
        puck.advance(duration)
        if unplanned([c for _, c in puck.contacts], first.contacts):
            return 0
        puck.contacts = []
    pose = puck.pose
    return int(pose.distance_to(goal) <= tol['position_tolerance']
               and pose.angle_error(goal) <= tol['angle_tolerance'])
