"""Hostile input to every public function of the mechanics: refused, named, before any work."""

import math

from impulse_ros.mechanics import (
    Annulus,
    error_bounds,
    ErrorModel,
    impact,
    monte_carlo,
    paper_bisection,
    plan_goal,
    plan_strike,
    plan_strikes,
    Pose2D,
    RadialProfile,
    Ring,
    ring_factors,
    rotate,
    slide_path,
    SlidingObject,
    strike_for,
    Striker,
    wrap_angle,
)
from impulse_ros.mechanics.planar.object import PlanarObject
from impulse_ros.mechanics.planar.plan import plan_planar_strike, plan_planar_strikes
import pytest

PUCK = {'mass': 0.17, 'radius': 0.038, 'support': 'ring', 'friction': 0.25}
OBJ = SlidingObject(**PUCK)
STRIKER = Striker(0.3, 0.5, 3.0)
START, GOAL = Pose2D(0.0, 0.0, 0.0), Pose2D(0.3, 0.1, 0.4)
PLAN = plan_strike(OBJ, STRIKER, START, GOAL)
MODEL = ErrorModel(0.05, 0.02, 0.02)

# (bad value, exception) for an argument that must be a finite real number.
NOT_A_NUMBER = [
    (True, TypeError),
    ('1', TypeError),
    (None, TypeError),
    (1 + 2j, TypeError),
    ([1.0], TypeError),
]
NOT_FINITE = [(math.nan, ValueError), (math.inf, ValueError), (-math.inf, ValueError)]
REALS = NOT_A_NUMBER + NOT_FINITE
COUNTS = [(0, ValueError), (-3, ValueError), (2.5, TypeError), (True, TypeError), ('4', TypeError)]

CALLS = {
    # name: (callable taking the keyword arguments, valid keyword arguments)
    'SlidingObject': (lambda **k: SlidingObject(**k), dict(PUCK)),
    'SlidingObject-annulus': (
        lambda **k: SlidingObject(**k),
        {'mass': 0.2, 'radius': 0.04, 'support': 'annulus', 'support_inner_radius': 0.02},
    ),
    'slide': (lambda **k: OBJ.slide(**k), {'v0': 1.0, 'omega0': 5.0}),
    'slide_full': (lambda **k: OBJ.slide_full(**k), {'v0': 1.0, 'omega0': 5.0}),
    'solve_inverse': (lambda **k: OBJ.solve_inverse(**k), {'distance': 0.3, 'rotation': 0.4}),
    'trajectory': (lambda **k: OBJ.trajectory(**k), {'v0': 1.0, 'omega0': 5.0, 'n': 40}),
    'with_friction': (lambda **k: OBJ.with_friction(**k), {'friction': 0.3}),
    'Striker': (
        lambda **k: Striker(**k),
        {'friction': 0.3, 'restitution': 0.5, 'max_speed': 3.0},
    ),
    'ErrorModel': (
        lambda **k: ErrorModel(**k),
        {'friction_spread': 0.05, 'speed_error': 0.02, 'direction_error': 0.02},
    ),
    'Pose2D': (lambda **k: Pose2D(**k), {'x': 0.0, 'y': 0.0, 'theta': 0.0}),
    'wrap_angle': (lambda **k: wrap_angle(**k), {'angle': 1.0}),
    'rotate': (lambda **k: rotate((1.0, 0.0), **k), {'angle': 1.0}),
    'strike_for': (
        lambda **k: strike_for(OBJ, STRIKER, (0.0, 0.0), **k),
        {'heading': 0.2, 'v0': 1.0, 'omega0': 5.0},
    ),
    'plan_strike': (
        lambda **k: plan_strike(OBJ, STRIKER, START, GOAL, **k),
        {'rotation': 0.4},
    ),
    'plan_strikes': (
        lambda **k: plan_strikes(OBJ, STRIKER, START, GOAL, **k),
        {'final_distance': 0.05, 'margin': 1.1},
    ),
    'plan_goal': (
        lambda **k: plan_goal(OBJ, STRIKER, START, GOAL, MODEL, max_strikes=8, **k),
        {'position_tolerance': 0.01, 'angle_tolerance': 0.1},
    ),
    'paper_bisection': (
        lambda **k: paper_bisection(OBJ, **k),
        {'distance': 0.3, 'rotation': 0.4, 'rtol': 1e-3},
    ),
    'slide_path': (
        lambda **k: slide_path(START, **k),
        {'heading': 0.3, 'distance': 0.2, 'rotation': 0.1},
    ),
    'evaluate_scalar': (lambda **k: OBJ.table.evaluate_scalar(**k), {'beta': 0.3}),
    'angle_path': (lambda **k: OBJ.table.angle_path(**k), {'beta0': 0.3, 'sigma': 1.0}),
}
COUNT_CALLS = {
    'trajectory': (lambda **k: OBJ.trajectory(1.0, 5.0, **k), 'n'),
    'error_bounds': (lambda **k: error_bounds(OBJ, STRIKER, PLAN, MODEL, **k), 'samples'),
    'monte_carlo': (lambda **k: monte_carlo(OBJ, STRIKER, PLAN, MODEL, **k), 'n'),
    'plan_strikes': (lambda **k: plan_strikes(OBJ, STRIKER, START, GOAL, **k), 'max_strikes'),
    'plan_goal': (
        lambda **k: plan_goal(
            OBJ, STRIKER, START, GOAL, MODEL, position_tolerance=0.01, angle_tolerance=0.1, **k
        ),
        'max_strikes',
    ),
    'paper_bisection': (lambda **k: paper_bisection(OBJ, 0.3, 0.4, **k), 'max_probes'),
    'plan_strike': (lambda **k: plan_strike(OBJ, STRIKER, START, GOAL, **k), 'max_turns'),
}


