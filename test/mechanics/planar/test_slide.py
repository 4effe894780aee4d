"""Forward and inverse slides of non-symmetric planar objects (paper §5.1)."""
import math

from impulse_ros.mechanics.planar import inverse, slide as slider
from impulse_ros.mechanics.planar.object import PlanarObject
import numpy as np
from planar_brute_force import barbell_support, brute_slide, rectangle_grid
import pytest
from scipy.integrate import solve_ivp

BOX = [(-0.06, -0.02), (0.06, -0.02), (0.06, 0.02), (-0.06, 0.02)]
_LC = ((0.05 * 0.003 + 0.015 * 0.0015) / 0.0045, (0.015 * 0.003 + 0.055 * 0.0015) / 0.0045)
L_SHAPE = [(x - _LC[0], y - _LC[1])
           for x, y in [(0, 0), (0.1, 0), (0.1, 0.03), (0.03, 0.03), (0.03, 0.08), (0, 0.08)]]


def _wrap(a):
    return math.remainder(a, 2 * math.pi)


def _converged_reference(obj, vx, vy, omega):
    """DOP853 at rtol 1e-12 in time on the exact wrench (our own converged reference)."""
    mug = obj.friction * obj.gravity

    def rhs(t, s):
        fx, fy, tz = obj.wrench(s[3], s[4], s[5])
        c, sn = math.cos(s[2]), math.sin(s[2])
        return [c * s[3] - sn * s[4], sn * s[3] + c * s[4], s[5],
                fx / obj.mass + s[5] * s[4], fy / obj.mass - s[5] * s[3], tz / obj.inertia]
    lam0 = math.sqrt(vx * vx + vy * vy + (obj.rho * omega) ** 2)

    def rest(t, s):
        return math.sqrt(s[3] ** 2 + s[4] ** 2 + (obj.rho * s[5]) ** 2) - 1e-10 * lam0
    rest.terminal = True
    sol = solve_ivp(rhs, (0, 4 * lam0 / mug), [0, 0, 0, vx, vy, omega], method='DOP853',
                    rtol=1e-12, atol=1e-15, events=rest)
    return sol.y[:3, -1]


@pytest.mark.parametrize('q', [0.5, pytest.param(0.3, marks=pytest.mark.slow),
                               pytest.param(0.75, marks=pytest.mark.slow)])
@pytest.mark.parametrize('twist', [(1.0, 0.0, 10.0), (0.5, 0.1, -5.0), (0.3, 0.0, 15.0),
                                   (0.8, -0.3, 1.0)])
def test_barbell_matches_regularised_brute_force(q, twist):
    obj = PlanarObject.barbell(0.2, 0.12, q)
    pts, w = barbell_support(0.12, q)
    ref = brute_slide(pts, w, obj.mass, obj.inertia, obj.friction, obj.gravity, *twist)
    got = obj.slide(*twist)
    scale = math.hypot(ref[0], ref[1])
    assert got[:2] == pytest.approx(ref[:2], abs=2e-6 * scale)
    assert got[2] == pytest.approx(ref[2], abs=2e-6 * max(abs(ref[2]), 0.1))


def test_equal_barbell_drifts_sideways_like_the_notes():
    # M 0.2 kg, rod 0.12 m, μ 0.25, v = (1, 0), ω = 10: ~9 mm drift over ~0.24 m.
    obj = PlanarObject.barbell(0.2, 0.12)
    x, y, th = obj.slide(1.0, 0.0, 10.0)
    assert 0.23 < x < 0.25 and 0.008 < y < 0.010
    lat = obj.lateral_friction(1.0, 0.0, 10.0, n=300)
    assert lat.drift == pytest.approx(y, rel=1e-9)
    assert 0.0 < lat.max_ratio <= 1.0 and lat.mean_ratio < lat.max_ratio


def test_barbell_ends_pivoting_and_stays_stuck():
    obj = PlanarObject.barbell(0.2, 0.12, 0.3)
    r = obj.slide_full(0.3, 0.0, 15.0)
    assert r.pivot in (0, 1)
    tr = obj.trajectory(0.3, 0.0, 15.0, n=400)
    # Once pivoting, the stuck end is fixed in the start frame until rest.
    px, py = obj.points[r.pivot]
    wx = tr.x + np.cos(tr.theta) * px - np.sin(tr.theta) * py
    wy = tr.y + np.sin(tr.theta) * px + np.cos(tr.theta) * py
    assert abs(wx[-1] - wx[-2]) < 1e-9 and abs(wy[-1] - wy[-2]) < 1e-9


