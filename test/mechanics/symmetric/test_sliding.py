import math

from brute_force import slide_by_points, support_points
from hypothesis import given, HealthCheck, settings
from hypothesis import strategies as st
from impulse_ros.mechanics import integrate_slide, RadialProfile, Ring, SlideTable, SlidingObject
import numpy as np
import pytest

SLOW = settings(
    max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)


def test_table_error_estimate_is_small(obj):
    assert obj.table.error_estimate < 1e-9


@pytest.mark.slow
def test_table_matches_direct_integration(obj):
    for beta in np.linspace(0.01, math.pi / 2 - 0.01, 9):
        v0, w0 = 1.3 * math.cos(beta), 1.3 * math.sin(beta) / obj.radius
        tr = integrate_slide(obj, v0, w0)
        r = obj.slide_full(v0, w0)
        assert r.distance == pytest.approx(tr.x[-1], rel=1e-9)
        assert r.rotation == pytest.approx(tr.theta[-1], rel=1e-9)
        assert r.duration == pytest.approx(tr.t[-1], rel=1e-9)


def test_analytic_cases(obj):
    mg = obj.friction * obj.gravity
    assert obj.slide(0.0, 5.0)[0] == 0.0  # eq. 25
    assert obj.slide(2.0, 0.0)[1] == 0.0  # eq. 26
    assert obj.slide(2.0, 0.0)[0] == pytest.approx(4.0 / (2 * mg), rel=1e-14)  # eq. 27
    mean_r = obj.support.moment(1) * obj.radius
    expected = obj.inertia * 25.0 / (2 * mg * obj.mass * mean_r)  # eq. 28
    assert obj.slide(0.0, 5.0 * 1.0)[1] == pytest.approx(expected, rel=1e-13)
    assert obj.slide(0.0, -5.0)[1] == pytest.approx(-expected, rel=1e-13)
    assert obj.slide_full(2.0, 0.0).duration == pytest.approx(2.0 / mg, rel=1e-13)


def test_homogeneous_of_degree_two(obj):
    x1, t1 = obj.slide(0.7, 9.0)
    x2, t2 = obj.slide(2.1, 27.0)
    assert x2 == pytest.approx(9 * x1, rel=1e-13) and t2 == pytest.approx(9 * t1, rel=1e-13)


@pytest.mark.slow
def test_against_point_mass_brute_force(obj):
    pts = support_points(obj, n_ring=180, n_radial=16)
    for v0, w0 in ((1.0, 10.0), (0.5, 40.0), (1.5, 2.0)):
        x, y, th, *_ = slide_by_points(obj, v0, w0, pts)
        xf, thf = obj.slide(v0, w0)
        assert abs(y) < 1e-3 * xf + 1e-9  # straight path along v0
        assert x == pytest.approx(xf, rel=2e-3)
        assert th == pytest.approx(thf, rel=2e-3)


def test_terminal_motion_depends_on_shape():
    # Uniform disc: spin and slide die together with v/(Rω) → 0.653 (Farkas et al. 2003).
    disc = SlidingObject(0.1, 0.05, support='disc')
    assert len(disc.table.stable_points) == 1
    assert 1.0 / math.tan(disc.table.stable_points[0]) == pytest.approx(0.6533, abs=1e-3)
    # Hockey puck (solid cylinder on a ring): the ratio Rω/v always tends to 0 (pure slide last).
    puck = SlidingObject(0.17, 0.038, support='ring')
    assert puck.table.stable_points == [0.0]
    tr = puck.trajectory(0.5, 30.0)
    ratio = puck.radius * tr.omega[1:-1] / tr.v[1:-1]
    assert ratio[-1] < 0.1 * ratio[0]
    # A flywheel (large inertia) on a ring: sliding dies first, pure spin last.
    fly = SlidingObject(0.1, 0.05, support='ring', inertia=0.1 * 0.05**2 * 5)
    assert fly.table.stable_points == [math.pi / 2]


@pytest.mark.slow
def test_trajectory_ends_at_rest_pose(obj):
    tr = obj.trajectory(1.2, 15.0)
    r = obj.slide_full(1.2, 15.0)
    assert tr.x[-1] == pytest.approx(r.distance, rel=1e-9)
    assert tr.t[-1] == pytest.approx(r.duration, rel=1e-9)
    assert np.all(np.diff(tr.t) >= 0) and np.all(np.diff(tr.x) >= 0)
    assert tr.v[0] == pytest.approx(1.2) and tr.omega[0] == pytest.approx(15.0)