def _real_cases():
    for call, (fn, valid) in CALLS.items():
        for arg in valid:
            if arg in ('support', 'n'):
                continue  # a name, checked in test_out_of_range / test_wrong_types
            for bad, exc in REALS:
                if isinstance(bad, list) and arg in ('distance', 'rotation', 'sigma') and call in (
                    'slide_path',
                    'angle_path',
                ):
                    continue  # arrays are welcome there
                if bad is None and call == 'plan_strike':
                    continue  # rotation=None means 'choose the branch'
                if bad is None and arg == 'final_distance':
                    continue  # no approach strike
                yield pytest.param(fn, valid, arg, bad, exc, id=f'{call}-{arg}-{bad!r}')


@pytest.mark.parametrize('fn, valid, arg, bad, exc', list(_real_cases()))
def test_bad_number_is_refused_with_its_name(fn, valid, arg, bad, exc):
    with pytest.raises(exc, match=arg.split('_')[0] if arg in ('x', 'y') else arg):
        fn(**{**valid, arg: bad})


def _count_cases():
    for call, (fn, arg) in COUNT_CALLS.items():
        for bad, exc in COUNTS:
            if call == 'plan_strike' and bad == 0:
                continue  # max_turns = 0 is valid
            yield pytest.param(fn, arg, bad, exc, id=f'{call}-{arg}-{bad!r}')


@pytest.mark.parametrize('fn, arg, bad, exc', list(_count_cases()))
def test_bad_count_is_refused_with_its_name(fn, arg, bad, exc):
    with pytest.raises(exc, match=arg):
        fn(**{arg: bad})


