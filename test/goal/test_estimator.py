"""The table estimator on synthetic strike outcomes: it converges, and its sigma is honest."""
from dataclasses import replace
import math

from impulse_ros.goal import Observation, TableEstimator
from impulse_ros.goal.estimator import Rejection
from impulse_ros.mechanics import impact, plan_strike, Pose2D, SlidingObject, Striker
import numpy as np
import pytest

PUCK = SlidingObject(0.17, 0.038, support='ring', friction=0.25)
MAX_SPEED = 3.0


def outcome(mu, e, mu_s, start, strike, rng, sigma_p=1e-4, sigma_a=1e-3, sigma_t=5e-3):
    """Report what the tracker would see of ``strike`` on a table (μ, e, μ_s)."""
    hit = impact(PUCK, Striker(mu_s, e, MAX_SPEED), (start.x, start.y), strike.contact,
                 strike.velocity)
    rest = PUCK.with_friction(mu).slide_full(hit.speed, hit.omega)
    d = rest.distance + rng.normal(0, sigma_p)
    heading = hit.heading + rng.normal(0, sigma_p / max(rest.distance, 1e-3))
    return Observation(d, rest.rotation + rng.normal(0, sigma_a), heading,
                       rest.duration + rng.normal(0, sigma_t), sigma_p / math.sqrt(2.0),
                       sigma_a / math.sqrt(2.0), sigma_t)


def learn(truth, strikes, seed, with_duration=True):
    """Run ``strikes`` planned strikes on the true table; return the estimator."""
    rng = np.random.default_rng(seed)
    est = TableEstimator(0.25, 0.5, 0.3)
    start = Pose2D(0.0, 0.0, 0.0)
    for _ in range(strikes):
        heading, dist = rng.uniform(-math.pi, math.pi), rng.uniform(0.1, 0.6)
        goal = Pose2D(start.x + dist * math.cos(heading), start.y + dist * math.sin(heading),
                      start.theta + rng.uniform(-1.0, 1.0))
        plan = plan_strike(PUCK.with_friction(est.surface_friction()), est.striker(MAX_SPEED),
                           start, goal)
        obs = outcome(*truth, start, plan.strike, rng)
        if not with_duration:
            obs = Observation(obs.distance, obs.rotation, obs.heading, math.nan,
                              obs.position_sigma, obs.angle_sigma, math.nan)
        assert est.update(PUCK, start, plan.strike, obs, MAX_SPEED) is None
    return est


def test_converges_on_a_mismatched_table():
    est = learn((0.32, 0.35, 0.42), 12, seed=1).estimate()
    assert est.friction == pytest.approx(0.32, rel=0.01)
    assert est.restitution == pytest.approx(0.35, abs=0.01)
    assert est.updates == 12


def test_rest_poses_fix_the_gain_and_durations_sharpen_the_split():
    without = learn((0.36, 0.28, 0.3), 10, seed=2, with_duration=False)
    mu, e, _ = without.values()
    assert (1 + e) ** 2 / mu == pytest.approx(1.28 ** 2 / 0.36, rel=0.005)
    # Off-centre (spinning) strikes' headings depend on e alone, so rest poses separate μ
    # and e too; the slide durations (∝ (1 + e)/μ) only sharpen that.
    with_t = learn((0.36, 0.28, 0.3), 10, seed=2).estimate()
    assert with_t.friction_sigma < without.estimate().friction_sigma
    assert with_t.friction == pytest.approx(0.36, rel=0.01)


def test_sigma_is_consistent_over_seeded_runs():
    """The truth lies inside 2σ in at least 90 % of runs, for μ and for e."""
    rng = np.random.default_rng(11)
    inside = {'friction': 0, 'restitution': 0}
    runs = 40
    for seed in range(runs):
        truth = (0.25 * math.exp(rng.normal(0, 0.2)),
                 min(0.95, 0.5 * math.exp(rng.normal(0, 0.2))), 0.3)
        est = learn(truth, 4, seed).estimate()
        inside['friction'] += abs(est.friction - truth[0]) <= 2 * est.friction_sigma
        inside['restitution'] += abs(est.restitution - truth[1]) <= 2 * est.restitution_sigma
    assert min(inside.values()) >= 0.9 * runs, inside


