"""
Command-line planner: ``impulse-plan`` (or ``python -m impulse_ros.plan``).

Reads the parameter YAML the nodes read, plans from a start to a goal pose and
prints the plan: rotation branch, (v0, ω0), contact point and striker velocity
in the world frame, strikes needed, predicted rest pose, error bounds and the
performability verdict for the file's tolerances.  ``--json`` for machines.
"""

from __future__ import annotations

import json
import sys

from . import config
from .cli import OneLineParser
from .goal.logic import goal_problem
from .mechanics import InfeasibleStrike, Pose2D
from .mechanics.shapes import execute_for, plan_goal_for


def _pose(p):
    return {'x': p.x, 'y': p.y, 'theta': p.theta}


def build_plan(values, start, goal):
    """Return the plan as a JSON-ready dict (strikes replayed with the forward models)."""
    obj, striker = config.make_object(values), config.make_striker(values)
    model = config.make_error_model(values, 'planner.error.')
    tol_p, tol_a = values['goal.position_tolerance'], values['goal.angle_tolerance']
    out = {
        'frame_id': values['frame_id'],
        'start': _pose(start),
        'goal': _pose(goal),
        'tolerance': {'position': tol_p, 'angle': tol_a},
    }
    goal_plan = plan_goal_for(obj, striker, start, goal, model, position_tolerance=tol_p,
                              angle_tolerance=tol_a, max_strikes=values['planner.max_strikes'])
    pose, strikes = start, []
    for p, pose in zip(goal_plan.strikes, execute_for(obj, striker, start, goal_plan.strikes)):
        strikes.append(
            {
                'rotation': p.rotation,
                'branch': p.branch,
                'v0': p.v0,
                'omega0': p.omega0,
                'heading': p.heading,
                'contact': {'x': p.strike.contact[0], 'y': p.strike.contact[1]},
                'approach_heading': p.strike.heading,
                'striker_velocity': {'x': p.strike.velocity[0], 'y': p.strike.velocity[1]},
                'striker_speed': p.strike.speed,
                'energy': p.energy,
                'duration': p.duration,
                'predicted_rest': _pose(pose),
            }
        )
    b = goal_plan.bounds
    out.update(
        strikes_needed=len(strikes),
        strikes=strikes,
        predicted_rest=_pose(pose),
        single_strike={
            'feasible': goal_plan.single_strike is not None,
            'reason': goal_plan.single_strike_reason,
        },
        error_model={
            'friction_spread': model.friction_spread,
            'speed': model.speed_error,
            'direction': model.direction_error,
            'distribution': model.distribution,
        },
        object={'support': values['object.support']},
        error_bounds=None if b is None else {
            'position': b.position,
            'angle': b.angle,
            'distance_range': list(b.distance_range),
            'rotation_range': list(b.rotation_range),
            'proved': b.proved,
        },
        performability={
            'single': goal_plan.verdict.single,
            'single_case': goal_plan.verdict.single_case,
            'multi': goal_plan.verdict.multi,
            'strikes_bound': goal_plan.verdict.strikes_bound,
            'expected_strikes': goal_plan.verdict.expected_strikes,
            'strikes_p99': goal_plan.verdict.strikes_p99,
            'reason': goal_plan.verdict.reason,
        },
    )
    return out


def format_plan(plan):
    lines = [
        f"plan in frame {plan['frame_id']}: "
        f"({plan['start']['x']:+.4f}, {plan['start']['y']:+.4f}, {plan['start']['theta']:+.4f}) → "
        f"({plan['goal']['x']:+.4f}, {plan['goal']['y']:+.4f}, {plan['goal']['theta']:+.4f})",
        f"strikes needed: {plan['strikes_needed']}"
        + (
            ''
            if plan['single_strike']['feasible']
            else f"  (no single strike: {plan['single_strike']['reason']})"
        ),
    ]
    for i, s in enumerate(plan['strikes'], 1):
        r = s['predicted_rest']
        lines += [
            f"strike {i}: α = {s['rotation']:+.5f} rad (branch {s['branch']:+d}), "
            f"v0 = {s['v0']:.5f} m/s along {s['heading']:+.4f} rad, ω0 = {s['omega0']:+.4f} rad/s",
            f"  contact ({s['contact']['x']:+.5f}, {s['contact']['y']:+.5f}) m, approach heading "
            f"{s['approach_heading']:+.4f} rad, striker velocity "
            f"({s['striker_velocity']['x']:+.4f}, "
            f"{s['striker_velocity']['y']:+.4f}) m/s = {s['striker_speed']:.4f} m/s",
            f"  rest at ({r['x']:+.5f}, {r['y']:+.5f}, {r['theta']:+.5f}) after "
            f"{s['duration']:.3f} s",
        ]
    b, v, m = plan['error_bounds'], plan['performability'], plan['error_model']
    if b is not None:
        spread = '±' if m['distribution'] == 'uniform' else 'σ '
        box = '' if m['distribution'] == 'uniform' else ', bounds at ±3σ'
        box += '' if b['proved'] else ', sampled'
        lines.append(f"error bounds of the first strike (μ {spread}{m['friction_spread']:.1%}, "
                     f"speed {spread}{m['speed']:.1%}, direction {spread}{m['direction']:.3g} "
                     f"rad{box}): ±{b['position'] * 1000:.2f} mm, ±{b['angle']:.4f} rad")
    lines += [
        f"performability for ±{plan['tolerance']['position'] * 1000:g} mm, "
        f"±{plan['tolerance']['angle']:g} rad: "
        f"one strike {v['single']}, several strikes {v['multi']}"
        + (f" (≤ {v['strikes_bound']} strikes)" if v['multi'] == 'yes' else '')
        + (f" (expected ≤ {v['expected_strikes']:.2f}, 99 % within {v['strikes_p99']})"
           if v['multi'] == 'eventually' else '')
        + f" — {v['reason']}",
    ]
    return '\n'.join(lines)


def main(argv=None):
    ap = OneLineParser(prog='impulse-plan', description=__doc__.splitlines()[0])
    ap.add_argument(
        '--params-file', default=None, help='parameter YAML read by the nodes (default: shipped)'
    )
    ap.add_argument(
        '--start',
        nargs=3,
        type=float,
        metavar=('X', 'Y', 'THETA'),
        default=None,
        help='start pose [m m rad] (default: sim.initial_* of the file)',
    )
    ap.add_argument(
        '--goal',
        nargs=3,
        type=float,
        metavar=('X', 'Y', 'THETA'),
        required=True,
        help='goal pose [m m rad]',
    )
    ap.add_argument('--json', action='store_true', help='print JSON')
    args = ap.parse_args(argv)
    try:
        values = config.load_yaml(args.params_file or config.default_config())
        s = args.start or [
            values['sim.initial_x'],
            values['sim.initial_y'],
            values['sim.initial_theta'],
        ]
        for what, pose in (('start', s), ('goal', args.goal)):
            problem = goal_problem(*pose, what=what)
            if problem:
                raise ValueError(f'--{what}: {problem}')
        start, goal = Pose2D(*s), Pose2D(*args.goal)
        plan = build_plan(values, start, goal)
    except (ValueError, InfeasibleStrike) as exc:
        print(f'impulse-plan: error: {exc}', file=sys.stderr)
        return 2
    print(json.dumps(plan, indent=2) if args.json else format_plan(plan))
    return 0


if __name__ == '__main__':
    sys.exit(main())
