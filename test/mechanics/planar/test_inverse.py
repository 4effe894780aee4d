"""The strike for a twist on the friction cone's edge and either side of it (issue 15)."""
import math

from impulse_ros.mechanics import Pose2D
from impulse_ros.mechanics.planar.impact import planar_impact_at, strike_for_twist
from impulse_ros.mechanics.planar.object import PlanarObject
from impulse_ros.mechanics.striker import InfeasibleStrike, Striker
import numpy as np
import pytest

POSE = Pose2D(0.1, -0.2, 0.7)
BOX = [(-0.06, -0.02), (0.06, -0.02), (0.06, 0.02), (-0.06, 0.02)]


def _twist(obj, c, n, ratio, speed=2.2):
    """Body twist of an impulse at ``c`` with P_t / P_n = ``ratio`` (t = ẑ × n)."""
    t = np.array([-n[1], n[0]])
    ph = n + ratio * t
    v = speed * ph / math.hypot(*ph)
    return v[0], v[1], obj.mass * (c[0] * v[1] - c[1] * v[0]) / obj.inertia


def _round_trip(obj, st, tw):
    strike = strike_for_twist(obj, st, POSE, *tw, check_speed=False)
    got = planar_impact_at(obj, st, POSE, strike.contact, strike.heading, strike.velocity)
    err = np.array(got[:3]) - np.array(tw)
    scale = math.hypot(tw[0], tw[1], obj.rho * tw[2])
    return math.hypot(err[0], err[1], obj.rho * err[2]) / scale, math.hypot(*strike.velocity)


CASES = [(beta, side, mu, e) for beta in (2.0, 2.5, 3.5, 4.0) for side in (1.0, -1.0)
         for mu, e in ((0.3, 0.5), (1.0, 0.0), (0.05, 1.0))]


@pytest.mark.parametrize('beta,side,mu,e', CASES)
def test_barbell_edge_round_trip_and_neighbours(beta, side, mu, e):
    bar = PlanarObject.barbell(0.17, 0.12, 0.5, end_radius=0.038)
    st = Striker(mu, e, 3.0)
    u = np.array([math.cos(beta), math.sin(beta)])
    c, n = bar.points[1] + bar.end_radius * u, -u
    err_edge, sp_edge = _round_trip(bar, st, _twist(bar, c, n, side * mu))
    assert err_edge < 1e-9
    # The speed of a strike on the edge is that of one just inside (the map is continuous),
    # and comparable to the object's speed (2.2 m/s), not 1e9 times it.
    for inside in (1.0 - 1e-9, 1.0 - 1e-6):
        err, sp = _round_trip(bar, st, _twist(bar, c, n, side * mu * inside))
        assert err < 1e-9
        assert sp == pytest.approx(sp_edge, rel=1e-5)
    assert sp_edge < 20.0
    # Just outside the cone this contact is refused: another crossing of the line of action
    # (the far side of a disc) may take the impulse, or none.
    try:
        other = strike_for_twist(bar, st, POSE, *_twist(bar, c, n, side * mu * (1.0 + 1e-9)),
                                 check_speed=False).contact
    except InfeasibleStrike:
        other = None
    cs, sn = math.cos(POSE.theta), math.sin(POSE.theta)
    cw = (POSE.x + cs * c[0] - sn * c[1], POSE.y + sn * c[0] + cs * c[1])
    assert other is None or math.dist(other, cw) > 1e-6


@pytest.mark.parametrize('mu', [0.3, 0.8])
def test_polygon_edge_round_trip(mu):
    box = PlanarObject.polygon(BOX, 0.2)
    st = Striker(mu, 0.5, 3.0)
    for x in (-0.04, 0.0, 0.03):
        c, n = np.array([x, -0.02]), np.array([0.0, 1.0])
        for side in (1.0, -1.0):
            err, sp = _round_trip(box, st, _twist(box, c, n, side * mu))
            assert err < 1e-9 and sp < 20.0


def test_frictionless_striker_needs_no_tangential_speed():
    # μ_s = 0: the cone is the normal itself; the least-speed striker moves along it.
    box = PlanarObject.polygon(BOX, 0.2)
    st = Striker(0.0, 0.5, 3.0)
    c, n = np.array([0.02, -0.02]), np.array([0.0, 1.0])
    tw = _twist(box, c, n, 0.0)
    strike = strike_for_twist(box, st, Pose2D(0.0, 0.0, 0.0), *tw, check_speed=False)
    assert strike.velocity[0] == pytest.approx(0.0, abs=1e-12)
    err, _ = _round_trip(box, st, tw)
    assert err < 1e-9