@pytest.mark.parametrize('shape', ['box', 'L'])
@pytest.mark.parametrize('twist', [(1.0, 0.2, 3.0), (0.5, 0.0, 20.0), (0.4, -0.2, -8.0)])
@pytest.mark.slow
def test_polygon_matches_converged_reference(shape, twist):
    obj = PlanarObject.polygon(BOX if shape == 'box' else L_SHAPE, 0.2)
    ref = _converged_reference(obj, *twist)
    got = obj.slide(*twist)
    scale = math.hypot(ref[0], ref[1])
    assert got[:2] == pytest.approx(tuple(ref[:2]), abs=1e-8 * scale)
    assert got[2] == pytest.approx(ref[2], abs=1e-8 * max(abs(ref[2]), 1.0))


@pytest.mark.slow
def test_box_matches_independent_grid_brute_force():
    # Midpoint grids converge like h² (the ICR sits inside the box): Richardson on h and h/2.
    obj = PlanarObject.polygon(BOX, 0.2)
    refs = []
    for n in (750, 1500):
        pts, w = rectangle_grid([(-0.06, -0.02, 0.06, 0.02)], n)
        refs.append(np.array(brute_slide(pts, w, obj.mass, obj.inertia, obj.friction,
                                         obj.gravity, 0.6, 0.1, 12.0, reg=1e-7, rtol=1e-8)))
    ref = refs[1] + (refs[1] - refs[0]) / 3.0
    got = obj.slide(0.6, 0.1, 12.0)
    assert got[:2] == pytest.approx(tuple(ref[:2]), abs=5e-6 * math.hypot(*ref[:2]))
    assert got[2] == pytest.approx(ref[2], rel=5e-6)


@pytest.mark.parametrize('shape, twist, tol, bound', [
    # A slow spin: at a loose tolerance late in the slide a point once counted as stuck
    # while it slid at the speed of the whole body (a 4 % error and a 10 s pivot).
    ('barbell', (1.0, 0.0, 0.5), 1e-8, 1e-7), ('barbell', (1.0, 0.0, 0.5), 1e-6, 1e-5),
    ('barbell', (0.5, 0.1, -5.0), 1e-8, 1e-7),
    # The ICR crosses the box's boundary, where the wrench is only C¹: steps end on the
    # crossing (without that, 8e-7 at 1e-8).
    ('box', (0.8, 0.3, -8.0), 1e-8, 3e-7), ('box', (0.5, 0.0, 20.0), 1e-8, 3e-7),
    ('box', (0.8, 0.3, -8.0), 1e-6, 1e-5)])
def test_loose_tolerance_slides_stay_close(shape, twist, tol, bound):
    # The inverse's Newton stages run on loose slides; they must track the accurate one.
    obj = PlanarObject.barbell(0.2, 0.12, 0.3) if shape == 'barbell' else \
        PlanarObject.polygon(BOX, 0.2)
    ref = obj.slide_full(*twist)
    got = slider.slide(obj, *twist, None, tol)
    scale = max(math.hypot(ref.x, ref.y), obj.rho * abs(ref.theta))
    err = max(abs(got.x - ref.x), abs(got.y - ref.y), obj.rho * abs(got.theta - ref.theta))
    assert err <= bound * scale
    assert got.duration == pytest.approx(ref.duration, rel=1e3 * bound)


def test_sliver_slides_like_the_converged_reference():
    """A 1 m × 1 mm rectangle: its ICR meets an edge almost tangentially (G nearly flat)."""
    obj = PlanarObject.polygon([(-0.5, -5e-4), (0.5, -5e-4), (0.5, 5e-4), (-0.5, 5e-4)], 0.2)
    twist = (0.33679961286132765, -0.18135363769456103, 1.0860999423902558)  # sim warm-up's
    got = slider.slide(obj, *twist)
    assert got.steps < 1000
    ref = _converged_reference(obj, *twist)
    assert (got.x, got.y, got.theta) == pytest.approx(tuple(ref), abs=1e-10)


