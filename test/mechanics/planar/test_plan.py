"""Multi-strike planning, inward normals and re-slip of non-symmetric planar objects."""
import math

from impulse_ros.mechanics import Pose2D
from impulse_ros.mechanics.planar import inverse, slide as slider
from impulse_ros.mechanics.planar.chain import FRICTION_STEP, leg_twist, solve_legs, strike_table
from impulse_ros.mechanics.planar.chain import table_friction, TABLE_TOL
from impulse_ros.mechanics.planar.impact import approach_blocked, planar_impact, strike_for_twist
from impulse_ros.mechanics.planar.object import PlanarObject
from impulse_ros.mechanics.planar.plan import plan_planar_strike, plan_planar_strikes
from impulse_ros.mechanics.planar.support import PointSupport
from impulse_ros.mechanics.striker import Infeasibility, InfeasibleStrike, Strike, Striker
import numpy as np
from planar_brute_force import brute_slide, strike_in_body_frame
import pytest

BOX = [(-0.06, -0.02), (0.06, -0.02), (0.06, 0.02), (-0.06, 0.02)]
STRIKER = Striker(0.3, 0.5, 3.0)


@pytest.fixture(scope='module')
def bar():
    return PlanarObject.barbell(0.2, 0.12, 0.3)


@pytest.fixture(scope='module')
def box():
    return PlanarObject.polygon(BOX, 0.2)


def _play(obj, pose, strike, scale=1.0, striker=STRIKER):
    """Forward impact and slide of a world strike on the object at rest at ``pose``."""
    c, n, v = strike_in_body_frame(pose, strike)
    tw = planar_impact(obj, striker, c, n, (scale * v[0], scale * v[1]))[:3]
    x, y, th = obj.slide(*tw)
    cs, sn = math.cos(pose.theta), math.sin(pose.theta)
    return Pose2D(pose.x + cs * x - sn * y, pose.y + sn * x + cs * y, pose.theta + th)


def _reached(pose, goal, tol_xy, tol_th):
    return (math.hypot(pose.x - goal.x, pose.y - goal.y) <= tol_xy
            and abs(math.remainder(pose.theta - goal.theta, 2 * math.pi)) <= tol_th)


# -- inward normal (the sim's command gate) ---------------------------------------------------
def test_inward_normal_of_a_box_edge_vertex_and_off_boundary(box):
    pose = Pose2D(0.3, -0.1, 0.5)
    c, s = math.cos(pose.theta), math.sin(pose.theta)

    def world(p):
        return (pose.x + c * p[0] - s * p[1], pose.y + s * p[0] + c * p[1])
    # Bottom edge y = −0.02: inward normal +y in the body frame, i.e. yaw θ + π/2.
    assert box.inward_normal(pose, world((0.01, -0.02)), 1e-3) == \
        pytest.approx(math.remainder(pose.theta + math.pi / 2, 2 * math.pi), abs=1e-12)
    # Slightly outside the −x edge, within the tolerance: normal +x (yaw θ).
    assert box.inward_normal(pose, world((-0.0605, 0.0)), 1e-3) == pytest.approx(0.5)
    # At the (+x, +y) vertex: the bisector of −x and −y, yaw θ − 3π/4.
    got = box.inward_normal(pose, world((0.06, 0.02)), 1e-3)
    assert math.remainder(got - (pose.theta - 0.75 * math.pi), 2 * math.pi) == \
        pytest.approx(0.0, abs=1e-12)
    assert box.inward_normal(pose, world((0.0, 0.0)), 1e-3) is None         # the centre
    assert box.inward_normal(pose, world((-0.07, 0.0)), 1e-3) is None        # 1 cm off
    assert box.inward_normal((pose.x, pose.y, pose.theta), world((0.01, -0.02)), 1e-3) == \
        box.inward_normal(pose, world((0.01, -0.02)), 1e-3)
    with pytest.raises(ValueError, match='tolerance'):
        box.inward_normal(pose, (0.0, 0.0), -1.0)


