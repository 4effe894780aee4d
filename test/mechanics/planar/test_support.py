"""Support kinds of planar objects: their geometry, strike features and slide dynamics."""
import math

from impulse_ros.mechanics.planar.chain import strike_table
from impulse_ros.mechanics.planar.friction import point_wrench, polygon_wrench
from impulse_ros.mechanics.planar.object import PlanarObject
from impulse_ros.mechanics.planar.support import (
    DiscFeature, EdgeFeature, PointSupport, PolygonSupport)
import numpy as np
import pytest

BOX = [(-0.06, -0.02), (0.06, -0.02), (0.06, 0.02), (-0.06, 0.02)]


def test_polygon_support_orients_and_validates():
    cw = PolygonSupport.from_vertices(BOX[::-1])
    assert cw.area == pytest.approx(0.12 * 0.04) and cw.kind == 'polygon'
    assert cw.radius == pytest.approx(math.hypot(0.06, 0.02))
    with pytest.raises(ValueError, match='centroid'):
        PolygonSupport.from_vertices([(x + 0.01, y) for x, y in BOX])
    with pytest.raises(ValueError, match='simple'):
        PolygonSupport.from_vertices([BOX[0], BOX[2], BOX[1], BOX[3]])
    with pytest.raises(ValueError, match='at least 3'):
        PolygonSupport.from_vertices(BOX[:2])


def test_polygon_nearest_point_and_vertex_bisector():
    sup = PolygonSupport.from_vertices(BOX)
    dist, near, normal = sup.nearest(0.01, -0.03)             # below the bottom edge
    assert dist == pytest.approx(0.01) and near == pytest.approx((0.01, -0.02))
    assert normal == pytest.approx((0.0, 1.0))
    _, near, normal = sup.nearest(0.07, 0.03)                 # beyond the corner (0.06, 0.02)
    assert near == pytest.approx((0.06, 0.02))
    assert math.atan2(normal[1], normal[0]) == pytest.approx(-0.75 * math.pi)
    sup.check_contact(np.array([0.0, -0.02]), np.array([0.0, 1.0]), 1e-9)
    with pytest.raises(ValueError, match='boundary'):
        sup.check_contact(np.array([0.0, 0.0]), np.array([0.0, 1.0]), 1e-9)


def test_point_support_geometry_and_features():
    sup = PointSupport([(-0.04, 0.0), (0.08, 0.0)], [2 / 3, 1 / 3], 0.02, kind='barbell')
    assert sup.radius == pytest.approx(0.10)
    assert sup.mean_support_radius == pytest.approx(2 / 3 * 0.04 + 1 / 3 * 0.08)
    hits = sup.line_crossings(np.array([-0.2, 0.0]), np.array([1.0, 0.0]))
    assert sorted(round(float(c[0]), 12) for c, _ in hits) == [-0.06, -0.02, 0.06, 0.1]
    assert sup.blocks(np.array([-0.02, 0.0]), np.array([1.0, 0.0]), 1e-12)   # inner face
    assert not sup.blocks(np.array([-0.06, 0.0]), np.array([-1.0, 0.0]), 1e-12)
    feats = sup.features()
    assert all(isinstance(f, DiscFeature) for f in feats)
    c, n = feats[1].contact(0.0)
    assert c == pytest.approx((0.10, 0.0)) and n == pytest.approx((-1.0, 0.0))
    ring = sup.outline(16)
    assert ring[0] == ring[-1] and len(ring) == 2 * 17 + 1
    edges = PolygonSupport.from_vertices(BOX).features()
    assert all(isinstance(f, EdgeFeature) for f in edges) and len(edges) == 4
    c, n = edges[0].contact(0.0)                               # the bottom edge's middle
    assert c == pytest.approx((0.0, -0.02)) and n == pytest.approx((0.0, 1.0))


@pytest.mark.parametrize('shape', ['barbell', 'box'])
def test_dynamics_accel_is_the_scaled_wrench(shape):
    obj = PlanarObject.barbell(0.2, 0.12, 0.3) if shape == 'barbell' else \
        PlanarObject.polygon(BOX, 0.2)
    accel = obj.dynamics.accel_fn()
    rng = np.random.default_rng(3)
    # Directions near and far from pure translation (the polygon's table covers the latter).
    far = [np.array([1.0, 0.3, 1e-3]), np.array([0.2, -1.0, 5e-4])]
    for d in list(rng.normal(size=(6, 3))) + far:
        d = d / np.linalg.norm(d)
        tw = np.array([d[0], d[1], d[2] / obj.rho])
        ref = (point_wrench(obj.points, obj.weights, tw) if shape == 'barbell'
               else polygon_wrench(obj.vertices, tw))
        got = accel(*d)
        assert got[:2] == pytest.approx(ref[:2], abs=1e-9)
        assert got[2] == pytest.approx(ref[2] / obj.rho, abs=1e-9)
        assert got[3] == pytest.approx(ref[3], abs=1e-9)
    assert (len(obj.dynamics.stick) == 2) == (shape == 'barbell')
    assert (len(obj.dynamics.kinks) == 4) == (shape == 'box')


def test_with_friction_shares_support_dynamics_and_strike_tables():
    box = PlanarObject.polygon(BOX, 0.2)
    table = strike_table(box, 0.3)
    rough = box.with_friction(0.5)
    assert rough.support is box.support and rough.dynamics is box.dynamics
    assert rough.strike_tables is box.strike_tables and strike_table(rough, 0.3) is table
    assert rough.table is box.table and rough.mu_g == pytest.approx(0.5 * 9.81)
    assert repr(rough).startswith('PlanarObject.polygon(') and rough.kind == 'polygon'
    with pytest.raises(TypeError, match='Support'):
        PlanarObject('polygon', 0.2, 1e-4)