@SLOW
@given(
    v0=st.one_of(st.just(0.0), st.floats(1e-6, 3.0)),
    w1=st.one_of(st.just(0.0), st.floats(1e-6, 60.0)),
    dv=st.floats(1e-3, 1.0),
    dw=st.floats(1e-2, 20.0),
)
def test_monotonicity_eqs_14_to_17(puck, v0, w1, dv, dw):
    x0, t0 = puck.slide(v0, w1)
    xv, tv = puck.slide(v0 + dv, w1)
    xw, tw = puck.slide(v0, w1 + dw)
    assert xv > x0  # eq. 14
    assert tv > t0 or w1 == 0.0  # eq. 15 (θ_f ≡ 0 without spin)
    assert xw > x0 or v0 == 0.0  # eq. 16 (x_f ≡ 0 without translation)
    assert tw > t0  # eq. 17


@SLOW
@given(
    d=st.floats(1e-4, 5.0),
    # Subnormal rotations underflow the spin speed and are refused (test_hostile_mechanics).
    a=st.one_of(st.just(0.0), st.floats(1e-250, 30.0), st.floats(-30.0, -1e-250)),
)
def test_inverse_forward_round_trip(obj, d, a):
    v0, w0 = obj.solve_inverse(d, a)
    x, th = obj.slide(v0, w0)
    assert x == pytest.approx(d, rel=1e-9, abs=1e-15)
    assert th == pytest.approx(a, rel=1e-9, abs=1e-15)


@settings(max_examples=20, deadline=None)
@given(
    mass=st.floats(0.01, 5.0),
    radius=st.floats(0.005, 0.5),
    inertia_factor=st.floats(0.2, 1.5),
    support=st.sampled_from(['disc', 'ring', 'annulus']),
    inner=st.floats(0.05, 0.9),
    d=st.floats(1e-3, 3.0),
    # Near 1e-308 rad the library refuses (the spin underflows): test_hostile_mechanics.py.
    a=st.floats(-10.0, 10.0).filter(lambda x: x == 0.0 or abs(x) > 1e-12),
)
@pytest.mark.slow
def test_round_trip_random_objects(mass, radius, inertia_factor, support, inner, d, a):
    obj = SlidingObject(
        mass,
        radius,
        support=support,
        inertia=inertia_factor * mass * radius**2,
        support_inner_radius=inner * radius if support == 'annulus' else 0.0,
        friction=0.4,
    )
    v0, w0 = obj.solve_inverse(d, a)
    x, th = obj.slide(v0, w0)
    assert x == pytest.approx(d, rel=1e-9) and th == pytest.approx(a, rel=1e-9, abs=1e-12)
    tr = integrate_slide(obj, v0, w0)  # and against the independent integrator
    assert tr.x[-1] == pytest.approx(d, rel=1e-8) and tr.theta[-1] == pytest.approx(
        a, rel=1e-8, abs=1e-10
    )


def test_inverse_special_cases_exact(obj):
    mg = obj.friction * obj.gravity
    assert obj.solve_inverse(0.8, 0.0) == (math.sqrt(2 * mg * 0.8), 0.0)
    v0, w0 = obj.solve_inverse(0.0, -2.0)
    assert v0 == 0.0 and w0 < 0 and obj.slide(v0, w0)[1] == pytest.approx(-2.0, rel=1e-14)
    assert obj.solve_inverse(0.0, 0.0) == (0.0, 0.0)


@pytest.mark.parametrize(
    'kwargs, name',
    [
        ({'mass': -1, 'radius': 0.1}, 'mass'),
        ({'mass': 1, 'radius': 0.0}, 'radius'),
        ({'mass': float('nan'), 'radius': 0.1}, 'mass'),
        ({'mass': 1, 'radius': 0.1, 'friction': 0.0}, 'friction'),
        ({'mass': 1, 'radius': 0.1, 'friction': -0.2}, 'friction'),
        ({'mass': 1, 'radius': 0.1, 'inertia': 0.0}, 'inertia'),
        (
            {'mass': 1, 'radius': 0.1, 'support': 'annulus', 'support_inner_radius': 0.1},
            'support_inner_radius',
        ),
        (
            {'mass': 1, 'radius': 0.1, 'support': 'annulus', 'support_inner_radius': 0.2},
            'support_inner_radius',
        ),
        ({'mass': 1, 'radius': 0.1, 'support': 'square'}, 'support'),
        ({'mass': 1, 'radius': 0.1, 'gravity': float('inf')}, 'gravity'),
    ],
)
def test_bad_input_names_the_argument(kwargs, name):
    with pytest.raises(ValueError, match=name):
        SlidingObject(**kwargs)


