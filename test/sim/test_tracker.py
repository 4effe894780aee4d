"""The simulated camera tracker (impulse_ros.sim.tracker): noise, dropouts, outliers, latency."""
import math

from impulse_ros.mechanics import Pose2D
from impulse_ros.sim.tracker import Tracker
import numpy as np
import pytest

TRUE = Pose2D(0.4, -0.2, 1.1)
N = 20000


def _samples(tracker, n=N, pose=TRUE):
    """Observe ``pose`` n times, one per millisecond, and return the delivered (x, y, θ) array."""
    for k in range(n):
        tracker.observe(1e-3 * k, pose)
    got = tracker.due(math.inf)
    return np.array([(p.x, p.y, p.theta) for p in got]).reshape(-1, 3)


def test_a_default_tracker_is_perfect_and_immediate():
    tr = Tracker()
    tr.observe(2.0, TRUE)
    assert tr.due(2.0) == [TRUE]
    assert tr.due(10.0) == []


def test_position_noise_has_the_requested_sigma_on_each_axis_and_no_bias():
    sigma = 0.004
    err = _samples(Tracker(position=sigma, seed=3)) - (TRUE.x, TRUE.y, TRUE.theta)
    assert len(err) == N
    for axis in (0, 1):
        # Standard errors: σ/√N for the mean, σ/√(2N) for the standard deviation.
        assert abs(np.mean(err[:, axis])) < 4.0 * sigma / math.sqrt(N)
        assert abs(np.std(err[:, axis]) - sigma) < 4.0 * sigma / math.sqrt(2.0 * N)
    assert abs(np.corrcoef(err[:, 0], err[:, 1])[0, 1]) < 4.0 / math.sqrt(N)
    np.testing.assert_array_equal(err[:, 2], 0.0)      # no angle noise asked for


def test_angle_noise_has_the_requested_sigma_and_leaves_the_position_alone():
    sigma = 0.02
    err = _samples(Tracker(angle=sigma, seed=4)) - (TRUE.x, TRUE.y, TRUE.theta)
    assert abs(np.mean(err[:, 2])) < 4.0 * sigma / math.sqrt(N)
    assert abs(np.std(err[:, 2]) - sigma) < 4.0 * sigma / math.sqrt(2.0 * N)
    np.testing.assert_array_equal(err[:, :2], 0.0)


def test_noise_is_gaussian_not_just_of_the_right_variance():
    sigma = 0.01
    err = _samples(Tracker(position=sigma, seed=5))[:, 0] - TRUE.x
    # P(|e| < σ) = erf(1/√2) = 0.6827, P(|e| < 2σ) = 0.9545 for a normal law.
    for k, p in ((1.0, math.erf(1.0 / math.sqrt(2.0))), (2.0, math.erf(math.sqrt(2.0)))):
        frac = np.mean(np.abs(err) < k * sigma)
        assert abs(frac - p) < 4.0 * math.sqrt(p * (1.0 - p) / N)


def test_dropout_drops_the_requested_fraction_of_samples():
    p = 0.3
    got = _samples(Tracker(dropout=p, seed=6))
    kept = len(got) / N
    assert abs(kept - (1.0 - p)) < 4.0 * math.sqrt(p * (1.0 - p) / N)
    # What is kept is exact (no noise asked for).
    np.testing.assert_array_equal(got, np.tile((TRUE.x, TRUE.y, TRUE.theta), (len(got), 1)))


def test_every_outlier_is_the_outlier_distance_off_in_a_uniform_direction():
    tr = Tracker(outliers=1.0, outlier_distance=0.05, seed=7)
    got = _samples(tr, n=4000)
    dx, dy = got[:, 0] - TRUE.x, got[:, 1] - TRUE.y
    np.testing.assert_allclose(np.hypot(dx, dy), 0.05, rtol=1e-9)
    np.testing.assert_array_equal(got[:, 2], TRUE.theta)     # the yaw is not moved
    direction = np.arctan2(dy, dx)
    # A uniform direction: mean resultant length ~ 1/√n, and each quadrant about a quarter.
    assert math.hypot(np.mean(np.cos(direction)), np.mean(np.sin(direction))) < 4.0 / 63.0
    quadrant = np.floor((direction + math.pi) / (0.5 * math.pi)).astype(int) % 4
    counts = np.bincount(quadrant, minlength=4) / len(direction)
    assert np.all(np.abs(counts - 0.25) < 4.0 * math.sqrt(0.25 * 0.75 / len(direction)))


