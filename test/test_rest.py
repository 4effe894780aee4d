"""Rest detection on synthetic tracker streams with known stop times."""
import math

from impulse_ros.goal import RestDetector
from impulse_ros.mechanics import Pose2D, SlidingObject
import numpy as np
import pytest

PUCK = SlidingObject(0.17, 0.038, support='ring', friction=0.32)


def stream(rate, sigma_p, sigma_a, dropout, outliers, latency, seed, v0=1.2, omega0=10.0,
           strike_at=0.5, tail=1.5):
    """(t, pose, true pose) samples of a puck at rest, struck at ``strike_at``, at rest again."""
    path = PUCK.trajectory(v0, omega0, n=400)
    rng = np.random.default_rng(seed)
    stop = strike_at + path.t[-1]
    out = []
    for t in np.arange(0.0, stop + tail, 1.0 / rate):
        tau = t - strike_at
        x = float(np.interp(tau, path.t, path.x)) if tau > 0 else 0.0
        th = float(np.interp(tau, path.t, path.theta)) if tau > 0 else 0.0
        if rng.random() < dropout:
            continue
        px, py = x + rng.normal(0, sigma_p), rng.normal(0, sigma_p)
        if rng.random() < outliers:
            px += 0.05
        out.append((t + latency, Pose2D(px, py, th + rng.normal(0, sigma_a)), Pose2D(x, 0.0, th)))
    return out, stop + latency, Pose2D(float(path.x[-1]), 0.0, float(path.theta[-1]))


def run(samples, strike_at=0.5):
    """Feed the stream; return (time rest was declared after the strike, the estimate)."""
    det = RestDetector()
    det.reset(-math.inf)
    start = None
    declared = None
    for t, pose, truth in samples:
        if start is None and t >= strike_at:
            start = det.estimate()
            det.reset(t, reference=start.pose)
        det.add(t, pose)
        if start is not None and det.at_rest and declared is None:
            declared = t
            # Never at rest while the truth still moves (beyond the last micrometres).
            moving = [s for s in samples if s[0] > t and s[2].distance_to(truth) > 1e-3]
            assert not moving, 'declared at rest while the puck still moved'
    return declared, det.estimate(), start


@pytest.mark.parametrize('rate, sigma_p, sigma_a, dropout, outliers, latency', [
    (50.0, 5e-4, 5e-3, 0.0, 0.0, 0.0),
    (50.0, 5e-4, 5e-3, 0.1, 0.02, 0.05),
    (30.0, 1e-3, 1e-2, 0.1, 0.02, 0.0),
    (200.0, 1e-3, 1e-2, 0.1, 0.01, 0.02),
    (50.0, 0.0, 0.0, 0.0, 0.0, 0.0),
])
@pytest.mark.parametrize('seed', [1, 2, 3])
def test_rest_declared_soon_after_the_true_stop(rate, sigma_p, sigma_a, dropout, outliers,
                                                latency, seed):
    samples, stop, rest = stream(rate, sigma_p, sigma_a, dropout, outliers, latency, seed)
    declared, est, _ = run(samples)
    assert declared is not None and declared >= stop - 0.02
    # 0.3 s at 50 Hz and σ 0.5 mm (the target); slower streams get a few samples more.
    assert declared - stop <= max(0.3, 14.0 / rate)
    # The rest pose: the mean of the still samples, its error inside 4 standard errors.
    assert est.pose.distance_to(rest) <= 4.0 * math.sqrt(2.0) * est.position_sigma + 1e-6
    assert abs(est.pose.theta - rest.theta) <= 4.0 * est.angle_sigma + 1e-6
    if sigma_p > 0:   # the noise floor comes from the stream itself
        assert 0.5 * sigma_p < est.position_noise < 2.0 * sigma_p


def test_poses_queued_before_the_strike_never_count():
    """A planner stall: still poses processed after the strike show the old pose, not rest."""
    det = RestDetector()
    det.reset(-math.inf)
    rng = np.random.default_rng(0)
    for t in np.arange(0.0, 1.0, 0.02):
        det.add(t, Pose2D(rng.normal(0, 5e-4), rng.normal(0, 5e-4), 0.0))
    start = det.estimate()
    det.reset(1.0, reference=start.pose)
    for t in np.arange(1.0, 3.0, 0.02):   # two seconds of stale, still samples
        det.add(t, Pose2D(rng.normal(0, 5e-4), rng.normal(0, 5e-4), 0.0))
        assert not det.at_rest and not det.motion_seen
    det.add(3.0, Pose2D(0.05, 0.0, 0.0))   # one outlier is not motion
    det.add(3.02, Pose2D(0.0, 0.0, 0.0))
    assert not det.motion_seen


def test_samples_from_before_the_reset_are_ignored():
    det = RestDetector()
    det.reset(5.0)
    det.add(4.0, Pose2D(1.0, 1.0, 0.0))
    assert len(det.track) == 0


def test_a_bump_ends_rest():
    det = RestDetector()
    det.reset(-math.inf)
    for t in np.arange(0.0, 1.0, 0.02):
        det.add(t, Pose2D(0.0, 0.0, 0.0))
    assert det.at_rest
    det.add(1.0, Pose2D(0.01, 0.0, 0.0))
    assert det.at_rest                    # one sample off: an outlier
    det.add(1.02, Pose2D(0.02, 0.0, 0.0))
    assert not det.at_rest                # two: it moves