def test_bad_query_input(puck):
    with pytest.raises(ValueError, match='distance'):
        puck.solve_inverse(-1.0, 0.2)
    with pytest.raises(ValueError, match='finite'):
        puck.solve_inverse(float('nan'), 0.2)
    with pytest.raises(ValueError, match='v0'):
        puck.slide(-1.0, 0.0)


@pytest.mark.slow
def test_table_trajectory_matches_direct_integration(obj):
    # Same σ samples on [0, 6] in both: compare states without re-interpolating.
    for v0, w0 in ((1.6, 3.0), (0.3, 60.0), (1.0, 25.0)):
        tr = obj.trajectory(v0, w0, n=400)
        ref = integrate_slide(obj, v0, w0, n=400)
        k = 300
        scale = {'t': ref.t[-1], 'x': ref.x[-1], 'theta': ref.theta[-1], 'v': v0, 'omega': w0}
        for key in scale:
            err = np.max(np.abs(getattr(tr, key)[:k] - getattr(ref, key)[:k])) / scale[key]
            assert err < 1e-6, (key, err)


@pytest.mark.slow
def test_paper_bisection_baseline_agrees(puck):
    from impulse_ros.mechanics import paper_bisection

    trace = []
    vb, wb, probes = paper_bisection(puck, 0.5, -1.0, rtol=1e-4, trace=trace)
    v0, w0 = puck.solve_inverse(0.5, -1.0)
    assert probes == len(trace) > 50  # linear convergence: many forward integrations
    assert vb == pytest.approx(v0, rel=1e-3) and wb == pytest.approx(w0, rel=1e-3)
    assert wb < 0  # the sign of α carries over
    x, th = puck.slide(vb, wb)
    assert x == pytest.approx(0.5, rel=1e-3) and th == pytest.approx(-1.0, rel=1e-3)


class _EveryKinkABreakpoint(RadialProfile):
    """Reference: the old construction, every sample a breakpoint graded down to 1e-13."""

    @property
    def breakpoints(self):
        return tuple(sorted(set(super().breakpoints) | set(super().kinks)))

    @property
    def kinks(self):
        return ()


@pytest.mark.slow
def test_forty_sample_profile_table_is_accurate():
    radii = np.linspace(0.0, 1.0, 40)
    smooth = SlidingObject(
        0.1, 0.05, support='profile', support_profile=(radii * 0.05, 1.2 - radii**2)
    )
    assert smooth.table.error_estimate < 1e-9
    for beta in np.linspace(0.02, math.pi / 2 - 0.02, 7):
        v0, w0 = 1.3 * math.cos(beta), 1.3 * math.sin(beta) / smooth.radius
        tr = integrate_slide(smooth, v0, w0, rtol=1e-12, n=4)
        r = smooth.slide_full(v0, w0)
        assert r.distance == pytest.approx(tr.x[-1], rel=1e-10)
        assert r.rotation == pytest.approx(tr.theta[-1], rel=1e-10)


def test_random_profile_table_matches_every_sample_a_breakpoint():
    radii = np.linspace(0.0, 1.0, 12)
    pressures = np.random.default_rng(3).uniform(0.0, 1.0, 12)
    fast = SlideTable(RadialProfile(radii, pressures), 2.0)
    ref = SlideTable(_EveryKinkABreakpoint(radii, pressures), 2.0)
    assert fast.x.size < 0.5 * ref.x.size
    beta = np.linspace(0.0, math.pi / 2, 3001)
    a, b = fast.evaluate(beta), ref.evaluate(beta)
    scale = np.max(np.abs(b), axis=0)
    assert np.max(np.abs(a - b) / scale) < 1e-10


def test_an_integration_that_stops_short_is_refused():
    # A rim of 1e-8 R at κ = 2: DOP853's step falls below the spacing of floats near σ = 0.35,
    # and the dense output past it was extrapolated to x ~ −8e99 m.
    obj = SlidingObject(1.0, 1.0, support=Ring(1e-8), friction=1.0, gravity=1.0)
    with pytest.raises(ArithmeticError, match='stopped at σ'):
        integrate_slide(obj, 1.0, 1.0)