def test_a_slide_the_integrator_cannot_follow_is_given_up(monkeypatch):
    monkeypatch.setattr(slider, 'MAX_STEPS', 5)
    with pytest.raises(ValueError, match='slide given up: 5 integrator steps'):
        slider.slide(PlanarObject.polygon(BOX, 0.2), 0.5, 0.1, 20.0)


@pytest.mark.parametrize('obj', [PlanarObject.barbell(0.2, 0.12, 0.3),
                                 PlanarObject.polygon(L_SHAPE, 0.3)])
def test_pure_translation_is_straight(obj):
    v = 0.8
    x, y, th = obj.slide(v * math.cos(0.4), v * math.sin(0.4), 0.0)
    d = v * v / (2 * obj.friction * obj.gravity)
    assert (x, y, th) == pytest.approx((d * math.cos(0.4), d * math.sin(0.4), 0.0), abs=1e-15)


def test_slide_is_not_scale_invariant():
    obj = PlanarObject.barbell(0.2, 0.12, 0.3)
    a = np.array(obj.slide(0.5, 0.1, 5.0))
    b = np.array(obj.slide(1.0, 0.2, 10.0))
    assert not np.allclose(4 * a, b, rtol=1e-3)


def test_recent_slides_answer_a_repeat_bit_for_bit():
    obj = PlanarObject.polygon(L_SHAPE, 0.3)
    twists = [(0.4 + 0.01 * k, 0.1, 3.0) for k in range(slider.RECENT + 1)]
    first = [obj.slide_full(*tw) for tw in twists]
    fresh = PlanarObject.polygon(L_SHAPE, 0.3)
    # The latest are remembered (the same object back), the oldest forgotten (slid again,
    # to the same result): a memo never changes an answer.
    assert obj.slide_full(*twists[-1]) is first[-1]
    again = obj.slide_full(*twists[0])
    assert again is not first[0] and again == first[0] == fresh.slide_full(*twists[0])
    # Another tolerance, or a copy on another surface, is its own slide.
    loose = slider.slide(obj, *twists[-1], None, slider.LOOSE)
    assert loose is not first[-1] and loose.x != first[-1].x
    slippery = obj.with_friction(0.1)
    assert slippery.slide_full(*twists[-1]) == fresh.with_friction(0.1).slide_full(*twists[-1])
    assert slippery.slide_full(*twists[-1]).x != first[-1].x
    obj.recent_slides.clear()
    assert obj.slide_full(*twists[-1]) is not first[-1]


@pytest.mark.parametrize('shape', ['barbell', 'L'])
@pytest.mark.parametrize('twist', [(1.0, 0.2, 3.0), (0.5, 0.0, 20.0), (0.3, -0.2, -5.0),
                                   (0.8, 0.1, 0.0)])
def test_rest_jacobian_matches_central_differences(shape, twist):
    obj = PlanarObject.barbell(0.2, 0.12, 0.3) if shape == 'barbell' else \
        PlanarObject.polygon(L_SHAPE, 0.3)
    vx, vy, om = twist

    def rest(tw):
        r = obj.slide_full(*tw)
        return np.array([r.x, r.y, r.theta])
    here = rest(twist)
    jac = slider.rest_jacobian(obj, vx, vy, om, here)

    def central(direction, h):
        step = h * np.asarray(direction)
        return (rest(np.add(twist, step)) - rest(np.subtract(twist, step))) / (2 * h)
    ref = np.column_stack([central(np.eye(3)[k], 1e-5 if k < 2 else 1e-4) for k in range(3)])
    assert np.max(np.abs(jac - ref)) <= 1e-3 * np.max(np.abs(ref))
    # Along the twist's own rate of change (from the physical wrench, not the integrator's
    # normalised one) the derivative is exact: the rest pose is constant along the slide.
    fx, fy, tau = obj.wrench(vx, vy, om)
    rate = np.array([fx / obj.mass + om * vy, fy / obj.mass - om * vx, tau / obj.inertia])
    exact = np.array([om * here[1] - vx, -om * here[0] - vy, -om])
    assert jac @ rate == pytest.approx(exact, rel=1e-9, abs=1e-12)
    along = central(rate / np.linalg.norm(rate), 1e-6) * np.linalg.norm(rate)
    assert np.max(np.abs(along - exact)) <= 1e-6 * np.max(np.abs(exact))