def test_inward_normal_of_a_barbell_points_at_the_disc_centre(bar):
    pose = Pose2D(-0.2, 0.4, -1.0)
    c, s = math.cos(pose.theta), math.sin(pose.theta)
    ctr = bar.points[1]
    for a in (0.0, 1.0, 2.5, -2.0):
        p = (ctr[0] + bar.end_radius * math.cos(a), ctr[1] + bar.end_radius * math.sin(a))
        w = (pose.x + c * p[0] - s * p[1], pose.y + s * p[0] + c * p[1])
        got = bar.inward_normal(pose, w, 1e-4)
        assert math.remainder(got - (pose.theta + a + math.pi), 2 * math.pi) == \
            pytest.approx(0.0, abs=1e-12)
    # The massless rod between the discs is no contact surface.
    assert bar.inward_normal(pose, (pose.x, pose.y), 1e-3) is None


# -- strike feasibility -------------------------------------------------------------------------
def test_the_inner_faces_of_a_barbell_are_not_struck(bar):
    # Axial push along +x: both the outer face of the −x disc and the inner face of the +x
    # disc lie on the line of action; the striker cannot reach the inner face.
    inner = (bar.points[1][0] - bar.end_radius, 0.0)
    assert approach_blocked(bar, inner, (1.0, 0.0))
    outer = (bar.points[0][0] - bar.end_radius, 0.0)
    assert not approach_blocked(bar, outer, (1.0, 0.0))
    strike = strike_for_twist(bar, STRIKER, Pose2D(0.0, 0.0, 0.0), 0.5, 0.0, 0.0)
    assert strike.contact == pytest.approx(outer)


# -- multi-strike planning ----------------------------------------------------------------------
BAR_GOALS = [Pose2D(0.25, 0.1, 2.0), Pose2D(-0.1, 0.3, -2.5)]


@pytest.mark.parametrize('goal', BAR_GOALS)
def test_barbell_multi_strike_plan_reaches_the_goal(bar, goal):
    start = Pose2D(0.0, 0.0, 0.3)
    plans = plan_planar_strikes(bar, STRIKER, start, goal, max_strikes=4)
    assert 1 <= len(plans) <= 4
    assert _reached(plans[-1].predicted, goal, 1e-8, 1e-8)
    pose = start
    for p in plans:            # replayed through the forward impact and slide
        assert p.start == pose or _reached(p.start, pose, 1e-12, 1e-12)
        assert p.strike.speed <= STRIKER.max_speed * (1 + 1e-9)
        assert p.duration > 0.0
        assert p.distance == pytest.approx(math.hypot(p.predicted.x - p.start.x,
                                                      p.predicted.y - p.start.y))
        pose = _play(bar, pose, p.strike)
        assert _reached(pose, p.predicted, 1e-8, 1e-8)
    assert _reached(pose, goal, 1e-8, 1e-8)


def test_a_chain_continued_from_its_first_rest_starts_from_its_own_next_strike(monkeypatch):
    # Re-planned where the first strike left the object, the rest of a chain is one strike
    # that the chain has already solved: the re-plan starts from it (a few slides, not ~10).
    bar = PlanarObject.barbell(0.2, 0.12, 0.3)
    start, goal = Pose2D(0.0, 0.0, 0.3), BAR_GOALS[0]
    plans = plan_planar_strikes(bar, STRIKER, start, goal, max_strikes=4)
    assert len(plans) == 2
    asked = []
    slide = inverse.slide

    def counted(*args):
        asked.append(args)
        return slide(*args)
    monkeypatch.setattr(inverse, 'slide', counted)
    again = plan_planar_strikes(bar, STRIKER, plans[0].predicted, goal, max_strikes=4)
    assert len(again) == 1 and len(set(asked)) <= 2     # a repeated slide is remembered
    assert again[0].twist == pytest.approx(plans[1].twist, rel=1e-9)
    assert _reached(again[0].predicted, goal, 1e-8, 1e-8)


