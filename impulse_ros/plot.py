"""
Figures of what the planner sees: ``impulse-plot [--out DIR]`` (the ``plot`` extra).

Reproduces the paper's Fig. 2 (rest distance and angle over the (v0, ω0)
plane for its disc: R = 0.05 m, M = 0.1 kg, μ = 0.25), Fig. 3 (level curves
through a goal and their intersection), Fig. 4 (the baseline bisection's
probes beside our solver's answer) and Fig. 6 (the impact cone with the
reachable region), plus a strike trajectory and a Monte Carlo scatter of rest
poses under the error model, with the computed bounds drawn over it.  The
last three use the object, striker and error model of the parameter file.
"""

from __future__ import annotations

from dataclasses import replace
import math
import os
import sys

import numpy as np

from . import config
from .cli import OneLineParser
from .mechanics import cone_limit, ErrorModel, InfeasibleStrike
from .mechanics import paper_bisection, PlanarObject, Pose2D
from .mechanics import SlidingObject
from .mechanics.shapes import error_bounds_for, monte_carlo_for, plan_goal_for, world_path
from .mechanics.symmetric.impact import striker_components

SIZE = (8.0, 6.0)  # inches; at DPI this is the stated pixel size
DPI = 100
PIXELS = (int(SIZE[0] * DPI), int(SIZE[1] * DPI))
#: Figures ``--only`` can pick, in the order they are drawn (fig6 only with one friction cone).
ONLY = ('fig2', 'fig3', 'fig4', 'trajectory', 'planar_slides', 'fig6', 'monte_carlo',
        'reachable_sets')
#: Figures drawn only when ``--only`` names them: a study of minutes, not a picture.
ASKED_FOR = ('reachable_sets',)


def paper_disc():
    return SlidingObject(0.1, 0.05, support='disc', friction=0.25)


def _plt():
    import matplotlib

    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    return plt


def _save(fig, out_dir, name):
    path = os.path.join(out_dir, name)
    fig.savefig(path, dpi=DPI)
    _plt().close(fig)
    return path


def _grid(obj, v_max, w_max, n=201):
    v = np.linspace(0.0, v_max, n)
    w = np.linspace(0.0, w_max, n)
    v_grid, w_grid = np.meshgrid(v, w)
    dist, rot = obj.slide_array(v_grid, w_grid)
    return v_grid, w_grid, dist, rot


def fig2(out_dir, obj, v_max=2.0, w_max=60.0):
    plt = _plt()
    v_grid, w_grid, dist, rot = _grid(obj, v_max, w_max)
    fig, axes = plt.subplots(1, 2, figsize=SIZE, constrained_layout=True)
    for ax, field, label in ((axes[0], dist, 'x_f [m]'), (axes[1], rot, 'θ_f [rad]')):
        cs = ax.contourf(v_grid, w_grid, field, levels=24, cmap='viridis')
        fig.colorbar(cs, ax=ax, label=label)
        ax.set_xlabel('v0 [m/s]')
        ax.set_ylabel('ω0 [rad/s]')
    axes[0].set_title('rest distance x_f(v0, ω0)')
    axes[1].set_title('rest rotation θ_f(v0, ω0)')
    fig.suptitle(f'Fig. 2: disc R={obj.radius} m, M={obj.mass} kg, μ={obj.friction}')
    return _save(fig, out_dir, 'fig2_rest_maps.png')


def _level_axes(ax, obj, d, alpha, margin=1.15):
    v_d = obj.solve_inverse(d, 0.0)[0]  # pure slide, eq. 27
    w_a = obj.solve_inverse(0.0, alpha)[1]  # pure spin, eq. 28
    v_grid, w_grid, dist, rot = _grid(obj, margin * v_d, margin * w_a)
    ax.contour(v_grid, w_grid, dist, levels=[d], colors='tab:blue')
    ax.contour(v_grid, w_grid, rot, levels=[alpha], colors='tab:orange')
    ax.axvline(v_d, color='tab:blue', ls=':', lw=1)
    ax.axhline(w_a, color='tab:orange', ls=':', lw=1)
    ax.plot([], [], color='tab:blue', label=f'x_f = {d} m  (bound v0 = {v_d:.3f} m/s, eq. 27)')
    ax.plot(
        [],
        [],
        color='tab:orange',
        label=f'θ_f = {alpha} rad  (bound ω0 = {w_a:.2f} rad/s, eq. 28)',
    )
    ax.set_xlabel('v0 [m/s]')
    ax.set_ylabel('ω0 [rad/s]')
    return v_d, w_a