def test_error_model_shrinks_as_it_learns():
    from impulse_ros.mechanics import ErrorModel
    fresh = TableEstimator(0.25, 0.5, 0.3).error_model(ErrorModel(), 2.0)
    learnt = learn((0.32, 0.35, 0.42), 8, seed=3).error_model(ErrorModel(), 2.0)
    assert learnt.friction_spread < 0.1 * fresh.friction_spread
    base = ErrorModel(0.05, 0.02, 0.01)
    assert TableEstimator(0.25, 0.5, 0.3).error_model(base).speed_error == 0.02


@pytest.mark.slow
def test_learns_a_box_table_from_curved_slides():
    # A non-symmetric object: the same filter on the planar Routh impact and curved slide
    # (strike_outcome); the displacement's heading stands in for the straight one.
    from impulse_ros.mechanics.planar.object import PlanarObject
    from impulse_ros.mechanics.shapes import plan_goal_for, strike_outcome
    from impulse_ros.mechanics import ErrorModel
    box = PlanarObject.polygon([(-0.06, -0.02), (0.06, -0.02), (0.06, 0.02), (-0.06, 0.02)], 0.2)
    truth = (0.32, 0.35, 0.42)
    rng = np.random.default_rng(4)
    est = TableEstimator(0.25, 0.5, 0.3)
    start = Pose2D(0.0, 0.0, 0.0)
    for _ in range(8):
        heading, dist = rng.uniform(-math.pi, math.pi), rng.uniform(0.15, 0.5)
        goal = Pose2D(start.x + dist * math.cos(heading), start.y + dist * math.sin(heading),
                      start.theta + rng.uniform(-1.0, 1.0))
        plan = plan_goal_for(box.with_friction(est.surface_friction()), est.striker(MAX_SPEED),
                             start, goal, ErrorModel(), position_tolerance=5e-3,
                             angle_tolerance=0.05, max_strikes=3).strikes[0]
        d, rot, head, dur = strike_outcome(box.with_friction(truth[0]),
                                           Striker(truth[2], truth[1], MAX_SPEED), start,
                                           plan.strike, 0.0)
        obs = Observation(d + rng.normal(0, 1e-4), rot + rng.normal(0, 1e-3),
                          head + rng.normal(0, 1e-4 / d), dur + rng.normal(0, 5e-3),
                          1e-4 / math.sqrt(2.0), 1e-3 / math.sqrt(2.0), 5e-3)
        assert est.update(box, start, plan.strike, obs, MAX_SPEED) is None
        rest_x, rest_y = start.x + d * math.cos(head), start.y + d * math.sin(head)
        start = Pose2D(rest_x, rest_y, start.theta + rot)
    got = est.estimate()
    assert got.friction == pytest.approx(0.32, rel=0.02)
    assert got.restitution == pytest.approx(0.35, abs=0.02)
    assert abs(got.friction - 0.32) < 3 * got.friction_sigma + 1e-3