OUT_OF_RANGE = [
    ('SlidingObject', 'mass', -1.0),
    ('SlidingObject', 'mass', 0.0),
    ('SlidingObject', 'radius', 0.0),
    ('SlidingObject', 'friction', -0.1),
    ('SlidingObject', 'gravity', 0.0),
    ('SlidingObject', 'inertia', -1.0),
    ('SlidingObject', 'inertia', 1e-12),  # κ = M R²/I = 2e8: outside the built range
    ('SlidingObject', 'support', 'square'),
    ('SlidingObject-annulus', 'support_inner_radius', 0.04),
    ('SlidingObject-annulus', 'support_inner_radius', 0.04 * (1 - 1e-7)),   # a ring
    ('SlidingObject-annulus', 'support_inner_radius', -0.01),
    ('slide', 'v0', -1.0),
    ('slide_full', 'v0', -1e-9),
    ('solve_inverse', 'distance', -1.0),
    ('with_friction', 'friction', 0.0),
    ('Striker', 'friction', -0.1),
    ('Striker', 'restitution', 1.5),
    ('Striker', 'max_speed', 0.0),
    ('ErrorModel', 'friction_spread', 1.0),
    ('ErrorModel', 'speed_error', -0.1),
    ('ErrorModel', 'direction_error', 2.0),
    ('strike_for', 'v0', -1.0),
    ('plan_strikes', 'final_distance', -0.1),
    ('plan_strikes', 'final_distance', 0.0),
    ('plan_strikes', 'margin', 0.5),
    ('plan_goal', 'position_tolerance', -0.01),
    ('plan_goal', 'position_tolerance', 0.0),
    ('plan_goal', 'angle_tolerance', -0.1),
    ('paper_bisection', 'rtol', 0.0),
    ('paper_bisection', 'rtol', -1e-3),
    ('paper_bisection', 'distance', -0.3),
    ('evaluate_scalar', 'beta', -0.1),
    ('evaluate_scalar', 'beta', 2.0),
    ('angle_path', 'beta0', 3.0),
    ('angle_path', 'sigma', -1.0),
]


@pytest.mark.parametrize(
    'call, arg, bad', OUT_OF_RANGE, ids=[f'{c}-{a}-{b!r}' for c, a, b in OUT_OF_RANGE]
)
def test_out_of_range_is_refused_with_its_name(call, arg, bad):
    fn, valid = CALLS[call]
    with pytest.raises(ValueError, match=arg):
        fn(**{**valid, arg: bad})


OVERFLOWS = [
    (lambda: OBJ.slide(1e200, 0.0), 'v0 1e.200 m/s overflows the slide'),
    (lambda: OBJ.slide(0.0, 1e200), 'omega0 1e.200 rad/s overflows the slide'),
    (lambda: OBJ.slide_full(1e160, 1e160), 'overflows the slide'),
    (lambda: OBJ.trajectory(1e200, 1.0), 'v0 1e.200 m/s overflows'),
    (lambda: OBJ.slide_array([1.0, 1e200], [0.0, 0.0]), 'overflows the slide'),
    (lambda: OBJ.slide(1e-200, 0.0), 'v0 1e-200 m/s underflows the slide'),
    (lambda: OBJ.slide(0.0, 1e-300), 'omega0 1e-300 rad/s underflows'),
    (lambda: OBJ.solve_inverse(1e308, 0.0), 'distance 1e.308 m overflows'),
    (lambda: OBJ.solve_inverse(1e-320, 0.0), 'distance .* underflows'),
    (lambda: OBJ.solve_inverse(0.0, 1e-320), 'rotation .* underflows'),
    (lambda: SlidingObject(0.1, 0.05, friction=1e308), 'friction 1e.308 overflows μ g'),
    (lambda: SlidingObject(0.1, 0.05, friction=1e-300, gravity=1e-10), 'friction .*underflows'),
    (lambda: SlidingObject(1e300, 1e10), 'radius .* overflows the inertia'),
    (lambda: SlidingObject(0.1, 1e-200), 'radius .* underflows the inertia'),
    (lambda: strike_for(OBJ, STRIKER, (0, 0), 0.0, 1e200, 0.0), 'overflow the strike'),
    (lambda: impact(OBJ, STRIKER, (0, 0), (-0.038, 0), (1.5e308, 0.0)), 'overflows the impact'),
]


@pytest.mark.parametrize('fn, message', OVERFLOWS, ids=[m for _, m in OVERFLOWS])
def test_overflow_and_underflow_say_so(fn, message):
    with pytest.raises(ValueError, match=message):
        fn()


