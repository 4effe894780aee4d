import math

from hypothesis import given, settings
from hypothesis import strategies as st
from impulse_ros.mechanics import cone_limit, impact, InfeasibleStrike, strike_for, Striker
import pytest


def test_head_on_strike_is_pure_translation(puck, striker):
    hit = impact(puck, striker, (0.0, 0.0), (-puck.radius, 0.0), (1.0, 0.0))
    assert hit.velocity == pytest.approx((1.5, 0.0))  # (1 + e) V for an infinite-mass striker
    assert hit.omega == 0.0 and hit.sticking


def test_oblique_sticking_matches_routh(puck, striker):
    # Eqs. 30–34: v_sx = (1/m + r²/I) P_x, v_sy = P_y / (m (1 + e)).
    vt, vn = 0.05, 1.0
    hit = impact(puck, striker, (0.0, 0.0), (0.0, -puck.radius), (-vt, vn))  # n = +y, t = ẑ×n = −x
    m, inertia, r = puck.mass, puck.inertia, puck.radius
    pt = vt / (1 / m + r * r / inertia)
    assert hit.sticking
    assert hit.impulse == pytest.approx((m * 1.5 * vn, pt))
    assert hit.velocity == pytest.approx((-pt / m, 1.5 * vn))
    assert hit.omega == pytest.approx(-r * pt / inertia)
    assert hit.omega < 0  # pushing the bottom of the rim towards −x spins it clockwise


def test_slip_saturates_at_cone(puck, striker):
    hit = impact(puck, striker, (0.0, 0.0), (0.0, -puck.radius), (-2.0, 1.0))
    assert not hit.sticking
    pn, pt = hit.impulse
    assert abs(pt) == pytest.approx(striker.friction * pn)
    assert puck.radius * abs(hit.omega) / hit.speed == pytest.approx(
        cone_limit(puck, striker), rel=1e-12
    )


@settings(max_examples=200, deadline=None)
@given(
    heading=st.floats(-math.pi, math.pi),
    v0=st.floats(0.05, 2.0),
    frac=st.floats(-0.999, 0.999),
    cx=st.floats(-1, 1),
    cy=st.floats(-1, 1),
)
def test_inverse_then_forward_impact(puck, striker, heading, v0, frac, cx, cy):
    omega0 = frac * cone_limit(puck, striker) * v0 / puck.radius
    s = strike_for(puck, striker, (cx, cy), heading, v0, omega0, check_speed=False)
    assert math.hypot(s.contact[0] - cx, s.contact[1] - cy) == pytest.approx(puck.radius)
    hit = impact(puck, striker, (cx, cy), s.contact, s.velocity)
    assert hit.sticking
    assert hit.speed == pytest.approx(v0, rel=1e-9)
    assert math.remainder(hit.heading - heading, 2 * math.pi) == pytest.approx(0.0, abs=1e-9)
    assert hit.omega == pytest.approx(omega0, rel=1e-9, abs=1e-12)


def test_cone_eq_38(puck, striker):
    k = puck.inertia / (puck.mass * puck.radius) * math.sqrt(1 + 1 / striker.friction**2)
    assert cone_limit(puck, striker) == pytest.approx(puck.radius / k)
    w_edge = 1.0 / k
    strike_for(puck, striker, (0, 0), 0.0, 1.0, 0.999 * w_edge)
    with pytest.raises(InfeasibleStrike, match='friction cone'):
        strike_for(puck, striker, (0, 0), 0.0, 1.0, 1.01 * w_edge)
    with pytest.raises(InfeasibleStrike):
        strike_for(puck, striker, (0, 0), 0.0, 0.0, 1.0)


def test_speed_limit(puck):
    slow = Striker(0.3, 0.5, max_speed=0.5)
    with pytest.raises(InfeasibleStrike, match='max_speed'):
        strike_for(puck, slow, (0, 0), 0.0, 2.0, 0.0)


def test_bad_strikes_rejected(puck, striker):
    with pytest.raises(ValueError, match='rim'):
        impact(puck, striker, (0, 0), (0.5 * puck.radius, 0.0), (-1.0, 0.0))
    with pytest.raises(ValueError, match='approach'):
        impact(puck, striker, (0, 0), (-puck.radius, 0.0), (-1.0, 0.0))


@pytest.mark.parametrize(
    'kw, name',
    [
        ({'friction': -0.1}, 'friction'),
        ({'restitution': 1.5}, 'restitution'),
        ({'max_speed': 0.0}, 'max_speed'),
        ({'max_speed': float('nan')}, 'max_speed'),
    ],
)
def test_striker_validation(kw, name):
    with pytest.raises(ValueError, match=name):
        Striker(**kw)
