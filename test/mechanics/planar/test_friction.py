"""Friction wrench of non-symmetric planar supports against independent brute-force sums."""
import math

from impulse_ros.mechanics.planar.friction import (
    far_field_residual, point_wrench, polygon_area, polygon_is_simple, polygon_wrench,
    polygon_wrench1, polygon_wrench_quadrature, triangle_rule, WrenchTable)
from impulse_ros.mechanics.planar.object import PlanarObject
import numpy as np
from planar_brute_force import barbell_support, grid_wrench, rectangle_grid
import pytest

BOX = [(-0.06, -0.02), (0.06, -0.02), (0.06, 0.02), (-0.06, 0.02)]
BOX_RECTS = [(-0.06, -0.02, 0.06, 0.02)]
# L shape: [0, 0.1] × [0, 0.03] ∪ [0, 0.03] × [0.03, 0.08], shifted to its centroid.
_L = [(0, 0), (0.1, 0), (0.1, 0.03), (0.03, 0.03), (0.03, 0.08), (0, 0.08)]
_LC = ((0.05 * 0.003 + 0.015 * 0.0015) / 0.0045, (0.015 * 0.003 + 0.055 * 0.0015) / 0.0045)
L_SHAPE = [(x - _LC[0], y - _LC[1]) for x, y in _L]
L_RECTS = [(-_LC[0], -_LC[1], 0.1 - _LC[0], 0.03 - _LC[1]),
           (-_LC[0], 0.03 - _LC[1], 0.03 - _LC[0], 0.08 - _LC[1])]
TWISTS = [(0.1, 0.05, 3.0), (0.01, 0.0, 1.0), (0.0, 0.0, 2.0), (1.0, 0.3, 2.0),
          (0.2, -0.1, -4.0), (1.0, 0.0, 0.05), (0.7, 0.7, 0.0), (-0.02, 0.01, 0.8)]


@pytest.fixture(scope='module')
def grids():
    return {'box': rectangle_grid(BOX_RECTS, 12000), 'L': rectangle_grid(L_RECTS, 8000)}


@pytest.mark.parametrize('shape', ['box', 'L'])
@pytest.mark.parametrize('twist', TWISTS)
def test_polygon_wrench_matches_dense_grid(grids, shape, twist):
    # Includes ICRs inside the polygon (spin-dominated twists) and near-pure translation.
    verts = BOX if shape == 'box' else L_SHAPE
    pts, w = grids[shape]
    ours = polygon_wrench(verts, twist)
    ref = grid_wrench(pts, w, *twist)
    assert ours[:3] == pytest.approx(ref, abs=5e-6)   # grid error O(h²) at the ICR


def test_closed_form_scalar_and_vector_agree():
    rng = np.random.default_rng(3)
    obj = PlanarObject.polygon(L_SHAPE, 0.3)
    tw = rng.normal(size=(200, 3)) * [1.0, 1.0, 30.0]
    vec = polygon_wrench(obj.vertices, tw)
    tab = obj.table
    for t, v in zip(tw, vec):
        s = polygon_wrench1(tab.edges, tab.area, *t)
        assert s == pytest.approx(tuple(v), abs=1e-10)


@pytest.mark.parametrize('icr', [(0.06, 0.02), (0.03, -0.02), (0.1, 0.02), (0.06, 0.0),
                                 (0.06 + 1e-12, 0.01), (0.06 - 1e-12, 0.01), (-0.2, 0.0),
                                 (0.0, 0.0), (-0.03, 0.02 - 1e-9)])
def test_closed_form_at_icrs_on_the_boundary(icr):
    # ICR on a vertex, on an edge, on an edge's extension, a hair either side of an edge:
    # the scalar form's one-logarithm branches against the vectorised asinh form.
    obj = PlanarObject.polygon(BOX, 0.2)
    tab = obj.table
    for om in (2.0, -7.0):
        tw = (om * icr[1], -om * icr[0], om)          # c = (−vy/ω, vx/ω)
        s = polygon_wrench1(tab.edges, tab.area, *tw)
        v = polygon_wrench(obj.vertices, tw)
        assert all(math.isfinite(x) for x in s)
        assert s == pytest.approx(tuple(v), abs=1e-12 * max(1.0, abs(om)))


