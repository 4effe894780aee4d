"""Rest detection on synthetic tracker streams with known stop times."""
import math

from impulse_ros.goal import RestDetector
from impulse_ros.mechanics import Pose2D, SlidingObject
import numpy as np
import pytest
import rest_streams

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


# -- hostile streams: 20 % outliers 5 cm off, 30 % dropouts, 0.1 s latency (issue 15, item 5) --

def _errors(est, rest):
    """Per-axis errors of ``est`` over its σ: (x, y, θ)."""
    return ((est.pose.x - rest.x) / est.position_sigma, (est.pose.y - rest.y) / est.position_sigma,
            math.remainder(est.pose.theta - rest.theta, 2.0 * math.pi) / est.angle_sigma)


@pytest.fixture(scope='module')
def hostile():
    """60 seeded slides at 50 Hz, 1 mm / 0.01 rad noise, fed to fresh detectors."""
    out = []
    for seed in range(60):
        stream = rest_streams.slide_stream(seed, after=9.5)
        out.append((stream, rest_streams.feed(stream)))
    return out


def test_outliers_do_not_inflate_the_noise_or_enter_the_rest_pose(hostile):
    """The old 8σ gate on a scatter inflated by outliers let them in: 1.3 mm median error."""
    errors = []
    for stream, outcome in hostile:
        est = outcome.at[200]
        errors.append(est.pose.distance_to(stream.rest))
        assert 0.85e-3 < est.position_noise < 1.15e-3 and 0.0085 < est.angle_noise < 0.0115
        if outcome.start is not None:   # the pre-strike rest learns it too
            assert outcome.start.position_noise < 1.2e-3
    assert np.percentile(errors, 95) <= 0.2e-3 and np.median(errors) <= 0.1e-3


def test_the_reported_sigma_is_the_standard_error(hostile):
    """About 68 % of the per-axis errors within 1σ and 95 % within 2σ, at 40 and 200 samples."""
    for n in (40, 200):
        z = np.abs([_errors(o.at[n], s.rest) for s, o in hostile])
        assert 0.58 <= np.mean(z <= 1.0) <= 0.78
        assert 0.91 <= np.mean(z <= 2.0) <= 0.985


def test_a_clean_slide_has_no_restart(hostile):
    assert all(o.restarts == 0 and o.final_restarts == 0 for _, o in hostile)


@pytest.mark.parametrize('rate', [10.0, 50.0, 200.0])
@pytest.mark.slow
def test_rest_is_declared_in_bounded_time_and_never_while_sliding(rate):
    """The bound of the module docstring, on 40 hostile streams per rate."""
    bound = {10.0: 2.0, 50.0: 0.6, 200.0: 0.4}[rate]
    for seed in range(40):
        stream = rest_streams.slide_stream(100 + seed, rate=rate, after=2.5)
        outcome = rest_streams.feed(stream)
        assert outcome.declared is not None and outcome.declared >= stream.moving_until
        assert outcome.declared - stream.stop <= bound


@pytest.mark.parametrize('v0, mu', [(3.0, 0.1), (3.0, 0.5), (0.5, 0.1), (1.5, 0.3)])
def test_a_decelerating_slide_is_never_at_rest(v0, mu):
    for seed in range(10):
        stream = rest_streams.slide_stream(200 + seed, v0=v0, mu=mu, after=0.5)
        outcome = rest_streams.feed(stream)
        assert outcome.declared is None or outcome.declared >= stream.moving_until


@pytest.mark.parametrize('bump', [0.01, 0.02])
def test_a_bump_after_the_stop_is_a_restart(bump):
    """A hand moves the puck 0.6 s after the stop: the learning code must see it."""
    found = 0
    for seed in range(20):
        stream = rest_streams.slide_stream(300 + seed, bump=bump, bump_after=0.6, after=1.5)
        outcome = rest_streams.feed(stream)
        found += outcome.final_restarts >= 1
        if outcome.estimate is not None:   # and the rest is found again where it now lies
            assert outcome.estimate.pose.distance_to(stream.rest) < 1e-3
    assert found == 20


def test_a_small_bump_is_found_by_the_mean_shift():
    """2 mm at 1 mm noise, inside the 5σ gate: found once enough samples lie on both sides."""
    det = RestDetector()
    det.reset(-math.inf)
    rng = np.random.default_rng(4)
    for t in np.arange(0.0, 2.0, 0.02):
        shift = 0.002 if t >= 1.0 else 0.0
        det.add(t, Pose2D(shift + rng.normal(0, 1e-3), rng.normal(0, 1e-3), rng.normal(0, 0.01)))
    assert det.restarts == 1 and det.at_rest
    assert abs(det.estimate().pose.x - 0.002) < 1e-3 and det.estimate().since >= 1.0


def test_outliers_in_a_row_suspend_rest_without_losing_the_run():
    det = RestDetector()
    det.reset(-math.inf)
    rng = np.random.default_rng(5)
    for t in np.arange(0.0, 1.0, 0.02):
        det.add(t, Pose2D(rng.normal(0, 1e-3), rng.normal(0, 1e-3), 0.0))
    n = det.estimate().samples
    det.add(1.0, Pose2D(0.05, 0.0, 0.0))
    det.add(1.02, Pose2D(0.0, -0.05, 0.0))
    assert det.suspended and not det.at_rest and det.estimate() is None
    det.add(1.04, Pose2D(0.0, 0.0, 0.0))
    assert det.at_rest and det.estimate().samples == n + 1 and det.estimate().outliers == 2
    assert det.restarts == 0


def test_the_repeated_median_ignores_exactly_the_missing_pairs():
    from impulse_ros.goal.rest import nanmedian_rows
    rng = np.random.default_rng(3)
    for n in (1, 2, 3, 6, 11):
        a = rng.normal(size=(n, n, 3))
        a[rng.random((n, n)) < 0.3] = np.nan
        a[0, :, 1] = np.nan                            # a row with nothing left
        with np.errstate(all='ignore'), pytest.warns(RuntimeWarning):
            want = np.nanmedian(a, axis=1)
        np.testing.assert_array_equal(nanmedian_rows(a), want)
