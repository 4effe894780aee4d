"""
Barbell slides settle for every surface and striker friction (issue 15).

A fast-spinning barbell touches zero slip at an end every half turn; where the centripetal
demand exceeds the friction there it slips through, and a marginal excess once made the
pivot and slip phases hand the point back and forth without progress.  The strike tables
(every slide the planner seeds from) are built over a grid of μ and μ_s.
"""
import math

from impulse_ros.config import make_object, make_striker
from impulse_ros.mechanics.planar.chain import StrikeTable
from impulse_ros.mechanics.planar.object import PlanarObject
import numpy as np
import pytest

SHIPPED = {'object.support': 'barbell', 'object.mass': 0.17, 'object.radius': 0.038,
           'object.length': 0.12, 'object.mass_ratio': 0.5, 'object.inertia': 0.0,
           'surface.friction': 0.25, 'surface.gravity': 9.81, 'striker.friction': 0.3,
           'striker.restitution': 0.5, 'striker.max_speed': 3.0}
MUS = [0.05, 0.12, 0.6, 1.5, 5.0]
MU_S = [0.0, 0.28, 0.29, 0.3, 1.0, 5.0]


@pytest.fixture(scope='module')
def shipped():
    obj = make_object(SHIPPED)
    assert isinstance(obj, PlanarObject) and obj.kind == 'barbell'
    return obj


@pytest.mark.parametrize('k,mu', list(enumerate(MUS)))
def test_strike_tables_settle_over_the_friction_grid(shipped, k, mu):
    # Each μ with one striker friction in turn (a barbell's table slides do not depend on
    # μ_s: its disc strikes are pushes through the disc centres), then every μ_s's speeds.
    obj = shipped.with_friction(mu)
    table = StrikeTable(obj, MU_S[k % len(MU_S)])
    assert np.all(np.isfinite(table.pose)) and table.n > 0
    values = dict(SHIPPED)
    for mu_s in MU_S:
        values['striker.friction'] = mu_s
        ok = table.feasible(make_striker(values), table.speed_factor(obj))
        assert ok.shape == (table.n,)


def test_the_reported_table_settles(shipped):
    # μ = 0.3716, μ_s 0.28–0.30: 'slide did not settle within 64 slip/stick phases'.
    obj = shipped.with_friction(0.3716)
    for mu_s in (0.28, 0.29, 0.30):
        assert np.all(np.isfinite(StrikeTable(obj, mu_s).pose))


@pytest.mark.parametrize('mu', [0.001, 0.005, 0.02])
@pytest.mark.slow
def test_slippery_fast_spins_settle(shipped, mu):
    # The table's fastest disc strikes on a slippery surface: hundreds of half turns, each
    # with an end touching zero slip and slipping through, then a pivot to rest.
    obj = shipped.with_friction(mu)
    for beta in np.linspace(0.0, 2.0 * math.pi, 7)[:-1] + 0.13:
        c = obj.points[1] + obj.end_radius * np.array([math.cos(beta), math.sin(beta)])
        n = -np.array([math.cos(beta), math.sin(beta)])
        omega = obj.mass * (c[0] * n[1] - c[1] * n[0]) / obj.inertia
        scale = 1.45 / math.hypot(1.0, obj.rho * omega)
        rest = obj.slide_full(scale * n[0], scale * n[1], scale * omega)
        assert math.isfinite(rest.x) and math.isfinite(rest.theta) and rest.duration > 0.0