def test_a_rotation_known_modulo_two_pi_is_compared_on_the_nearest_branch():
    # A sparse track (a fast time scale) cannot count whole turns; the observation says so,
    # and a rotation off by exactly 2π then agrees with the model instead of wrecking it.
    from impulse_ros.goal import RestEstimate
    from impulse_ros.goal.estimator import observe_slide
    rng = np.random.default_rng(0)
    start = Pose2D(0.0, 0.0, 0.0)
    plan = plan_strike(PUCK, Striker(0.3, 0.5, MAX_SPEED), start, Pose2D(0.3, 0.1, 2.5))
    obs = outcome(0.25, 0.5, 0.3, start, plan.strike, rng, 1e-6, 1e-6, 1e-6)
    wrong = Observation(obs.distance, obs.rotation - 2 * math.pi, obs.heading, obs.duration,
                        obs.position_sigma, obs.angle_sigma, obs.duration_sigma, False)
    est = TableEstimator(0.25, 0.5, 0.3)
    assert est.update(PUCK, start, plan.strike, wrong, MAX_SPEED) is None
    moved = abs(est.estimate().friction - 0.25)
    assert moved < 1e-4
    # Trusted as a whole-turn count, the same rotation is 2π off what any table can do:
    # the gate refuses it instead of letting it wreck the estimate.
    trusted = TableEstimator(0.25, 0.5, 0.3)
    why = trusted.update(PUCK, start, plan.strike, replace(wrong, turns_resolved=True),
                         MAX_SPEED)
    assert why in (Rejection.INNOVATION, Rejection.INCONSISTENT)
    assert trusted.estimate().friction == 0.25 and trusted.updates == 0
    # observe_slide flags a track whose yaw jumps more than a quarter turn between samples.
    path = PUCK.trajectory(plan.v0, plan.omega0, n=200)
    rest = RestEstimate(Pose2D(0.3, 0.1, 2.5), 1e-6, 1e-6, 1e-6, 1e-6, 10, 0.5, 0.6)
    here = RestEstimate(start, 1e-6, 1e-6, 1e-6, 1e-6, 10, -0.2, 0.0)
    dense = [(0.01 * k, 0.0, 0.0, 2.5 * k / 50) for k in range(51)]
    sparse = [(0.0, 0.0, 0.0, 0.0), (0.2, 0.1, 0.0, 1.8), (0.4, 0.3, 0.1, 2.5)]
    assert observe_slide(dense, here, rest, path).turns_resolved
    assert not observe_slide(sparse, here, rest, path).turns_resolved


def test_duration_from_both_progress_measures_owns_their_disagreement():
    # Progress along the displacement and of the rotation each give the slide's duration; a
    # path whose shape the model has slightly wrong makes them disagree, and the standard
    # error must say so (before, a too-tight σ pulled μ and e 2.5σ off on curved slides).
    from impulse_ros.goal import RestEstimate
    from impulse_ros.goal.estimator import observe_slide
    path = PUCK.trajectory(1.2, 12.0, n=400)
    t_end = float(path.t[-1])
    times = np.linspace(0.0, t_end, 60)
    xs = np.interp(times, path.t, path.x)
    lead = np.interp(np.minimum(times * 1.05, t_end), path.t, path.theta)  # turns 5 % early
    rows = [(t, x, 0.0, th) for t, x, th in zip(times, xs, lead)]
    here = RestEstimate(Pose2D(0.0, 0.0, 0.0), 1e-6, 1e-6, 1e-6, 1e-6, 10, -0.2, 0.0)
    rest = RestEstimate(Pose2D(float(path.x[-1]), 0.0, float(path.theta[-1])), 1e-6, 1e-6,
                        1e-6, 1e-6, 10, t_end + 0.1, t_end + 0.3)
    obs = observe_slide(rows, here, rest, path)
    assert obs.turns_resolved
    assert t_end / 1.05 * 0.999 <= obs.duration <= t_end * 1.001
    assert obs.duration_sigma >= 0.45 * (t_end - t_end / 1.05)
    # Agreeing measures keep the fit's own, small error.
    rows = [(t, x, 0.0, th) for t, x, th in zip(times, xs, np.interp(times, path.t, path.theta))]
    agreed = observe_slide(rows, here, rest, path)
    assert agreed.duration == pytest.approx(t_end, rel=1e-3)
    assert agreed.duration_sigma < 0.1 * obs.duration_sigma


def _strikes(est, truths, seed, spin=1.5):
    """Strike planned goals, the k-th on table ``truths[k]``; return z-scores per strike."""
    from impulse_ros.mechanics import InfeasibleStrike
    rng = np.random.default_rng(seed)
    start, rows = Pose2D(0.0, 0.0, 0.0), []
    for truth in truths:
        while True:
            heading, dist = rng.uniform(-math.pi, math.pi), rng.uniform(0.1, 0.6)
            goal = Pose2D(start.x + dist * math.cos(heading),
                          start.y + dist * math.sin(heading), rng.uniform(-spin, spin))
            try:
                plan = plan_strike(PUCK.with_friction(est.surface_friction()),
                                   est.striker(MAX_SPEED), start, goal)
                break
            except (InfeasibleStrike, ValueError):   # outside the cone: another goal
                continue
        why = est.update(PUCK, start, plan.strike, outcome(*truth, start, plan.strike, rng),
                         MAX_SPEED)
        e = est.estimate()
        rows.append(((e.friction - truth[0]) / e.friction_sigma,
                     (e.restitution - truth[1]) / e.restitution_sigma,
                     (e.striker_friction - truth[2]) / e.striker_friction_sigma, why))
    return rows