def fig3(out_dir, obj, d, alpha):
    plt = _plt()
    fig, ax = plt.subplots(figsize=SIZE, constrained_layout=True)
    _level_axes(ax, obj, d, alpha)
    v0, w0 = obj.solve_inverse(d, alpha)
    ax.plot(v0, w0, 'k*', ms=14, label=f'intersection: v0={v0:.4f} m/s, ω0={w0:.3f} rad/s')
    ax.legend(loc='upper right')
    ax.set_title(f'Fig. 3: level curves through the goal d={d} m, α={alpha} rad')
    return _save(fig, out_dir, 'fig3_level_curves.png')


def fig4(out_dir, obj, d, alpha, tol):
    plt = _plt()
    trace = []
    vb, wb, probes = paper_bisection(obj, d, alpha, rtol=tol, trace=trace)
    fig, ax = plt.subplots(figsize=SIZE, constrained_layout=True)
    _level_axes(ax, obj, d, alpha)
    tr = np.array(trace)
    ax.scatter(
        tr[:, 0],
        tr[:, 1],
        c=np.arange(len(tr)),
        cmap='Greys',
        s=12,
        zorder=3,
        label=f'bisection probes ({probes} forward integrations, rtol {tol:g})',
    )
    ax.plot(vb, wb, 'rx', ms=12, mew=2, label=f'bisection: ({vb:.4f}, {wb:.3f})')
    v0, w0 = obj.solve_inverse(d, alpha)
    ax.plot(v0, w0, 'k*', ms=14, label=f'our solver (one table root find): ({v0:.4f}, {w0:.3f})')
    ax.legend(loc='upper right', fontsize=8)
    ax.set_title("Fig. 4: the paper's bisection beside our inverse solver")
    return _save(fig, out_dir, 'fig4_bisection.png')


def fig6(out_dir, obj, striker):
    plt = _plt()
    c = cone_limit(obj, striker) / obj.radius  # |ω0| ≤ c v0
    m, inertia, r = obj.mass, obj.inertia, obj.radius
    # Largest v0 the striker reaches on the cone's axis, to scale the axes.
    v_top = striker.max_speed * (1.0 + striker.restitution) * 1.1
    w_top = 1.2 * c * v_top
    w_grid, v_grid = np.meshgrid(np.linspace(-w_top, w_top, 401), np.linspace(0.0, v_top, 301))
    vn, vt, _, _ = striker_components(obj, striker, v_grid, w_grid)
    speed = np.hypot(vn, vt)  # NaN outside the cone: no strike exists there
    inside = np.isfinite(speed)
    reach = inside & (speed <= striker.max_speed)
    fig, ax = plt.subplots(figsize=SIZE, constrained_layout=True)
    ax.contourf(
        w_grid, v_grid, reach.astype(float), levels=[0.5, 1.5], colors=['tab:green'], alpha=0.35
    )
    ax.contourf(
        w_grid,
        v_grid,
        (inside & ~reach).astype(float),
        levels=[0.5, 1.5],
        colors=['tab:gray'],
        alpha=0.25,
    )
    ww = np.array([0.0, w_top])
    ax.plot(
        ww,
        ww / c,
        'k-',
        lw=1.5,
        label=f'cone edge v0 = |ω0| I/(rM)·√(1+1/μ_s²)  (eq. 38, μ_s={striker.friction})',
    )
    ax.plot(-ww, ww / c, 'k-', lw=1.5)
    ax.contour(
        w_grid, v_grid, speed, levels=[striker.max_speed], colors='tab:red', linestyles='--'
    )
    ax.plot([], [], 'r--', label=f'striker speed = max_speed {striker.max_speed} m/s')
    ax.fill_between([], [], color='tab:green', alpha=0.35, label='reachable by one strike')
    ax.set_xlim(-w_top, w_top)
    ax.set_ylim(0.0, v_top)
    ax.set_xlabel('ω0 [rad/s]')
    ax.set_ylabel('v0 [m/s]')
    ax.legend(loc='lower right', fontsize=8)
    ax.set_title(
        f'Fig. 6: impact constraint, M={m} kg, R={r} m, I={inertia:.3g} kg m², '
        f'e={striker.restitution}'
    )
    return _save(fig, out_dir, 'fig6_impact_cone.png')