def test_a_plan_does_not_depend_on_which_friction_copy_built_the_strike_table():
    # The table's speeds are a fixed ladder: built at another μ it holds other rest poses and
    # seeds another chain (0.135 or 0.149 J where a new object plans 0.134 J).
    goal, start = Pose2D(0.25, 0.06, 1.2), Pose2D(0.0, 0.0, 0.0)
    fresh = plan_planar_strikes(PlanarObject.barbell(0.2, 0.12, 0.3), STRIKER, start, goal,
                                max_strikes=4, tolerance=(5e-3, 0.05))
    for mu in (0.35, 0.2):
        bar = PlanarObject.barbell(0.2, 0.12, 0.3)
        strike_table(bar.with_friction(mu), STRIKER.friction)
        again = plan_planar_strikes(bar, STRIKER, start, goal, max_strikes=4,
                                    tolerance=(5e-3, 0.05))
        assert [p.twist for p in again] == [p.twist for p in fresh]
        assert strike_table(bar, STRIKER.friction).mu_g == bar.mu_g


def test_closed_loop_with_a_perturbed_striker_reaches_goals(bar, box):
    # Each strike is played 2 % too fast; the loop re-plans from the pose it observes.
    rng = np.random.default_rng(7)
    for obj in (bar, box):
        for _ in range(1):
            d, h = rng.uniform(0.1, 0.5), rng.uniform(-math.pi, math.pi)
            start = Pose2D(0.0, 0.0, rng.uniform(-math.pi, math.pi))
            goal = Pose2D(d * math.cos(h), d * math.sin(h), rng.uniform(-math.pi, math.pi))
            pose = start
            for _ in range(8):
                if _reached(pose, goal, 5e-3, 0.05):
                    break
                plan = plan_planar_strikes(obj, STRIKER, pose, goal, max_strikes=4)
                pose = _play(obj, pose, plan[0].strike, scale=1.02)
            assert _reached(pose, goal, 5e-3, 0.05), (obj.kind, goal)


def test_an_object_blocking_every_approach_to_it_fails_naming_why():
    """A 15-pointed star with thin spikes: each edge's approach crosses another spike."""
    n, outer, inner = 15, 0.06, 0.01
    star = [(r * math.cos(math.pi * k / n), r * math.sin(math.pi * k / n))
            for k, r in zip(range(2 * n), [outer, inner] * n)]
    obj = PlanarObject.polygon(star, 0.2)       # regular: its centroid is the origin
    with pytest.raises(InfeasibleStrike, match='approach of the striker crosses') as err:
        plan_planar_strikes(obj, Striker(0.3, 0.5, 3.0), Pose2D(0.0, 0.0, 0.0),
                            Pose2D(0.3, 0.1, 0.5), max_strikes=4, tolerance=(5e-3, 0.05))
    assert Infeasibility.BLOCKED in err.value.causes


@pytest.mark.parametrize('kind, rel', [
    ('bar', (0.0046, 0.0, -0.084)), ('bar', (0.003, -0.003, 0.07)), ('bar', (0.02, 0.005, 0.03)),
    ('bar', (-0.01, 0.01, -0.14)), ('box', (0.012, -0.004, 0.008)), ('box', (0.0, 0.02, -0.1))])
def test_a_small_residual_gets_small_strikes(bar, box, kind, rel):
    # After an imperfect strike the residual is small; chains from the table's full-size
    # strikes reach it by excursions ten times larger (a 54 mm, 1.5 rad out-and-back for the
    # first goal), whose own errors would swamp it.  The planned legs scale with it instead.
    obj = bar if kind == 'bar' else box
    start = Pose2D(0.2, -0.1, 0.7)
    c, s = math.cos(start.theta), math.sin(start.theta)
    goal = Pose2D(start.x + c * rel[0] - s * rel[1], start.y + s * rel[0] + c * rel[1],
                  start.theta + rel[2])
    plans = plan_planar_strikes(obj, STRIKER, start, goal, max_strikes=4)
    assert _reached(plans[-1].predicted, goal, 1e-8, 1e-8)
    size = max(math.hypot(rel[0], rel[1]), obj.radius * abs(rel[2]))
    for p in plans:
        assert p.distance <= 3.0 * size
        assert abs(p.predicted.theta - p.start.theta) <= 3.0 * size / obj.radius


