"""Poses, SE(2) and angles (impulse_ros.mechanics.geometry) against matrices built here."""
import math

from impulse_ros.mechanics.geometry import Pose2D, pose_after_slide, rotate, slide_path
from impulse_ros.mechanics.geometry import wrap_angle
import numpy as np
import pytest


def _matrix(pose):
    """Return the 3×3 homogeneous transform of a pose (body frame to world)."""
    c, s = math.cos(pose.theta), math.sin(pose.theta)
    return np.array([[c, -s, pose.x], [s, c, pose.y], [0.0, 0.0, 1.0]])


def _pose_of(matrix):
    """Return (x, y, θ) of a homogeneous transform, θ in (−π, π]."""
    return matrix[0, 2], matrix[1, 2], math.atan2(matrix[1, 0], matrix[0, 0])


def _same_pose(pose, matrix, tol=1e-12):
    """Whether a pose and a transform agree: position and yaw modulo 2π."""
    x, y, th = _pose_of(matrix)
    dth = (pose.theta - th + math.pi) % (2.0 * math.pi) - math.pi
    return abs(pose.x - x) <= tol and abs(pose.y - y) <= tol and abs(dth) <= tol


def _random_poses(n, seed):
    rng = np.random.default_rng(seed)
    return [Pose2D(*rng.uniform(-2.0, 2.0, 2), rng.uniform(-4.0, 4.0)) for _ in range(n)]


# -- validation --------------------------------------------------------------------------------
@pytest.mark.parametrize('field, args', [
    ('x', (math.nan, 0.0, 0.0)), ('y', (0.0, math.inf, 0.0)), ('theta', (0.0, 0.0, -math.inf)),
])
def test_pose_refuses_a_non_finite_field_and_names_it(field, args):
    with pytest.raises(ValueError, match=f'pose {field} must be finite'):
        Pose2D(*args)


@pytest.mark.parametrize('field, args', [
    ('x', ('1', 0.0)), ('y', (0.0, None)), ('theta', (0.0, 0.0, True)),
])
def test_pose_refuses_a_non_number_and_names_it(field, args):
    with pytest.raises(TypeError, match=f'pose {field} must be a real number'):
        Pose2D(*args)


def test_pose_stores_floats_and_defaults_theta_to_zero():
    p = Pose2D(1, np.int64(2))
    assert (p.x, p.y, p.theta) == (1.0, 2.0, 0.0)
    assert all(type(v) is float for v in (p.x, p.y, p.theta))
    q = Pose2D(np.float64(0.5), 1.0, np.float32(0.25))
    assert all(type(v) is float for v in (q.x, q.y, q.theta))


def test_pose_accepts_finite_fields_whose_sum_overflows():
    # Plain finite floats skip the per-field checks; their sum overflowing must not refuse them.
    p = Pose2D(1e308, 1e308, 1e308)
    assert (p.x, p.y, p.theta) == (1e308, 1e308, 1e308)
    with pytest.raises(ValueError, match='pose theta must be finite'):
        Pose2D(1e308, 1e308, math.nan)


# -- metric helpers ----------------------------------------------------------------------------
def test_distance_to_is_euclidean_and_ignores_yaw():
    assert Pose2D(1.0, 2.0, 0.3).distance_to(Pose2D(4.0, -2.0, -2.0)) == pytest.approx(5.0)
    with pytest.raises(TypeError, match='other'):
        Pose2D(0.0, 0.0).distance_to((1.0, 1.0, 0.0))


def test_angle_error_is_the_wrapped_absolute_difference():
    a = Pose2D(0.0, 0.0, 3.0)
    # 3.0 → −3.0 is 0.283 rad the short way round, not 6 rad.
    assert a.angle_error(Pose2D(5.0, 5.0, -3.0)) == pytest.approx(2.0 * math.pi - 6.0)
    assert a.angle_error(Pose2D(0.0, 0.0, 3.0 + 4.0 * math.pi)) == pytest.approx(0.0, abs=1e-12)
    assert Pose2D(0.0, 0.0, 0.0).angle_error(Pose2D(0.0, 0.0, -math.pi)) == \
        pytest.approx(math.pi)