def test_trajectory_ends_at_the_rest_pose():
    obj = PlanarObject.polygon(BOX, 0.2)
    tr = obj.trajectory(0.7, 0.1, 6.0, n=150)
    assert len(tr.t) == 150 and np.all(np.diff(tr.t) > 0)
    assert (tr.x[-1], tr.y[-1], tr.theta[-1]) == obj.slide(0.7, 0.1, 6.0)
    assert tr.v[0] == pytest.approx(math.hypot(0.7, 0.1), rel=1e-6)
    assert tr.omega[0] == pytest.approx(6.0) and tr.v[-1] == 0.0 and tr.omega[-1] == 0.0
    # The dense samples behind it: velocities integrate to the path (trapezoid, coarse).
    rest, (t, x, y, th, vx, vy, om) = slider.sample(obj, 0.7, 0.1, 6.0, 150)
    assert (rest.x, rest.y) == (x[-1], y[-1]) and np.array_equal(t, tr.t)
    assert vx[0] == pytest.approx(0.7, rel=1e-6) and vy[0] == pytest.approx(0.1, rel=1e-6)
    assert np.trapezoid(vx, t) == pytest.approx(x[-1], rel=2e-3)
    assert np.trapezoid(vy, t) == pytest.approx(y[-1], abs=2e-3 * abs(x[-1]))


GOALS = [(0.3, 0.05, 1.0), (0.2, -0.1, -2.0), (0.05, 0.02, 3.0), (0.4, 0.0, 0.0),
         (0.15, 0.1, -0.3), (0.0, 0.0, 1.5)]


@pytest.mark.parametrize('shape', ['barbell', 'L'])
@pytest.mark.parametrize('goal', GOALS)
def test_inverse_round_trip(shape, goal):
    obj = PlanarObject.barbell(0.2, 0.12, 0.3) if shape == 'barbell' else \
        PlanarObject.polygon(L_SHAPE, 0.3)
    tw = obj.solve_inverse(*goal)
    x, y, th = obj.slide(*tw)
    assert (x, y) == pytest.approx(goal[:2], abs=1e-9 * max(math.hypot(*goal[:2]), 0.01))
    assert _wrap(th - goal[2]) == pytest.approx(0.0, abs=1e-9)
    if goal[2] == 0.0:
        assert tw[2] == 0.0


def test_inverse_picks_least_energy_branch():
    obj = PlanarObject.barbell(0.2, 0.12, 0.5)
    tw = obj.solve_inverse(0.1, 0.0, 3.0)
    e = obj.mass * (tw[0] ** 2 + tw[1] ** 2) + obj.inertia * tw[2] ** 2
    tw2 = obj.solve_inverse(0.1, 0.0, 3.0 - 2 * math.pi, branches=False)
    e2 = obj.mass * (tw2[0] ** 2 + tw2[1] ** 2) + obj.inertia * tw2[2] ** 2
    assert e <= e2 * (1 + 1e-9)
    assert obj.slide(*tw2)[2] == pytest.approx(3.0 - 2 * math.pi, abs=1e-9)


def test_inverse_admissible_refuses_a_turn_before_polishing_it():
    # Goal 2.0 rad: the near turn is far cheaper, so only it is solved — unless it is refused.
    obj = PlanarObject.barbell(0.2, 0.12, 0.4)
    goal = (0.15, 0.03, 2.0)
    asked = []

    def spin_left(tw, within=None):
        asked.append((tw, within))
        return tw[2] < 0.0
    tw = inverse.solve_inverse(obj, *goal, admissible=spin_left)
    assert tw[2] < 0.0 and obj.slide(*tw)[2] == pytest.approx(goal[2] - 2 * math.pi, abs=1e-9)
    assert tw == obj.solve_inverse(goal[0], goal[1], goal[2] - 2 * math.pi, branches=False)
    # The near turn is refused as a whole neighbourhood after the first stage (its iterate
    # within 1e-4 of the polished twist), before any loose slide; the far one is asked then
    # too, and again on its loose root (within ~1e-7 of the polished twist).
    near = obj.solve_inverse(*goal)
    early = inverse.EARLY_WITHIN
    assert [w for _, w in asked] == [early, early, None]
    assert np.allclose(asked[0][0], near, rtol=1e-4) and np.allclose(asked[2][0], tw, rtol=1e-6)
    with pytest.raises(ValueError, match='refused'):
        inverse.solve_inverse(obj, *goal, admissible=lambda tw, within=None: False)


