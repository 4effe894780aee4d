"""Impact on non-symmetric planar objects (§4 generalised): Routh's method and its inverse."""
import math

from impulse_ros.mechanics import Pose2D
from impulse_ros.mechanics.planar.impact import contact_matrix, planar_impact, strike_for_twist
from impulse_ros.mechanics.planar.object import PlanarObject
from impulse_ros.mechanics.planar.plan import plan_planar_strike, plan_planar_strikes
from impulse_ros.mechanics.striker import Infeasibility, InfeasibleStrike, Striker
import numpy as np
from planar_brute_force import strike_in_body_frame
import pytest

BOX = [(-0.06, -0.02), (0.06, -0.02), (0.06, 0.02), (-0.06, 0.02)]


@pytest.fixture(scope='module')
def box():
    return PlanarObject.polygon(BOX, 0.2)


@pytest.fixture(scope='module')
def bar():
    return PlanarObject.barbell(0.2, 0.12, 0.3)


def test_head_on_through_centre_is_pure_translation(box):
    st = Striker(0.3, 0.5, 3.0)
    vx, vy, om, (pn, pt), stuck = planar_impact(box, st, (-0.06, 0.0), (1.0, 0.0), (1.0, 0.0))
    assert (vx, vy, om) == pytest.approx((1.5, 0.0, 0.0), abs=1e-15) and stuck and pt == 0.0


def test_normal_off_centre_couples_tangent(box):
    # Frictionless striker: impulse along n only; Poisson = Newton here: P_n = (1+e) u_n / k_nn.
    st = Striker(0.0, 0.5, 3.0)
    c, n = np.array([-0.06, 0.015]), np.array([1.0, 0.0])
    k = contact_matrix(box, c)
    vx, vy, om, (pn, pt), _ = planar_impact(box, st, c, n, (1.0, 0.0))
    assert pn == pytest.approx(1.5 / k[0, 0]) and pt == 0.0
    assert om == pytest.approx(-0.015 * pn / box.inertia)      # c × P with P = (P_n, 0)
    assert (vx, vy) == pytest.approx((pn / box.mass, 0.0))


def test_sticking_impact_leaves_contact_point_with_striker(box):
    # Rough striker, e = 0: the contact point leaves with the striker's velocity (full stick).
    st = Striker(2.0, 0.0, 3.0)
    c = np.array([0.02, -0.02])
    vel = np.array([0.05, 1.0])
    vx, vy, om, imp, stuck = planar_impact(box, st, c, (0.0, 1.0), vel)
    assert stuck
    u = np.array([vx - om * c[1], vy + om * c[0]])
    assert u == pytest.approx(vel, abs=1e-12)


def test_slip_saturates_the_cone(box):
    st = Striker(0.2, 0.5, 3.0)
    _, _, _, (pn, pt), stuck = planar_impact(box, st, (0.0, -0.02), (0.0, 1.0), (-2.0, 1.0))
    assert not stuck and abs(pt) == pytest.approx(0.2 * pn, rel=1e-12)


def test_bad_contacts_are_rejected(box, bar):
    st = Striker()
    with pytest.raises(ValueError, match='boundary'):
        planar_impact(box, st, (0.0, 0.0), (1.0, 0.0), (1.0, 0.0))
    with pytest.raises(ValueError, match='approach'):
        planar_impact(box, st, (-0.06, 0.0), (1.0, 0.0), (-1.0, 0.0))
    with pytest.raises(ValueError, match='normal'):
        planar_impact(box, st, (-0.06, 0.0), (0.0, 1.0), (1.0, 0.0))
    with pytest.raises(ValueError, match='end disc'):
        planar_impact(bar, st, (0.0, 0.0), (1.0, 0.0), (1.0, 0.0))
    with pytest.raises(TypeError, match='velocity'):
        planar_impact(box, st, (-0.06, 0.0), (1.0, 0.0), ('a', 0.0))


FEASIBLE = None     #: a round-trip case that must be feasible (the others name the reason)