POINTS = [((math.nan, 0.0), ValueError), ((0.0, math.inf), ValueError), ('ab', TypeError),
          (None, TypeError), ((1.0,), TypeError), ((True, 0.0), TypeError)]


@pytest.mark.parametrize('arg', ['center', 'contact', 'velocity'])
@pytest.mark.parametrize('bad, exc', POINTS, ids=[repr(p) for p, _ in POINTS])
def test_impact_points_are_checked(arg, bad, exc):
    good = {'center': (0.0, 0.0), 'contact': (-0.038, 0.0), 'velocity': (1.0, 0.1)}
    with pytest.raises(exc, match=arg):
        impact(OBJ, STRIKER, **{**good, arg: bad})


@pytest.mark.parametrize('bad, exc', POINTS, ids=[repr(p) for p, _ in POINTS])
def test_strike_for_centre_is_checked(bad, exc):
    with pytest.raises(exc, match='center'):
        strike_for(OBJ, STRIKER, bad, 0.0, 1.0, 5.0)


WRONG_TYPES = [
    (lambda: plan_strike(OBJ, STRIKER, (0, 0, 0), GOAL), 'start'),
    (lambda: plan_strike(OBJ, STRIKER, START, 'goal'), 'goal'),
    (lambda: plan_strike(OBJ, 'striker', START, GOAL), 'striker'),
    (lambda: plan_strike('obj', STRIKER, START, GOAL), 'obj'),
    (lambda: plan_goal(OBJ, STRIKER, START, GOAL, (0.1, 0, 0), position_tolerance=0.01,
                       angle_tolerance=0.1, max_strikes=4), 'model'),
    (lambda: error_bounds(OBJ, STRIKER, 'plan', MODEL), 'plan'),
    (lambda: monte_carlo(OBJ, STRIKER, PLAN, MODEL, n=3, seed='a'), 'seed'),
    (lambda: impact(None, STRIKER, (0, 0), (-0.038, 0), (1, 0)), 'obj'),
    (lambda: START.distance_to((1, 2)), 'other'),
    (lambda: paper_bisection('obj', 0.3, 0.4), 'obj'),
    (lambda: paper_bisection(OBJ, 0.3, 0.4, trace='x'), 'trace'),
    (lambda: strike_for(OBJ, STRIKER, (0, 0), 0.0, 1.0, 5.0, check_speed=1), 'check_speed'),
    (lambda: SlidingObject(0.1, 0.05, support=3), 'support'),
    (lambda: SlidingObject(0.1, 0.05, support='profile', support_profile='ab'), 'support_profile'),
    (lambda: ring_factors('a', 1.0), 'a'),
    (lambda: RadialProfile(['a', 'b'], [1, 1]), 'radii'),
]


@pytest.mark.parametrize('fn, name', WRONG_TYPES, ids=[n for _, n in WRONG_TYPES])
def test_wrong_types_are_named(fn, name):
    with pytest.raises(TypeError, match=name):
        fn()


NOT_FOR_THIS_SUPPORT = [
    ({'support': 'disc', 'support_profile': ([0.0, 0.05], [1.0, 1.0])}, 'support_profile'),
    ({'support': 'ring', 'support_inner_radius': 0.01}, 'support_inner_radius'),
    ({'support': 'profile'}, 'support_profile'),
]


@pytest.mark.parametrize(
    'kw, name', NOT_FOR_THIS_SUPPORT, ids=[n for _, n in NOT_FOR_THIS_SUPPORT]
)
def test_arguments_that_do_not_apply_are_refused(kw, name):
    with pytest.raises(ValueError, match=name):
        SlidingObject(0.1, 0.05, **kw)