@pytest.mark.parametrize('shape', ['barbell', 'box'])
@pytest.mark.parametrize('goal', [(0.1, 0.02, 2.9), (0.05, -0.03, -3.1), (0.2, 0.0, 3.0),
                                  (0.02, 0.01, 2.5)])
def test_inverse_least_energy_over_both_turns(shape, goal):
    # Near a half turn both rotation branches compete; the pruned search must still return
    # the cheaper of the two, each solved on its own.
    obj = PlanarObject.barbell(0.2, 0.12, 0.4) if shape == 'barbell' else \
        PlanarObject.polygon(BOX, 0.2)

    def energy(tw):
        return obj.mass * (tw[0] ** 2 + tw[1] ** 2) + obj.inertia * tw[2] ** 2
    best = energy(obj.solve_inverse(*goal))
    other = goal[2] - math.copysign(2 * math.pi, goal[2])
    each = []
    for a in (goal[2], other):
        try:
            each.append(energy(obj.solve_inverse(goal[0], goal[1], a, branches=False)))
        except ValueError:
            pass
    assert each and best <= min(each) * (1 + 1e-9)


@pytest.mark.parametrize('bad, exc', [(math.nan, ValueError), (math.inf, ValueError),
                                      (True, TypeError), ('1', TypeError), (None, TypeError)])
def test_bad_numbers_name_the_argument(bad, exc):
    obj = PlanarObject.barbell(0.2, 0.12)
    with pytest.raises(exc, match='omega'):
        obj.slide(1.0, 0.0, bad)
    with pytest.raises(exc, match='theta'):
        obj.solve_inverse(0.1, 0.0, bad)
    with pytest.raises(exc, match='mass'):
        PlanarObject.barbell(bad, 0.12)


def test_bad_shapes_are_rejected():
    with pytest.raises(ValueError, match='at least 3'):
        PlanarObject.polygon([(0, 0), (1, 0)], 1.0)
    with pytest.raises(ValueError, match='simple'):
        PlanarObject.polygon([(-1, -1), (1, 1), (1, -1), (-1, 1)], 1.0)
    with pytest.raises(ValueError, match='centroid'):
        PlanarObject.polygon([(0, 0), (1, 0), (1, 1), (0, 1)], 1.0)
    with pytest.raises(ValueError, match=r'at least 0\.001 m .* farthest is 0\.000707'):
        PlanarObject.polygon([(-5e-4, -5e-4), (5e-4, -5e-4), (5e-4, 5e-4), (-5e-4, 5e-4)], 1.0)
    with pytest.raises(ValueError, match='mass_ratio'):
        PlanarObject.barbell(1.0, 0.1, mass_ratio=1.0)
    with pytest.raises(ValueError, match='end_radius'):
        PlanarObject.barbell(1.0, 0.1, end_radius=0.06)
    cw = PlanarObject.polygon(BOX[::-1], 0.2)
    ccw = PlanarObject.polygon(BOX, 0.2)
    assert cw.inertia == pytest.approx(ccw.inertia) == pytest.approx(0.2 * (0.12 ** 2 + 0.04 ** 2)
                                                                     / 12)
    assert cw.slide(0.5, 0.1, 3.0) == pytest.approx(ccw.slide(0.5, 0.1, 3.0), abs=1e-12)


def test_object_attributes_for_the_nodes():
    bar = PlanarObject.barbell(0.2, 0.12, 0.3, end_radius=0.02)
    assert bar.radius == pytest.approx(0.7 * 0.12 + 0.02)
    assert bar.inertia == pytest.approx(0.2 * 0.3 * 0.7 * 0.12 ** 2)
    out = bar.outline()
    assert out[0] == out[-1]
    assert max(math.hypot(*p) for p in out) == pytest.approx(bar.radius)
    box = PlanarObject.polygon(BOX, 0.2)
    assert box.outline()[0] == box.outline()[-1] and len(box.outline()) == 5
    assert box.radius == pytest.approx(math.hypot(0.06, 0.02))