def test_a_changed_table_shows_in_sigma_before_the_estimate():
    # μ 0.30 → 0.45 after ten strikes (the run-time change): the first strike on the
    # new table is gated out and widens σ instead (as far as an outlier would need), the
    # second confirms the change; from the third on the truth stays within 3σ, and e (which
    # could absorb μ's change through the gain) stays within 3σ throughout.
    before, after = (0.30, 0.5, 0.42), (0.45, 0.5, 0.42)
    for seed in range(6):
        est = TableEstimator(0.25, 0.5, 0.3)
        rows = _strikes(est, [before] * 10 + [after] * 10, seed)
        z_mu, z_e = [r[0] for r in rows], [r[1] for r in rows]
        assert rows[10][3] is Rejection.INNOVATION, rows[10]
        assert abs(z_mu[10]) < 10.0, (seed, z_mu)   # a σ that stayed put: z ≈ 57 (the issue)
        assert max(abs(z) for z in z_mu[12:]) <= 3.0, (seed, z_mu)
        assert max(abs(z) for z in z_e) <= 3.0, (seed, z_e)
        assert est.estimate().friction == pytest.approx(0.45, rel=0.02)
        assert est.rejected['innovation'] >= 1


def test_sticking_strikes_bound_mu_s_from_below_and_never_collapse_it():
    # Strikes that stick say μ_s ≥ r*, not μ_s = r*: with the truth at 0.42 and spinning
    # goals near the cone's edge, μ_s rises as the floors say and its σ stays honest.
    for seed in range(4):
        est = TableEstimator(0.25, 0.5, 0.3)
        rows = _strikes(est, [(0.32, 0.35, 0.42)] * 14, seed, spin=6.0)
        assert max(abs(r[2]) for r in rows) <= 3.0, (seed, [r[2] for r in rows])
        got = est.estimate()
        assert got.striker_friction_sigma >= 0.03 and 0.0 < est.stick_floor <= 0.42


def test_slipping_strikes_measure_mu_s():
    est = TableEstimator(0.25, 0.5, 0.3)
    rows = _strikes(est, [(0.32, 0.35, 0.25)] * 14, 2, spin=6.0)
    got = est.estimate()
    assert got.striker_friction == pytest.approx(0.25, abs=0.01)
    assert got.striker_friction_sigma < 0.01 and abs(rows[-1][2]) <= 3.0


def test_observations_no_table_explains_never_leave_the_declared_ranges():
    # A refused strike counted as moved (a zero-length slide) once sent μ to 10.6: a slide
    # 0–5 % of the predicted one would need μ beyond its range; each is refused, and the
    # estimate stays where it was.  A slide 20× too long is what μ/20 does: in range, it may
    # be learnt once it repeats (a table that changed), but no estimate leaves the ranges.
    from impulse_ros.goal.estimator import RANGES
    rng = np.random.default_rng(5)
    start = Pose2D(0.0, 0.0, 0.0)
    plan = plan_strike(PUCK, Striker(0.3, 0.5, MAX_SPEED), start, Pose2D(0.4, 0.1, 1.0))
    est = learn((0.36, 0.28, 0.3), 6, seed=6)
    before = est.estimate()
    good = outcome(0.36, 0.28, 0.3, start, plan.strike, rng)

    def scaled(scale):
        return replace(good, distance=good.distance * scale, rotation=good.rotation * scale,
                       duration=good.duration * max(scale, 0.01))
    for scale in (0.0, 0.01, 0.05):
        for _ in range(5):
            assert est.update(PUCK, start, plan.strike, scaled(scale), MAX_SPEED) is not None
    after = est.estimate()
    assert after.friction == before.friction and after.restitution == before.restitution
    assert after.updates == before.updates and sum(est.rejected.values()) == 15
    for _ in range(5):
        est.update(PUCK, start, plan.strike, scaled(20.0), MAX_SPEED)
        assert all(lo <= v <= hi for v, (lo, hi) in zip(est.values(), RANGES))