@pytest.mark.parametrize(
    'fn, name',
    [
        (lambda: ring_factors(-1.0, 1.0), 'a'),
        (lambda: ring_factors(1.0, math.nan), 'b'),
        (lambda: Ring(0.0), 'radius'),
        (lambda: Ring(1.5), 'radius'),
        (lambda: Annulus(1.0), 'inner'),
        (lambda: Annulus(math.nan), 'inner'),
        (lambda: OBJ.support.force_torque(2.0), 'beta'),
        (lambda: OBJ.support.moment(-1), 'k'),
        (lambda: OBJ.table.angle_for_ratio(-1.0), 'q'),
        (lambda: OBJ.table.angle_for_ratio(math.nan), 'q'),
        (lambda: OBJ.slide_array([1.0, -1.0], [0.0, 0.0]), 'v0'),
        (lambda: OBJ.slide_array([1.0, 2.0], [0.0, 0.0, 1.0]), 'broadcast'),
        (lambda: ErrorModel(0.1, 0.0, 0.0, distribution='gauss'), 'distribution'),
        (lambda: OBJ.trajectory(1.0, 1.0, sigma_end=3.0), 'sigma_end'),
    ],
)
def test_other_bad_values_are_named(fn, name):
    with pytest.raises(ValueError, match=name):
        fn()


def test_paper_bisection_ends_within_max_probes():
    trace = []
    _, _, probes = paper_bisection(OBJ, 0.3, 0.4, rtol=1e-300, max_probes=9, trace=trace)
    assert probes == len(trace) <= 9


@pytest.mark.parametrize('ratio', [1e-12, 1e-6, 0.3, 1.0, 1e4, 1e6])
@pytest.mark.parametrize('distance', [1e-280, 1e-6, 1.0, 1e6])
def test_extreme_goals_keep_the_documented_accuracy(ratio, distance):
    rotation = ratio * distance / OBJ.radius
    v0, w0 = OBJ.solve_inverse(distance, rotation)
    x, th = OBJ.slide(v0, w0)
    assert x == pytest.approx(distance, rel=1e-9)
    assert th == pytest.approx(rotation, rel=1e-9)


@pytest.mark.parametrize('distance, rotation', [(0.5, 1e14 * 0.5 / 0.038), (1e-300, 1.0)])
def test_goals_beyond_the_accuracy_are_refused_with_the_reason(distance, rotation):
    with pytest.raises(ValueError, match='exceeds 1e.06'):
        OBJ.solve_inverse(distance, rotation)


def test_planner_treats_near_pure_spin_as_a_cone_problem():
    # |α| R / d = 4e8: beyond the solver's range, but the planner never asks (cone first).
    plans = plan_strikes(OBJ, STRIKER, START, Pose2D(1e-10, 0.0, 1.0))
    assert len(plans) == 2


BOX = [(-0.06, -0.02), (0.06, -0.02), (0.06, 0.02), (-0.06, 0.02)]


@pytest.mark.parametrize('call, error, text', [
    # Raw Python errors before: AttributeError (a tuple for a pose), OverflowError (R²),
    # True taken as 1 strike, and a 10 kg m² box giving up after 1e5 integrator steps.
    (lambda box: plan_planar_strike(box, STRIKER, (0, 0, 0), Pose2D(0.3, 0.1, 0.5)),
     TypeError, 'start must be a Pose2D'),
    (lambda box: box.strike(STRIKER, (0, 0, 0), (-0.06, 0.0), 0.0, (1.0, 0.0)),
     TypeError, 'pose must be a Pose2D'),
    (lambda box: OBJ.strike(STRIKER, (0, 0, 0), (-0.038, 0.0), 0.0, (1.0, 0.0)),
     TypeError, 'pose must be a Pose2D'),
    (lambda box: plan_planar_strikes(box, STRIKER, START, Pose2D(0.3, 0.1, 0.5), True),
     TypeError, 'max_strikes must be an integer'),
    (lambda box: SlidingObject(1.0, 1e200), ValueError, 'radius 1e.200 m overflows'),
    (lambda box: PlanarObject.polygon(BOX, 0.2, inertia=10.0), ValueError,
     'radius of gyration 7.07 m, more than 31.6'),
])
def test_library_misuse_gets_a_named_error(call, error, text):
    with pytest.raises(error, match=text):
        call(PlanarObject.polygon(BOX, 0.2))