def test_toward_interpolates_position_and_turns_the_short_way():
    a, b = Pose2D(0.0, 0.0, 3.0), Pose2D(2.0, -4.0, -3.0)
    mid = a.toward(b, 0.5)
    short = 2.0 * math.pi - 6.0          # +0.283 rad, through π
    assert (mid.x, mid.y) == pytest.approx((1.0, -2.0))
    assert mid.theta == pytest.approx(3.0 + 0.5 * short)
    end = a.toward(b, 1.0)
    assert end.theta == pytest.approx(3.0 + short)    # same yaw as b, modulo 2π
    assert math.cos(end.theta - b.theta) == pytest.approx(1.0)


def test_toward_with_an_explicit_rotation_turns_that_much():
    a, b = Pose2D(0.0, 0.0, 0.0), Pose2D(1.0, 0.0, 0.5)
    long_way = 0.5 - 2.0 * math.pi
    assert a.toward(b, 0.25, rotation=long_way).theta == pytest.approx(0.25 * long_way)
    assert a.toward(b, 0.0, rotation=long_way) == Pose2D(0.0, 0.0, 0.0)


def test_heading_to_is_the_direction_between_positions():
    a = Pose2D(1.0, 1.0, 2.0)
    assert a.heading_to(Pose2D(1.0, 3.0, -1.0)) == pytest.approx(math.pi / 2)
    assert a.heading_to(Pose2D(0.0, 0.0, 0.0)) == pytest.approx(-0.75 * math.pi)
    assert a.heading_to(Pose2D(-1.0, 1.0)) == pytest.approx(math.pi)


# -- SE(2) -------------------------------------------------------------------------------------
def test_compose_matches_the_product_of_homogeneous_matrices():
    poses = _random_poses(40, 1)
    for a, b in zip(poses[::2], poses[1::2]):
        assert _same_pose(a.compose(b), _matrix(a) @ _matrix(b))
        # The yaws add literally (no wrapping), so branches of rotation survive composition.
        assert a.compose(b).theta == pytest.approx(a.theta + b.theta, abs=1e-15)


def test_compose_is_associative():
    poses = _random_poses(30, 2)
    for a, b, c in zip(poses[::3], poses[1::3], poses[2::3]):
        left, right = a.compose(b).compose(c), a.compose(b.compose(c))
        assert (left.x, left.y, left.theta) == pytest.approx((right.x, right.y, right.theta),
                                                             abs=1e-12)


def test_the_origin_is_the_identity_of_compose():
    e = Pose2D(0.0, 0.0, 0.0)
    for p in _random_poses(10, 3):
        for q in (e.compose(p), p.compose(e)):
            assert (q.x, q.y, q.theta) == pytest.approx((p.x, p.y, p.theta), abs=1e-15)


def test_inverse_is_the_matrix_inverse_and_undoes_compose():
    for p in _random_poses(10, 4):
        inv = p.inverse()
        assert _same_pose(inv, np.linalg.inv(_matrix(p)))
        for q in (p.compose(inv), inv.compose(p)):
            assert (q.x, q.y, q.theta) == pytest.approx((0.0, 0.0, 0.0), abs=1e-12)


def test_relative_then_compose_gives_the_other_pose_back():
    poses = _random_poses(20, 5)
    for a, b in zip(poses[::2], poses[1::2]):
        rel = a.relative(b)
        assert _same_pose(rel, np.linalg.inv(_matrix(a)) @ _matrix(b))
        back = a.compose(rel)
        assert (back.x, back.y, back.theta) == pytest.approx((b.x, b.y, b.theta), abs=1e-12)


def test_apply_maps_a_body_point_like_the_matrix():
    rng = np.random.default_rng(6)
    for p in _random_poses(10, 7):
        pt = rng.uniform(-1.0, 1.0, 2)
        want = _matrix(p) @ np.array([pt[0], pt[1], 1.0])
        assert p.apply(pt) == pytest.approx(tuple(want[:2]), abs=1e-12)
        # A point and the pose at that point map alike.
        q = p.compose(Pose2D(pt[0], pt[1], 0.0))
        assert p.apply(tuple(pt)) == pytest.approx((q.x, q.y), abs=1e-12)


def test_apply_of_the_inverse_brings_a_world_point_to_the_body_frame():
    p = Pose2D(1.0, 2.0, math.pi / 2)
    # The world point (1, 3) is one metre along the body's x axis (which points along world y).
    assert p.inverse().apply((1.0, 3.0)) == pytest.approx((1.0, 0.0), abs=1e-12)