def test_inverse_of_an_object_without_an_equivalent_disc():
    # Mass ratio 1e-5: the disc's κ = 9 q (1 − q) is below the symmetric tables' range, so
    # the first Jacobian is finite differences (it was a ValueError about an inertia).
    bar = PlanarObject.barbell(0.2, 0.12, mass_ratio=1e-5, end_radius=0.02)
    goal = bar.slide(1.0, 0.0, 2.0)
    tw = bar.solve_inverse(*goal)
    assert bar.slide(*tw) == pytest.approx(goal, abs=1e-9)


# -- remembered roots (inverse.RecentRoots) ----------------------------------------------------
def _counting(monkeypatch):
    """
    Record (vx, vy, ω, tolerance) of every slide the inverse asks for.

    A slide asked again is answered from the object's remembered slides: the slides paid for
    are the distinct entries.
    """
    asked = []

    def counted(obj, vx, vy, omega, record=None, tol=slider.TOL):
        asked.append((vx, vy, omega, tol))
        return slider.slide(obj, vx, vy, omega, record, tol)
    monkeypatch.setattr(inverse, 'slide', counted)
    return asked


@pytest.mark.parametrize('shape', ['barbell', 'box'])
def test_a_remembered_root_starts_a_nearby_goal_and_finds_the_same_root(shape, monkeypatch):
    def make():
        return PlanarObject.barbell(0.2, 0.12, 0.3) if shape == 'barbell' else \
            PlanarObject.polygon(BOX, 0.2)
    goal, near = (0.25, 0.06, 1.2), (0.255, 0.057, 1.22)
    obj, fresh = make(), make()
    obj.solve_inverse(*goal)
    asked = _counting(monkeypatch)
    cold = fresh.solve_inverse(*near)
    cold_slides = len(set(asked))
    del asked[:]
    warm = obj.solve_inverse(*near)
    # The same root to the inverse's tolerance, from fewer slides: the first one asked is the
    # predictor's, 20x nearer the goal than the disc's guess.
    assert np.allclose(warm, cold, rtol=1e-9, atol=0.0)
    assert len(set(asked)) <= cold_slides - 2
    assert obj.slide(*warm) == pytest.approx(near, abs=1e-9)
    first = np.subtract(obj.slide(*asked[0][:3]), near) * (1.0, 1.0, obj.rho)
    assert np.linalg.norm(first) <= 1e-3 * math.hypot(*near[:2])


def test_friction_copies_share_their_roots_each_at_its_own_friction(monkeypatch):
    # μ g × c with the twist × √c keeps every rest pose, so a root solved at one friction
    # starts the same goal at any other exactly: the predictor is the root, scaled.
    bar = PlanarObject.barbell(0.2, 0.12, 0.3, friction=0.3)
    goal = (0.2, -0.05, -0.8)
    bar.solve_inverse(*goal)
    asked = _counting(monkeypatch)
    for mu in (0.306, 0.45):                    # the estimate moved by 2 %, or by half
        learnt = bar.with_friction(mu)
        assert learnt.recent_roots is bar.recent_roots
        del asked[:]
        warm = learnt.solve_inverse(*goal)
        warm_slides = len(set(asked))
        del asked[:]
        cold = PlanarObject.barbell(0.2, 0.12, 0.3, friction=mu).solve_inverse(*goal)
        assert np.allclose(warm, cold, rtol=1e-9, atol=0.0)
        assert warm_slides <= 2 and len(set(asked)) >= 6


def test_recent_roots_start_from_the_nearest_within_reach():
    roots = inverse.RecentRoots()
    jac = np.array([[2.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.5, 1.0]])
    roots.put((0.2, 0.0, 0.1), 2.0, (1.0, 0.1, 0.5), jac)
    roots.put((0.3, 0.0, 0.1), 2.0, (1.3, 0.1, 0.5), jac)
    u, got_jac, miss = roots.start((0.21, 0.01, 0.1), 2.0, 0.2)
    # The predictor step along the remembered Jacobian from the nearer root.
    assert miss == pytest.approx(math.hypot(0.01, 0.01))
    assert u == pytest.approx(np.array([1.0, 0.1, 0.5]) + np.linalg.solve(jac, [0.01, 0.01, 0]))
    assert np.array_equal(got_jac, jac)
    # At 4 % more friction: speeds × √1.04, the Jacobian ÷ √1.04 (exactly, at any friction).
    u2, jac2, _ = roots.start((0.21, 0.01, 0.1), 2.08, 0.2)
    assert u2 == pytest.approx(math.sqrt(1.04) * np.array(u))
    assert jac2 == pytest.approx(jac / math.sqrt(1.04))
    assert roots.start((0.2, 0.1, 0.1), 2.0, 0.2) is None        # half the goal scale away
    # A nearly singular Jacobian would ask for a step longer than half the root: not trusted.
    roots.clear()
    roots.put((0.2, 0.0, 0.1), 2.0, (1.0, 0.1, 0.5), np.diag([1.0, 1.0, 1e-4]))
    assert roots.start((0.2, 0.0, 0.11), 2.0, 0.2) is None
    assert roots.start((0.2, 0.0, 0.1), 2.0, 0.2)[0] == pytest.approx([1.0, 0.1, 0.5])