def test_a_goal_just_off_the_single_strike_slab_ends_with_one_near_strike():
    # A barbell's single strikes reach a thin slab of poses.  This goal lies 1.2 mm off it
    # (the rest of a strike at the edge of the cone, moved sideways): no exact single strike
    # exists, and exact re-planning on a real table would go on prepending small correcting
    # strikes.  With the tolerance, one strike that lands within a quarter of it ends the goal.
    bar = PlanarObject.barbell(0.2, 0.12, 0.3, 0.02, friction=0.36)
    striker = Striker(0.3, 0.28, 3.0)
    start = Pose2D(0.0, 0.0, 0.0)
    goal = Pose2D(-0.017461441830185442, -0.03060283021970594, -1.065602600389943)
    assert len(plan_planar_strikes(bar, striker, start, goal, max_strikes=4)) == 2
    tol = (5e-3, 0.05)
    near = plan_planar_strikes(bar, striker, start, goal, max_strikes=4, tolerance=tol)
    assert len(near) == 1
    assert _reached(near[0].predicted, goal, 0.25 * tol[0], 0.25 * tol[1])
    assert not _reached(near[0].predicted, goal, 1e-6, 1e-6)
    assert _reached(_play(bar, start, near[0].strike, striker=striker), goal, 0.25 * tol[0],
                    0.25 * tol[1])


def test_a_near_strike_out_of_reach_is_given_up_after_its_first_step(bar, monkeypatch):
    # Four Gauss-Newton steps from the table's nearest single strike: for a goal that needs
    # two strikes the first step's rate says that even quadratic convergence from there would
    # not come within reach (the goal just off the slab above still ends in one strike).
    table = strike_table(bar, STRIKER.friction)
    goal = (0.25, 0.06, 1.2)
    (feats, seed), = table.seeds(goal, 1, STRIKER, 1)
    slide, paid = slider.slide, {}
    for reach in (None, 1e-3):
        asked = []

        def counted(obj, vx, vy, omega, record=None, tol=slider.TOL):
            asked.append((vx, vy, omega, tol))
            return slide(obj, vx, vy, omega, record, tol)
        monkeypatch.setattr('impulse_ros.mechanics.planar.chain.slide', counted)
        monkeypatch.setattr(slider, 'slide', counted)     # the Jacobian's differences
        assert solve_legs(bar, table, feats, seed, goal, max_iter=4, min_drop=0.9, reach=reach,
                          accept=lambda r: math.hypot(*r) <= 1e-3) is None
        paid[reach] = len(set(asked))
    assert paid[1e-3] == 4 < paid[None]      # the seed, one Jacobian (two), the first step


def test_a_refused_turn_leaves_the_other_one_to_a_single_strike():
    # After the first strike of a chain lands 1 % long (a learnt-table run), the exact last
    # strike turns the barbell by −3.10 rad, though the equivalent disc rates the other turn
    # (+3.18 rad) cheaper and it has no strike.  That turn used to be tried twice and this one
    # never, and a second strike was planned.
    bar = PlanarObject.barbell(0.2, 0.12, 0.3, 0.02, friction=0.36)
    striker = Striker(0.3, 0.28, 3.0)
    start = Pose2D(-0.16151338834024712, -0.30939452884731594, 18.047273250906205)
    goal = Pose2D(-0.3200758477338609, -0.3398380212691005, 2.9351789289236114)
    first = Strike((-0.16662245794109076, -0.28537215042726205), 3.048476841387605,
                   (-0.6202470748951829, 0.018777759837503127))
    pose = _play(bar, start, first, 1.01, striker)
    last = plan_planar_strikes(bar, striker, pose, goal, max_strikes=4)
    assert len(last) == 1
    turn = last[0].predicted.theta - pose.theta
    assert turn == pytest.approx(math.remainder(goal.theta - pose.theta, 2 * math.pi))
    assert _reached(_play(bar, pose, last[0].strike, striker=striker), goal, 1e-9, 1e-9)