def trajectory(out_dir, obj, striker, start, goal, model, tol_p, tol_a, max_strikes):
    """Plan to ``goal`` and draw every strike's predicted world path with orientation marks."""
    plt = _plt()
    strikes = plan_goal_for(obj, striker, start, goal, model, position_tolerance=tol_p,
                            angle_tolerance=tol_a, max_strikes=max_strikes).strikes
    fig, ax = plt.subplots(figsize=SIZE, constrained_layout=True)
    for i, p in enumerate(strikes, 1):
        t, x, y, theta = world_path(obj, p, n=200)
        ax.plot(x, y, '-', lw=1.5,
                label=f'strike {i}: v0={p.v0:.3f} m/s, ω0={p.omega0:+.2f} rad/s')
        for k in np.searchsorted(t, np.linspace(0.0, t[-1], 14)).clip(0, len(x) - 1):
            # orientation marks (body x axis), evenly spaced in time
            ax.plot([x[k], x[k] + obj.radius * math.cos(theta[k])],
                    [y[k], y[k] + obj.radius * math.sin(theta[k])], 'k-', lw=0.8)
        _draw_body(ax, plt, obj, p.start, color='0.5')
        tail = (p.strike.contact[0] - 0.1 * p.strike.velocity[0],
                p.strike.contact[1] - 0.1 * p.strike.velocity[1])
        ax.annotate('', xy=p.strike.contact, xytext=tail,
                    arrowprops={'arrowstyle': '->', 'color': 'tab:red'})
    _draw_body(ax, plt, obj, goal, color='tab:green', ls='--')
    ax.plot([], [], 'k-', lw=0.8, label='orientation (body x axis)')
    ax.plot([], [], color='tab:red', label='striker velocity at impact (0.1 s)')
    ax.set_aspect('equal', adjustable='datalim')
    ax.set_xlabel('x [m]')
    ax.set_ylabel('y [m]')
    ax.legend(loc='best', fontsize=8)
    ax.set_title(f'Strike trajectory to ({goal.x}, {goal.y}, {goal.theta}) '
                 f'in {len(strikes)} strike(s)')
    return _save(fig, out_dir, 'trajectory.png')


def _draw_body(ax, plt, obj, pose, **style):
    """Draw the object's outline at ``pose`` (:meth:`Body.outline`)."""
    pts = np.array([pose.apply(p) for p in obj.outline(64)])
    ax.plot(pts[:, 0], pts[:, 1], lw=1, **style)


def monte_carlo_plot(out_dir, obj, striker, start, goal, model, samples=None):
    plt = _plt()
    goal_plan = plan_goal_for(obj, striker, start, goal, model, position_tolerance=1.0,
                              angle_tolerance=1.0, max_strikes=8)
    plan = goal_plan.single_strike or goal_plan.strikes[0]
    bounds = error_bounds_for(obj, striker, plan, model)
    mc = monte_carlo_for(obj, striker, plan, model, samples, seed=1)
    samples = len(mc)
    fig, (ax, ax2) = plt.subplots(
        1, 2, figsize=SIZE, constrained_layout=True, gridspec_kw={'width_ratios': [3, 2]}
    )
    ax.scatter(mc[:, 0], mc[:, 1], s=4, alpha=0.5, label=f'{samples} sampled rest positions')
    ax.plot(plan.goal.x, plan.goal.y, 'k+', ms=12, label='predicted rest')
    ax.add_patch(
        plt.Circle(
            (plan.goal.x, plan.goal.y),
            bounds.position,
            fill=False,
            color='tab:red',
            label=f'position bound {bounds.position * 1000:.1f} mm',
        )
    )
    region = bounds.region(plan.start, plan.goal)
    corners = np.array(region + region[:1])
    ax.plot(corners[:, 0], corners[:, 1], color='tab:green', lw=1.2,
            label=f'rest region {np.ptp(bounds.along) * 1000:.1f} × '
                  f'{np.ptp(bounds.across) * 1000:.1f} mm (along × across)')
    ax.set_aspect('equal', adjustable='datalim')
    ax.set_xlabel('x [m]')
    ax.set_ylabel('y [m]')
    ax.legend(loc='best', fontsize=7)
    ax.set_title('rest positions under errors')
    ax2.hist(mc[:, 2] - plan.start.theta, bins=40, color='tab:blue', alpha=0.7)
    for edge in (plan.rotation - bounds.angle, plan.rotation + bounds.angle):
        ax2.axvline(edge, color='tab:red')
    ax2.set_xlabel('θ_f [rad]')
    ax2.set_ylabel('samples')
    ax2.set_title(f'rotation, bound ±{bounds.angle:.3f} rad')
    fig.suptitle(
        f'Monte Carlo: μ ±{model.friction_spread:.0%}, speed ±{model.speed_error:.0%}, '
        f'direction ±{model.direction_error:.3g} rad'
    )
    return _save(fig, out_dir, 'monte_carlo.png')