def test_wrench_table_far_field_is_accurate():
    obj = PlanarObject.polygon(BOX, 0.2)
    tab = obj.table
    assert isinstance(tab, WrenchTable) and tab.max_error < 1e-9
    rng = np.random.default_rng(5)
    d = rng.normal(size=(500, 3))
    d[:, 2] *= 0.02                 # near pure translation: ICR far outside
    d /= np.linalg.norm(d, axis=1)[:, None]
    for di in d:
        tw = (di[0], di[1], di[2] / obj.rho)
        ref = polygon_wrench(obj.vertices, tw)
        got = tab.evaluate1(*di)
        assert got[:2] == pytest.approx(tuple(ref[:2]), abs=1e-9)
        assert got[2] * obj.rho == pytest.approx(ref[2], abs=1e-9 * obj.rho)
        assert got[3] == pytest.approx(ref[3], abs=1e-9)


@pytest.mark.parametrize('verts', [BOX, L_SHAPE], ids=['box', 'L'])
def test_wrench_table_cells_are_hermite_data_of_the_series(verts):
    """Each cell's corner value and slopes are the series' and its derivatives (differences)."""
    tab = WrenchTable(verts, 0.03)
    delta = 1e-5
    for i, j in [(3, 0), (10, 77), (26, 255), (29, 128)]:
        beta = tab.beta0 + (i - tab.pad) * tab.h_beta
        gamma = j * tab.h_gamma
        c = tab.coef[i, j]                      # (component, s power, t power) at s = t = 0
        b3, g3 = [beta - delta, beta, beta + delta], [gamma - delta, gamma, gamma + delta]
        f = far_field_residual(verts, 0.03, b3, g3)
        assert c[:, 0, 0] == pytest.approx(f[1, 1], abs=1e-15)
        d_beta = (f[2, 1] - f[0, 1]) / (2.0 * delta)
        d_gamma = (f[1, 2] - f[1, 0]) / (2.0 * delta)
        d_cross = (f[2, 2] - f[2, 0] - f[0, 2] + f[0, 0]) / (4.0 * delta * delta)
        assert c[:, 1, 0] == pytest.approx(d_beta * tab.h_beta, abs=1e-10)
        assert c[:, 0, 1] == pytest.approx(d_gamma * tab.h_gamma, abs=1e-10)
        assert c[:, 1, 1] == pytest.approx(d_cross * tab.h_beta * tab.h_gamma, abs=1e-8)


def test_wrench_table_built_cell_by_cell_is_the_whole_table():
    """A fresh table's scalar lookups (cells built as they are met) equal the vectorised one."""
    rng = np.random.default_rng(11)
    d = rng.normal(size=(400, 3))
    d[:, 2] *= 0.01
    d /= np.linalg.norm(d, axis=1)[:, None]
    tab = WrenchTable(L_SHAPE, 0.03)
    d = np.array([di for di in d if tab.covers(*di)])
    assert len(d) > 300
    got = np.array([tab.evaluate1(*di) for di in d])
    whole = WrenchTable(L_SHAPE, 0.03).evaluate(d)
    assert got == pytest.approx(whole, abs=1e-15)


@pytest.mark.parametrize('verts', [BOX, L_SHAPE, [(x + 0.02, y - 0.01) for x, y in L_SHAPE]],
                         ids=['box', 'L', 'L off its centroid'])
@pytest.mark.parametrize('icr, order', [(20.0, 10), (4.0, 30)])
def test_far_field_series_matches_quadrature(verts, icr, order):
    """The series against Gauss quadrature of the point wrench, where the field is smooth."""
    rho = 0.03
    radius = max(math.hypot(x, y) for x, y in verts)
    beta0 = math.atan2(icr * radius, rho)           # |c| = ρ tan β: icr R at β0
    beta = np.linspace(beta0, math.pi - beta0, 9)   # to ω < 0, through pure translation
    gamma = np.linspace(0.0, 2.0 * math.pi, 13)
    got = far_field_residual(verts, rho, beta, gamma, order)
    rule, area = triangle_rule(verts, 14), polygon_area(verts)
    for i, b in enumerate(beta):
        for j, g in enumerate(gamma):
            s = math.sin(b)
            tw = (s * math.cos(g), s * math.sin(g), math.cos(b) / rho)
            ref = np.array(polygon_wrench_quadrature(rule, area, tw), dtype=float)
            ref[:2] += (math.cos(g), math.sin(g))   # less pure translation, (−v̂, 0, |v|)
            ref[2] /= rho
            ref[3] -= s
            assert got[i, j] == pytest.approx(ref, abs=1e-14), (b, g)