def test_a_learnt_striker_friction_reuses_its_step_of_the_table_ladder():
    # A learnt μ_s moves a little at every strike; a table per value cost 0.2–0.5 s and
    # 2–5 MB each, kept for good.  Within a step of the ladder they share one, built for the
    # step's μ_s at or below theirs, so its strikes stay inside every one of their cones.
    bar = PlanarObject.barbell(0.2, 0.12, 0.3)
    learnt = [0.3, 0.2981, 0.3049, 0.3012, 0.2964]
    tables = {id(strike_table(bar, mu)) for mu in learnt}
    assert len(bar.strike_tables) == len(tables) <= 2
    for mu in learnt + [0.0, 0.05, 1.0, FRICTION_STEP ** 7]:
        base = table_friction(mu)
        assert base <= mu * (1 + 1e-9) and (mu == 0.0 or mu < FRICTION_STEP * base)
    for mu in learnt:
        striker = Striker(mu, 0.5, 3.0)
        chain = plan_planar_strikes(bar, striker, Pose2D(0, 0, 0), Pose2D(0.35, 0.1, 2.0))
        pose = Pose2D(0, 0, 0)
        for leg in chain:
            strike_for_twist(bar, striker, leg.start, *leg.twist)     # inside its own cone
            pose = _play(bar, pose, leg.strike, striker=striker)
        assert _reached(pose, Pose2D(0.35, 0.1, 2.0), 1e-8, 1e-8)