# -- angles and vectors ------------------------------------------------------------------------
@pytest.mark.parametrize('angle, want', [
    (0.0, 0.0), (1.0, 1.0), (-1.0, -1.0), (math.pi, math.pi), (-math.pi, math.pi),
    (1.5 * math.pi, -0.5 * math.pi), (-1.5 * math.pi, 0.5 * math.pi),
    (2.0 * math.pi + 0.1, 0.1), (-4.0 * math.pi - 0.1, -0.1),
])
def test_wrap_angle_lands_in_the_half_open_range(angle, want):
    got = wrap_angle(angle)
    assert got == pytest.approx(want, abs=1e-12)
    assert -math.pi < got <= math.pi


def test_wrap_angle_maps_minus_pi_to_pi_exactly():
    assert wrap_angle(-math.pi) == math.pi


def test_wrap_angle_of_large_angles_keeps_the_remainder():
    for a in (1e3, -1e3, 12345.678, 1e6, -1e6):
        got = wrap_angle(a)
        want = a - 2.0 * math.pi * round(a / (2.0 * math.pi))
        assert -math.pi < got <= math.pi
        assert got == pytest.approx(want, abs=1e-9)
        assert math.cos(got) == pytest.approx(math.cos(a), abs=1e-9)
        assert math.sin(got) == pytest.approx(math.sin(a), abs=1e-9)


def test_wrap_angle_refuses_non_finite_and_non_numbers():
    with pytest.raises(ValueError, match='angle'):
        wrap_angle(math.nan)
    with pytest.raises(TypeError, match='angle'):
        wrap_angle('1.0')


def test_rotate_turns_counter_clockwise():
    assert rotate((1.0, 0.0), math.pi / 2) == pytest.approx((0.0, 1.0), abs=1e-15)
    assert rotate((1.0, 2.0), math.pi) == pytest.approx((-1.0, -2.0), abs=1e-15)
    v, a = (0.3, -0.7), 0.9
    got = rotate(v, a)
    assert math.hypot(*got) == pytest.approx(math.hypot(*v))
    assert math.atan2(got[1], got[0]) == pytest.approx(math.atan2(v[1], v[0]) + a)
    with pytest.raises(TypeError, match='vec'):
        rotate((1.0, 2.0, 3.0), 0.1)
    with pytest.raises(ValueError, match='angle'):
        rotate((1.0, 2.0), math.inf)


# -- slides ------------------------------------------------------------------------------------
def test_pose_after_slide_moves_along_the_heading_and_adds_the_rotation():
    start = Pose2D(1.0, -1.0, 0.4)
    rest = pose_after_slide(start, math.pi / 3, 2.0, -0.25)
    assert isinstance(rest, Pose2D)
    assert (rest.x, rest.y, rest.theta) == pytest.approx(
        (1.0 + 1.0, -1.0 + math.sqrt(3.0), 0.15), abs=1e-12)


def test_slide_path_takes_arrays_of_equal_shape_and_returns_arrays():
    start = Pose2D(0.5, 0.5, 1.0)
    d = np.linspace(0.0, 0.3, 7)
    r = np.linspace(0.0, -0.6, 7)
    x, y, th = slide_path(start, -math.pi / 2, d, r)
    for arr in (x, y, th):
        assert isinstance(arr, np.ndarray) and arr.shape == (7,)
    np.testing.assert_allclose(x, 0.5, atol=1e-15)
    np.testing.assert_allclose(y, 0.5 - d, atol=1e-15)
    np.testing.assert_allclose(th, 1.0 + r, atol=1e-15)
    # Its last sample is pose_after_slide's rest.
    rest = pose_after_slide(start, -math.pi / 2, d[-1], r[-1])
    assert (x[-1], y[-1], th[-1]) == pytest.approx((rest.x, rest.y, rest.theta), abs=1e-15)


def test_slide_path_refuses_arrays_of_different_shapes():
    with pytest.raises(ValueError, match='equal shapes'):
        slide_path(Pose2D(0.0, 0.0), 0.0, np.zeros(3), np.zeros(4))
    with pytest.raises(ValueError, match='distance'):
        slide_path(Pose2D(0.0, 0.0), 0.0, [0.0, math.nan], [0.0, 0.0])
    with pytest.raises(TypeError, match='start'):
        slide_path((0.0, 0.0, 0.0), 0.0, 1.0, 0.0)