def test_a_false_root_costs_one_slide_and_never_the_answer(monkeypatch):
    # Only the solver remembers roots; one put by hand that is none (or that a slide cannot
    # follow) costs its first slide, then Newton starts from the disc's guess: the same answer.
    goal = (0.25, 0.06, 1.2)
    asked = _counting(monkeypatch)
    truth = PlanarObject.barbell(0.2, 0.12, 0.3).solve_inverse(*goal)
    cold = len(set(asked))
    for u in ((3.0, -2.0, 1.0), (1.3 * truth[0], truth[1], truth[2] / 1.3 * 0.3),
              (1e300, 1e300, 1e300), (0.0, 0.0, 0.0)):
        bar = PlanarObject.barbell(0.2, 0.12, 0.3)
        bar.recent_roots.put((goal[0], goal[1], bar.rho * goal[2]), bar.mu_g, u, np.eye(3))
        del asked[:]
        with np.errstate(all='ignore'):
            assert np.allclose(bar.solve_inverse(*goal), truth, rtol=1e-9, atol=0.0)
        assert len(set(asked)) <= cold + 1
    roots = inverse.RecentRoots()
    good = [(0.1, 0.0, 0.0), 1.0, (1.0, 0.0, 0.0), np.eye(3)]
    for k, bad, match in ((0, (math.nan, 0.0, 0.0), 'root goal must be'),
                          (1, 0.0, 'root mu_g must be'),
                          (2, (1.0, 0.0), 'root unknowns must have'),
                          (3, np.eye(2), 'root Jacobian must')):
        with pytest.raises(ValueError, match=match):
            roots.put(*(good[:k] + [bad] + good[k + 1:]))
    roots.put(*good)


def test_a_loose_stage_stops_at_its_noise_floor(monkeypatch):
    # Near a half turn this barbell's slides at 1e-6 miss by ~1e-5 m, above the stage's target
    # (1.7e-6 m): Newton crept down 1e-7 m a step through 95 of them (2 s) before going on.
    bar = PlanarObject.barbell(0.2, 0.12, 0.3)
    asked = _counting(monkeypatch)
    goal = (-0.0747, -0.0834, 3.1226)
    tw = bar.solve_inverse(*goal)
    assert len({a for a in asked if a[3] == inverse.LADDER[0][0]}) <= 40
    assert bar.slide(*tw) == pytest.approx(goal, abs=1e-9)


def test_newton_cuts_a_step_longer_than_the_twist(monkeypatch):
    # A Jacobian 1000x too small asks for a step 1000x too long: a twist that fast slides for
    # seconds (a warm start from a near-singular Jacobian took 7 s).  Cut to |u|, then halved.
    bar = PlanarObject.barbell(0.2, 0.12, 0.3)
    goal = (0.2, 0.05, 0.7)
    u0 = inverse.guess(bar, math.hypot(0.2, 0.05), math.atan2(0.05, 0.2), 0.7)
    jac = inverse.disc_jacobian(bar, u0) * 1e-3
    asked = _counting(monkeypatch)
    u, nr, _ = inverse.newton(bar, u0, goal, 0.2, jac=jac)
    size = math.sqrt(sum(v * v for v in u0))
    assert all(math.hypot(vx, vy, bar.rho * w) <= 2.0 * size + 1e-12 for vx, vy, w, _ in asked)
    assert nr <= 2e-11 * 0.2
    assert bar.slide(u[0], u[1], u[2] / bar.rho) == pytest.approx(goal, abs=1e-9)