def test_outliers_replace_the_requested_fraction_of_samples():
    p, dist = 0.2, 0.05
    got = _samples(Tracker(outliers=p, outlier_distance=dist, seed=8))
    off = np.hypot(got[:, 0] - TRUE.x, got[:, 1] - TRUE.y)
    is_outlier = np.isclose(off, dist, rtol=1e-9)
    assert np.all(is_outlier | (off == 0.0))
    assert abs(np.mean(is_outlier) - p) < 4.0 * math.sqrt(p * (1.0 - p) / N)


def test_outliers_come_on_top_of_the_noise():
    sigma, dist = 0.001, 0.05
    got = _samples(Tracker(position=sigma, outliers=0.5, outlier_distance=dist, seed=9),
                   n=4000)
    off = np.hypot(got[:, 0] - TRUE.x, got[:, 1] - TRUE.y)
    # Noise alone stays within ~5σ; an outlier lands within a few σ of its 5 cm circle.
    near, far = off < 6.0 * sigma, np.abs(off - dist) < 6.0 * sigma
    assert np.all(near ^ far)
    assert 0.45 < np.mean(far) < 0.55


def test_latency_delays_delivery_and_keeps_the_order():
    tr = Tracker(latency=0.1)
    poses = [Pose2D(0.01 * k, 0.0, 0.0) for k in range(5)]
    for k, p in enumerate(poses):
        tr.observe(0.02 * k, p)
    assert tr.due(0.099) == []
    assert tr.due(0.1) == poses[:1]                 # due exactly at t + latency
    assert tr.due(0.145) == poses[1:3]
    assert tr.due(1.0) == poses[3:]
    assert tr.due(2.0) == []


def test_clear_forgets_the_samples_in_flight():
    tr = Tracker(latency=0.5)
    tr.observe(0.0, TRUE)
    tr.observe(0.1, TRUE)
    tr.clear()
    assert tr.due(10.0) == []
    tr.observe(1.0, TRUE)
    assert tr.due(1.5) == [TRUE]


def _noisy(seed):
    tr = Tracker(position=0.003, angle=0.01, dropout=0.2, outliers=0.1, seed=seed)
    return _samples(tr, n=500)


def test_a_seed_gives_the_same_observations_every_time():
    a, b = _noisy(11), _noisy(11)
    assert a.shape == b.shape and len(a) > 300
    np.testing.assert_array_equal(a, b)


def test_different_seeds_give_different_observations():
    a, b = _noisy(11), _noisy(12)
    n = min(len(a), len(b))
    assert not np.array_equal(a[:n], b[:n])


def test_the_draws_continue_across_observations_rather_than_restarting():
    tr = Tracker(position=0.01, seed=13)
    tr.observe(0.0, TRUE)
    tr.observe(0.0, TRUE)
    first, second = tr.due(0.0)
    assert (first.x, first.y) != (second.x, second.y)


@pytest.mark.parametrize('seed', ['abc', -1, 1.5])
def test_a_bad_seed_is_refused(seed):
    with pytest.raises((TypeError, ValueError)):
        Tracker(seed=seed)


def test_observing_something_that_is_not_a_pose_is_refused():
    tr = Tracker(position=0.01)
    with pytest.raises((TypeError, AttributeError)):
        tr.observe(0.0, (0.0, 0.0, 0.0))
    assert tr.due(math.inf) == []


@pytest.mark.parametrize('kwargs', [
    {'position': -0.01}, {'angle': math.nan}, {'dropout': 1.5}, {'outliers': -0.2},
    {'latency': -1.0},
])
def test_a_meaningless_noise_setting_is_refused(kwargs):
    (name,) = kwargs
    with pytest.raises(ValueError, match=name):
        Tracker(**kwargs)
    tr = Tracker(position=0.001)
    with pytest.raises(ValueError, match=name):
        tr.configure(**{'position': 0.0, 'angle': 0.0, 'dropout': 0.0, 'latency': 0.0,
                        'outliers': 0.0, **kwargs})
    assert tr.position == 0.001   # a refused setting keeps the one before
