"""SlideTable: its fixed points and grids, and its flow (angle_path) against direct integration."""
import math

from impulse_ros.mechanics import Disc, Ring, SlidingObject
from impulse_ros.mechanics.symmetric.slide_table import GUESS_GRID, HALF_PI, SlideTable
import numpy as np
import pytest
from scipy.integrate import solve_ivp

SIGMA = np.concatenate([[0.0], np.geomspace(1e-4, 25.0, 60)])


def direct_flow(table, beta0, sigma):
    """dβ/dσ = −B/A from β0 by DOP853 at rtol 1e-12, on the table's own A, B."""
    def rhs(_, y):
        a, b = table.coefficients_unchecked(min(max(y[0], 0.0), HALF_PI))
        return [-float(b) / float(a)]
    sol = solve_ivp(rhs, (0.0, sigma[-1]), [beta0], method='DOP853', rtol=1e-12, atol=1e-15,
                    dense_output=True)
    return sol.sol(sigma)[0]


@pytest.mark.parametrize('beta0', [0.3, HALF_PI - 1e-4])
def test_the_puck_s_velocity_angle_follows_its_flow(puck, beta0):
    path = puck.table.angle_path(beta0, SIGMA)
    assert np.max(np.abs(path - direct_flow(puck.table, beta0, SIGMA))) < 1e-9


@pytest.mark.slow
@pytest.mark.parametrize('beta0', [1e-4, 0.3, 1.2, HALF_PI - 1e-4])
def test_the_velocity_angle_follows_its_flow(obj, beta0):
    table = obj.table
    err = np.max(np.abs(table.angle_path(beta0, SIGMA) - direct_flow(table, beta0, SIGMA)))
    assert err < 1e-9


@pytest.mark.slow
def test_a_profile_with_kinks_follows_its_flow():
    obj = SlidingObject(0.1, 0.05, support='profile', friction=0.2,
                        support_profile=([0.0, 0.02, 0.035, 0.05], [1.0, 0.3, 2.0, 0.5]))
    for beta0 in (0.05, 0.8, 1.5):
        path = obj.table.angle_path(beta0, SIGMA)
        assert np.max(np.abs(path - direct_flow(obj.table, beta0, SIGMA))) < 1e-9


@pytest.mark.slow
def test_fixed_points_stay_and_the_flow_approaches_an_attractor(obj):
    table = obj.table
    for root in (0.0, HALF_PI, *table.stable_points):
        assert np.all(table.angle_path(root, SIGMA) == root)
    path = table.angle_path(0.7, np.geomspace(1.0, 1e6, 13))
    gap = np.min(np.abs(path[:, None] - np.array(table.stable_points)[None]), axis=1)
    assert np.all(np.diff(gap) < 0.0) or gap[-1] < 1e-12


def test_a_puck_s_spin_dies_first_algebraically():
    # Solid-cylinder inertia on a ring (a hockey puck): B > 0 throughout, β → 0 slowly.
    puck = SlidingObject(0.17, 0.038, support='ring', friction=0.2)
    path = puck.table.angle_path(1.0, np.array([1.0, 10.0, 100.0, 1000.0]))
    assert np.all(np.diff(path) < 0.0) and path[-1] > 0.0
    assert path[-1] == pytest.approx(direct_flow(puck.table, 1.0, np.array([1000.0]))[0],
                                     abs=1e-9)
    assert math.isclose(puck.table.angle_path(1.0, np.array([0.0]))[0], 1.0, abs_tol=1e-14)
    for root in (0.0, HALF_PI):                      # pure slide, pure spin: they never change
        assert np.all(puck.table.angle_path(root, SIGMA) == root)


def test_a_fixed_point_on_a_grid_node_is_found():
    # The disc at κ = 3 has its attractor exactly at the rim breakpoint π/4, where B = 0 in
    # closed form: the scan for sign changes alone missed it (and the table had no attractor).
    table = SlideTable(Disc(), 3.0)
    assert table.stable_points == [math.pi / 4]
    near = SlideTable(Disc(), 3.0 * (1 + 1e-9))
    beta = np.linspace(0.0, HALF_PI, 501)
    assert np.max(np.abs(table.evaluate(beta) - near.evaluate(beta))) < 1e-7


@pytest.mark.parametrize('kappa', [0.5, 2.0, 3.0, 5.0])
def test_a_guess_grid_table_is_within_its_accuracy(kappa):
    exact, guess = SlideTable(Disc(), kappa), SlideTable(Disc(), kappa, GUESS_GRID)
    beta = np.linspace(0.0, HALF_PI, 3001)
    ref = exact.evaluate(beta)
    err = np.max(np.abs(guess.evaluate(beta) - ref) / np.abs(ref).max(axis=0))
    assert err < 1e-6 and guess.x.size < exact.x.size / 5


def test_a_table_refuses_a_bad_grid():
    with pytest.raises(ValueError, match='grid largest step'):
        SlideTable(Disc(), 2.0, (0.5, 1.03))
    with pytest.raises(ValueError, match='grid growth'):
        SlideTable(Disc(), 2.0, (0.01, 1.0))
    with pytest.raises(ValueError, match='grid largest step'):   # 1.7 GB for nothing
        SlideTable(Disc(), 2.0, (1e-5, 1.03))
    with pytest.raises(ValueError, match='grid growth'):
        SlideTable(Disc(), 2.0, (2.5e-3, 1.001))
    for bad in ('fine', 0.01, (0.01,), (0.01, 1.03, 2.0), None, {0.02, 1.3}):
        with pytest.raises(TypeError, match='grid must be'):
            SlideTable(Disc(), 2.0, bad)
    # A list is taken as the pair it holds, by the object too (its table cache needs a tuple).
    obj = SlidingObject(0.2, 0.05, grid=[0.02, 1.3])
    assert obj.table is SlideTable.for_shape(obj.support, obj.kappa, GUESS_GRID)
    assert SlideTable.for_shape(obj.support, obj.kappa, list(GUESS_GRID)) is obj.table
    assert SlideTable.for_shape(obj.support, obj.kappa, np.array(GUESS_GRID)) is obj.table
    with pytest.raises(TypeError, match='grid must be'):
        SlideTable.for_shape(obj.support, obj.kappa, {0.02, 1.3})
    with pytest.raises(TypeError, match='grid must be'):
        SlidingObject(0.2, 0.05, grid=0.02)


def test_a_support_beyond_the_tables_is_refused_naming_it():
    # A rim 1e-9 R across at κ = 1e-3: the ratio θ_f/x_f comes out non-monotone.
    with pytest.raises(ValueError, match=r'Ring\(radius=1e-09\) at κ = M R²/I = 0.001'):
        SlideTable(Ring(1e-9), 1e-3)