def planar_slides(out_dir, friction=0.25):
    """
    Draw curved slides of a barbell and a box beside the straight slide of the equivalent disc.

    The paper's §5.1 observation, measured: with spin, friction on a
    non-symmetric object has a component perpendicular to its velocity, so
    the path curves.  Left, the centre-of-mass paths from the same (v0, ω0)
    in the start frame, with the lateral drift at rest; right, |F⊥|/|F|
    along each slide.
    """
    plt = _plt()
    objects = (('barbell 0.2 kg, 0.12 m',
                PlanarObject.barbell(0.2, 0.12, 0.5, end_radius=0.02, friction=friction)),
               ('box 0.12 × 0.04 m, 0.2 kg',
                PlanarObject.polygon([(-0.06, -0.02), (0.06, -0.02), (0.06, 0.02),
                                      (-0.06, 0.02)], 0.2, friction=friction)))
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=SIZE, constrained_layout=True,
                                  gridspec_kw={'width_ratios': [3, 2]})
    v0, omega0 = 1.0, 10.0
    for (label, obj), colour in zip(objects, ('tab:blue', 'tab:orange')):
        path = obj.trajectory(v0, 0.0, omega0, n=300)
        side = obj.lateral_friction(v0, 0.0, omega0)
        ax.plot(path.x, path.y * 1e3, color=colour,
                label=f'{label}: drift {side.drift * 1e3:+.1f} mm, '
                      f'max |F⊥|/|F| {side.max_ratio:.2f}')
        ax.plot([0.0, side.symmetric[0]], [0.0, 0.0], color=colour, ls='--', lw=1)
        ax2.plot(side.time, side.ratio, color=colour, label=f'mean {side.mean_ratio:.3f}')
    ax.plot([], [], 'k--', lw=1, label='equivalent disc: straight (§3)')
    ax.set_xlabel('x along the initial velocity [m]')
    ax.set_ylabel('lateral y [mm]')
    ax.legend(loc='best', fontsize=7)
    ax.set_title(f'v0 = {v0} m/s, ω0 = {omega0} rad/s, μ = {friction}')
    ax2.set_xlabel('t [s]')
    ax2.set_ylabel('|F⊥| / |F|')
    ax2.legend(loc='best', fontsize=8)
    ax2.set_title('friction ⊥ velocity')
    fig.suptitle('§5.1: non-symmetric objects curve')
    return _save(fig, out_dir, 'planar_slides.png')