def test_strike_table_serves_any_surface_friction_exactly(bar, box):
    # v²/(μ g) and ω/v are all a rest pose depends on: a table built on one μ serves another
    # by scaling its speeds by √(μ'/μ), and is shared by with_friction copies.
    for obj in (bar, box):
        table = strike_table(obj, STRIKER.friction)
        rough = obj.with_friction(0.41)
        assert strike_table(rough, STRIKER.friction) is table
        k = table.speed_factor(rough)
        assert k == pytest.approx(math.sqrt(0.41 / obj.friction))
        for i in (0, len(table.u) // 3, len(table.u) - 1):
            u = table.u[i]
            tw = leg_twist(rough, table.features[table.feat[i]], (u[0], u[1], k * u[2]),
                           table.phi_max)
            got = slider.slide(rough, *tw, None, TABLE_TOL)
            assert (got.x, got.y, got.theta) == pytest.approx(tuple(table.pose[i]), abs=1e-9)


def test_the_sim_strikes_the_true_boundary_of_a_mistracked_object(box):
    from impulse_ros.sim.puck import SimulatedPuck
    start = Pose2D(0.1, 0.2, 0.3)
    plan = plan_planar_strikes(box, STRIKER, start, Pose2D(0.3, 0.25, 0.8), max_strikes=1)[0]
    # The planner saw the box 0.3 mm and 0.004 rad off: the contact misses the true edge
    # by a fraction of a millimetre, and the striker meets the edge there instead.
    true = Pose2D(start.x + 3e-4, start.y - 1e-4, start.theta + 4e-3)
    point, normal = box.boundary_point(true, plan.strike.contact, 5e-3)
    assert 0.0 < math.hypot(point[0] - plan.strike.contact[0],
                            point[1] - plan.strike.contact[1]) < 1e-3
    assert box.inward_normal(true, point, 1e-9) == pytest.approx(normal)
    assert abs(math.remainder(normal - plan.strike.heading, 2 * math.pi)) < 1e-2
    puck = SimulatedPuck(box, STRIKER, true)
    _, duration = puck.strike(0.0, plan.strike.contact, plan.strike.velocity)
    puck.advance(duration + 1.0)
    assert _reached(puck.pose, plan.predicted, 0.02, 0.1)
    assert not _reached(puck.pose, plan.predicted, 1e-6, 1e-6)
    assert box.boundary_point(true, (true.x, true.y), 5e-3) is None   # the centre is off it


def test_single_strike_limit_raises_with_a_reason(bar):
    start, goal = Pose2D(0.0, 0.0, 0.0), Pose2D(0.25, 0.1, 2.0)
    with pytest.raises(InfeasibleStrike) as single:
        plan_planar_strike(bar, STRIKER, start, goal)
    with pytest.raises(InfeasibleStrike, match='within 1 strikes') as chain:
        plan_planar_strikes(bar, STRIKER, start, goal, max_strikes=1)
    with pytest.raises(InfeasibleStrike, match='coincide') as same:
        plan_planar_strikes(bar, STRIKER, start, start)
    assert single.value.reason is Infeasibility.NO_SINGLE
    assert chain.value.reason is Infeasibility.TOO_MANY
    assert same.value.reason is Infeasibility.COINCIDE


def test_a_reason_both_turns_give_is_said_once(box):
    # 1 km away: both rotation branches need the same 46.7 m/s (it was said twice).
    with pytest.raises(InfeasibleStrike, match='max_speed') as far:
        plan_planar_strike(box, STRIKER, Pose2D(0.0, 0.0, 0.0), Pose2D(1000.0, 0.0, 0.1))
    assert str(far.value).count('above striker.max_speed') == 1


# -- re-slip -----------------------------------------------------------------
def test_reslip_after_a_stick_matches_brute_force():
    # Three support points; the light one sticks, its static force then saturates and it
    # slips again before the object pivots to rest on another point.
    pts = np.array([(0.08, 0.0), (-0.02, 0.05), (-0.02, -0.05)])
    w = np.array([0.2, 0.4, 0.4])
    mass = 0.2
    inertia = mass * float(np.sum(w * np.sum(pts ** 2, axis=1)))
    obj = PlanarObject(PointSupport(pts, w, 0.01), mass, inertia, 0.25, 9.81)
    assert obj.kind == 'points' and obj.strike_tables == {}
    tw = (0.189, -0.324, -6.503)
    record = []
    got = slider.slide(obj, *tw, record)
    kinds = [type(item) for item in record]
    assert kinds == [slider.SlipRecord, slider.PivotRecord, slider.SlipRecord,
                     slider.PivotRecord]
    assert record[1].x_end > 0.0            # the first pivot ends in a re-slip
    assert record[3].x_end == 0.0 and record[3].point == 2   # the last one ends at rest
    assert record[0].sigma[0] == 0.0 and len(record[0].states) == len(record[0].sigma)
    # The regularised brute force converges linearly in δ; δ = 1e-8 m/s is ~1e-9 off.
    ref = brute_slide(pts, w, mass, inertia, 0.25, 9.81, *tw, reg=1e-8, rtol=1e-11)
    scale = math.hypot(ref[0], ref[1])
    assert (got.x, got.y) == pytest.approx(ref[:2], abs=1e-7 * scale)
    assert got.theta == pytest.approx(ref[2], abs=5e-8)
    assert got.pivot == 2


@pytest.mark.slow
def test_a_plan_depends_on_its_arguments_alone():
    # Issue 15: warm starts keyed by id() made a plan depend on earlier calls (a freed
    # object's id reused).  The same call gives the same chain after other plans, on other
    # objects (created and freed) and to other goals.
    bar = PlanarObject.barbell(0.17, 0.12, 0.5, end_radius=0.038)
    start, goal = Pose2D(0.0, 0.0, 0.0), Pose2D(0.1, 0.2, -1.2)
    first = plan_planar_strikes(bar, STRIKER, start, goal, max_strikes=4, tolerance=(5e-3, 0.05))
    for k in range(3):
        other = PlanarObject.barbell(0.17, 0.12, 0.5, end_radius=0.038)
        plan_planar_strikes(other, STRIKER, start, goal, max_strikes=4)
        plan_planar_strikes(other, STRIKER, first[0].predicted, goal, max_strikes=4,
                            tolerance=(5e-3, 0.05))
        del other
    again = plan_planar_strikes(bar, STRIKER, start, goal, max_strikes=4, tolerance=(5e-3, 0.05))
    assert [p.strike for p in again] == [p.strike for p in first]
    assert [p.twist for p in again] == [p.twist for p in first]
    # The cold search keeps the least energy among the chains it refines: 0.415 J before,
    # 0.179 J only from a warm start.
    assert sum(p.energy for p in first) <= 0.18