@pytest.mark.parametrize('shape, twist, reason', [
    ('box', (0.8, 0.1, 3.0), FEASIBLE),
    ('box', (0.5, -0.2, -6.0), Infeasibility.OUTSIDE_CONE),     # |P_t|/P_n = 2.5
    ('box', (1.0, 0.0, 0.0), FEASIBLE),
    ('box', (0.3, 0.4, 2.0), Infeasibility.OUTSIDE_CONE),       # |P_t|/P_n = 0.75
    ('bar', (0.8, 0.1, 3.0), Infeasibility.OUTSIDE_CONE),       # blocked or outside the cone
    ('bar', (0.5, -0.2, -6.0), FEASIBLE),
    ('bar', (1.0, 0.0, 0.0), FEASIBLE),
    ('bar', (0.3, 0.4, 2.0), Infeasibility.MISSES),             # line of action between discs
])
def test_inverse_then_forward_round_trip(box, bar, shape, twist, reason):
    obj = box if shape == 'box' else bar
    st = Striker(0.3, 0.5, 5.0)
    pose = Pose2D(0.1, -0.2, 0.7)
    if reason is not FEASIBLE:
        with pytest.raises(InfeasibleStrike) as exc:
            strike_for_twist(obj, st, pose, *twist)
        assert exc.value.reason is reason
        return
    strike = strike_for_twist(obj, st, pose, *twist)
    assert math.hypot(*strike.velocity) <= st.max_speed
    c, n, v = strike_in_body_frame(pose, strike)
    assert obj.boundary_point(Pose2D(0.0, 0.0, 0.0), c, 1e-9) is not None   # on the boundary
    vx, vy, om, (pn, pt), _ = planar_impact(obj, st, c, n, v)
    assert (vx, vy, om) == pytest.approx(twist, abs=1e-9)
    assert pn > 0.0 and abs(pt) <= st.friction * pn * (1.0 + 1e-12)   # inside the cone


def test_barbell_inverse_on_the_cone_boundary(bar):
    # Strike the +x disc with the impulse exactly on the cone edge: still feasible.
    st = Striker(0.3, 0.5, 5.0)
    ctr = bar.points[1]
    n = np.array([0.0, 1.0])
    c = ctr - bar.end_radius * n
    p = np.array([0.3, 1.0]) * 0.1             # |P_t| = μ P_n
    tw = (p[0] / bar.mass, p[1] / bar.mass, (c[0] * p[1] - c[1] * p[0]) / bar.inertia)
    strike = strike_for_twist(bar, st, Pose2D(0.0, 0.0, 0.0), *tw)
    cb, nb, vb = strike_in_body_frame(Pose2D(0.0, 0.0, 0.0), strike)
    assert planar_impact(bar, st, cb, nb, vb)[:3] == pytest.approx(tw, abs=1e-9)
    tw_out = (p[0] * 1.2 / bar.mass, p[1] / bar.mass,
              (c[0] * p[1] - c[1] * p[0] * 1.2) / bar.inertia)
    with pytest.raises(InfeasibleStrike) as exc:
        strike_for_twist(bar, st, Pose2D(0.0, 0.0, 0.0), *tw_out)
    assert exc.value.reason is Infeasibility.OUTSIDE_CONE


def test_spin_without_translation_is_infeasible(box):
    with pytest.raises(InfeasibleStrike, match='without translation') as exc:
        strike_for_twist(box, Striker(), Pose2D(0, 0, 0), 0.0, 0.0, 3.0)
    assert exc.value.reason is Infeasibility.OUTSIDE_CONE


def test_plan_single_strike_reaches_goal(box):
    st = Striker(0.4, 0.5, 3.0)
    start, goal = Pose2D(0.2, 0.1, 0.5), Pose2D(0.45, 0.2, 0.9)
    plan = plan_planar_strike(box, st, start, goal)
    assert (plan.predicted.x, plan.predicted.y) == pytest.approx((goal.x, goal.y), abs=1e-9)
    assert math.remainder(plan.predicted.theta - goal.theta, 2 * math.pi) == \
        pytest.approx(0.0, abs=1e-9)
    # Replaying the strike through the forward impact and slide lands on the goal.
    c, n, v = strike_in_body_frame(start, plan.strike)
    tw = planar_impact(box, st, c, n, v)[:3]
    x, y, th = box.slide(*tw)
    cs, sn = math.cos(start.theta), math.sin(start.theta)
    assert (start.x + cs * x - sn * y, start.y + sn * x + cs * y) == \
        pytest.approx((goal.x, goal.y), abs=1e-8)


def test_plan_two_strikes_when_one_cannot(box):
    st = Striker(0.3, 0.5, 3.0)
    start, goal = Pose2D(0.0, 0.0, 0.0), Pose2D(0.05, 0.0, 2.5)
    with pytest.raises(InfeasibleStrike) as exc:
        plan_planar_strike(box, st, start, goal)
    assert exc.value.reason is Infeasibility.NO_SINGLE
    plans = plan_planar_strikes(box, st, start, goal, max_strikes=4)
    assert 2 <= len(plans) <= 4
    end = plans[-1].predicted
    assert (end.x, end.y) == pytest.approx((goal.x, goal.y), abs=1e-8)
    assert math.remainder(end.theta - goal.theta, 2 * math.pi) == pytest.approx(0.0, abs=1e-8)