def _parser():
    ap = OneLineParser(prog='impulse-plot', description=__doc__.splitlines()[0])
    ap.add_argument('--out', default='.', help='directory for the PNG files')
    ap.add_argument('--params-file', default=None, help='parameter YAML (default: shipped)')
    ap.add_argument(
        '--goal',
        nargs=3,
        type=float,
        default=(0.5, 0.2, 1.0),
        metavar=('X', 'Y', 'THETA'),
        help='goal of the trajectory and Monte Carlo figures [m m rad]',
    )
    ap.add_argument(
        '--level-goal',
        nargs=2,
        type=float,
        default=(0.3, 3.0),
        metavar=('D', 'ALPHA'),
        help='goal (distance [m], rotation [rad]) of Figs. 3–4 for the paper disc',
    )
    ap.add_argument('--only', nargs='+', choices=ONLY, metavar='FIGURE',
                    help=f'draw only these ({", ".join(ONLY)}; default: all but '
                    f'{", ".join(ASKED_FOR)})')
    ap.add_argument('--reach-step', type=float, default=0.1,
                    help='grid step [m] of the reachable_sets study (bank shots and caroms '
                    'on an air-hockey table: about 2 s per goal and core)')
    ap.add_argument(
        '--bisection-tol',
        type=float,
        default=1e-3,
        help='relative tolerance of the Fig. 4 bisection',
    )
    ap.add_argument(
        '--errors',
        nargs=3,
        type=float,
        default=None,
        metavar=('MU', 'SPEED', 'DIR'),
        help='error model of the Monte Carlo figure (default: planner.error.* of the '
        'file, or 5%% / 2%% / 0.01 rad when those are all zero)',
    )
    return ap


def draw_all(args):
    """Write every figure for parsed ``args`` and return the paths; ValueError on bad input."""
    values = config.load_yaml(args.params_file or config.default_config())
    obj, striker = config.make_object(values), config.make_striker(values)
    planner_model = config.make_error_model(values, 'planner.error.')
    if args.errors:
        model = ErrorModel(*args.errors)
    elif planner_model.is_exact:
        model = ErrorModel(0.05, 0.02, 0.01)
    else:
        model = planner_model
    start = Pose2D(values['sim.initial_x'], values['sim.initial_y'], values['sim.initial_theta'])
    goal = Pose2D(*args.goal)
    d, alpha = args.level_goal
    if not (d > 0 and alpha > 0 and 0 < args.bisection_tol < 1):
        raise ValueError('--level-goal needs D > 0 and ALPHA > 0; --bisection-tol in (0, 1)')
    os.makedirs(args.out, exist_ok=True)
    disc, out = paper_disc(), args.out
    figures = {
        'fig2': lambda: fig2(out, disc), 'fig3': lambda: fig3(out, disc, d, alpha),
        'fig4': lambda: fig4(out, disc, d, alpha, args.bisection_tol),
        'trajectory': lambda: trajectory(out, obj, striker, start, goal, planner_model,
                                         values['goal.position_tolerance'],
                                         values['goal.angle_tolerance'],
                                         values['planner.max_strikes']),
        'planar_slides': lambda: planar_slides(out),
        'fig6': lambda: fig6(out, obj, striker),
        'monte_carlo': lambda: monte_carlo_plot(out, obj, striker, start, goal, model),
        'reachable_sets': lambda: reachable_plot(out, args.reach_step)}
    if obj.cone_limit(striker) is None:   # no one friction cone for every contact (eq. 38)
        del figures['fig6']
    wanted = args.only or [name for name in figures if name not in ASKED_FOR]
    return [draw() for name, draw in figures.items() if name in wanted]


def reachable_plot(out_dir, step):
    """Run the reachable-set study (:mod:`.atlas.reachable`) at ``step`` [m]; draw its figure."""
    from .atlas import figures, reachable
    if not step > 0.0:
        raise ValueError(f'--reach-step must be > 0 m; got {step}')
    values = reachable.study_values()
    full = config.make_world(values, config.neighbours_at_start(values))
    third = replace(full, reach=reachable.third_reach(full.table))
    start = Pose2D(values['sim.initial_x'], values['sim.initial_y'], values['sim.initial_theta'])
    rows = reachable.study(values, step=step)
    return figures.reachable_sets(out_dir, rows, {
        'full': (full, 'reach: all'), 'third': (third, 'reach: a third')}, start,
        reachable.MODES)


def main(argv=None):
    args = _parser().parse_args(argv)
    try:
        _plt()
    except ImportError:
        print(
            "impulse-plot: error: matplotlib is missing; install the 'plot' extra "
            '(pip install matplotlib)',
            file=sys.stderr,
        )
        return 2
    try:
        paths = draw_all(args)
    except (ValueError, InfeasibleStrike) as exc:
        print(f'impulse-plot: error: {exc}', file=sys.stderr)
        return 2
    for p in paths:
        print(f'wrote {p} ({PIXELS[0]}×{PIXELS[1]} px)')
    return 0


if __name__ == '__main__':
    sys.exit(main())