def test_pure_translation_has_no_torque_and_full_force():
    for verts in (BOX, L_SHAPE):
        w = polygon_wrench(verts, (0.3, -0.4, 0.0))
        assert w[:3] == pytest.approx((-0.6, 0.8, 0.0), abs=1e-15)


def test_pure_spin_torque_is_mean_radius():
    # Pure spin about C: |τ| = μ M g ∫|r| dA / A (eq. 28's denominator).
    pts, w = rectangle_grid(BOX_RECTS, 12000)
    mean_r = float(np.sum(w * np.hypot(pts[:, 0], pts[:, 1])))
    got = polygon_wrench(BOX, (0.0, 0.0, 1.0))
    assert got[2] == pytest.approx(-mean_r, rel=1e-6)
    assert got[:2] == pytest.approx((0.0, 0.0), abs=1e-14)


@pytest.mark.parametrize('q', [0.5, 0.3, 0.8])
def test_barbell_wrench_matches_point_sum(q):
    obj = PlanarObject.barbell(0.2, 0.12, q)
    pts, w = barbell_support(0.12, q)
    for tw in TWISTS:
        fx, fy, tz = obj.wrench(*tw)
        ref = grid_wrench(pts, w, *tw)
        scale = obj.friction * obj.mass * obj.gravity
        assert (fx / scale, fy / scale, tz / scale) == pytest.approx(ref, abs=1e-14)


def test_point_wrench_stuck_point_contributes_nothing():
    out = point_wrench([(0.0, 0.0), (0.1, 0.0)], [0.5, 0.5], (0.0, 0.0, 1.0))
    assert out[:3] == pytest.approx((0.0, -0.5, -0.05))
    assert out[3] == pytest.approx(0.05)


def test_wrench_is_homogeneous_of_degree_zero():
    obj = PlanarObject.polygon(L_SHAPE, 0.3)
    a = np.array(obj.wrench(0.2, 0.1, 3.0))
    b = np.array(obj.wrench(2.0, 1.0, 30.0))
    assert a == pytest.approx(b, abs=1e-14)
    assert math.isfinite(float(obj.wrench(0.0, 0.0, 0.0)[2]))


def _pairs_reference(vertices):
    """Every pair of non-adjacent edges by the orientation test, one at a time (brute force)."""
    p = [tuple(map(float, v)) for v in vertices]
    n = len(p)

    def orient(a, b, c):
        return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])

    def on(a, b, c):
        return min(a[0], b[0]) <= c[0] <= max(a[0], b[0]) and \
            min(a[1], b[1]) <= c[1] <= max(a[1], b[1])
    for i in range(n):
        if p[i] == p[(i + 1) % n]:
            return False
        for j in range(i + 2, n - (i == 0)):
            a, b, c, d = p[i], p[(i + 1) % n], p[j], p[(j + 1) % n]
            d1, d2, d3, d4 = orient(c, d, a), orient(c, d, b), orient(a, b, c), orient(a, b, d)
            if (d1 * d2 < 0 and d3 * d4 < 0) or (d1 == 0 and on(c, d, a)) or \
                    (d2 == 0 and on(c, d, b)) or (d3 == 0 and on(a, b, c)) or \
                    (d4 == 0 and on(a, b, d)):
                return False
    return True


def test_polygon_is_simple_agrees_with_every_pair():
    rng = np.random.default_rng(7)
    for trial in range(600):
        n = int(rng.integers(3, 9))
        # Lattice points: collinear edges, touching vertices and repeats are common.
        v = rng.integers(0, 3 + trial % 3, (n, 2)) if trial % 2 else rng.uniform(-1, 1, (n, 2))
        assert polygon_is_simple(v) == _pairs_reference(v), v.tolist()


def test_polygon_is_simple_on_a_long_contour():
    t = np.linspace(0.0, 2.0 * np.pi, 4000, endpoint=False)
    ring = np.c_[np.cos(t), np.sin(t)]
    assert polygon_is_simple(ring)
    crossed = ring.copy()
    crossed[[100, 2100]] = crossed[[2100, 100]]   # two far vertices swapped: edges cross
    assert not polygon_is_simple(crossed)
