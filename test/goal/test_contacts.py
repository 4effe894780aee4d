"""
Learning the contacts: bank shots teach the cushions, caroms the objects.

The truth is the scene's simulation with other contact parameters than the prior; the rest
the estimator sees is the truth's, with tracker noise.  The shots are the planner's own
(:mod:`impulse_ros.mechanics.scene.shots`), planned on what the estimator believes.
"""
import math

from impulse_ros.goal import RestEstimate
from impulse_ros.goal.contacts import ContactEstimator, NAMES, ShotNoise, ShotRecord
from impulse_ros.goal.estimator import TableEstimator
from impulse_ros.goal.learning import Rejection
from impulse_ros.mechanics import ErrorModel, Pose2D, SlidingObject, Striker
from impulse_ros.mechanics.scene import shots
from impulse_ros.mechanics.scene import Table, World
import numpy as np
import pytest

PUCK = SlidingObject(0.03, 0.03165, support='ring', friction=0.2).warm_up()
BOUNDS = (-0.98, -0.52, 0.98, 0.52)
STRIKER = Striker()
PRIOR = World(Table(BOUNDS, 0.8, 0.2), {}, 0.02, None, 0.005, 0.9, 0.1)
NOISE = ShotNoise(2e-4, 2e-3, 2e-4, 2e-3, 0.01, 0.01, 0.0, 0.005, 0.003)


def observed(truth, record, rng):
    """Return the target's rest as the truth plays the shot, with tracker noise."""
    out = shots.play_strike(truth, record.bodies, record.struck, STRIKER, record.strike)
    p = out.poses[record.target]
    return Pose2D(p.x + rng.normal(0.0, 2e-4), p.y + rng.normal(0.0, 2e-4),
                  p.theta + rng.normal(0.0, 2e-3))


def bank_shots(est, rng, count):
    """Yield (record, start) of ``count`` clear one-cushion bank shots planned on ``est``."""
    made = 0
    while made < count:
        start = Pose2D(rng.uniform(-0.6, 0.6), rng.uniform(-0.3, 0.3), rng.uniform(-3, 3))
        goal = Pose2D(rng.uniform(-0.6, 0.6), rng.uniform(-0.3, 0.3), 0.0)
        world = est.world(PRIOR, 0.0)
        try:
            shot, _ = shots.plan_bank_shots(PUCK, STRIKER, start, goal, ErrorModel(), world,
                                            angle_tolerance=math.pi, name='puck',
                                            cushions=(1,))
        except shots.ShotRefused:
            continue
        made += 1
        yield ShotRecord(world, {'puck': (PUCK, start)}, 'puck', 'puck', STRIKER,
                         shot.plan.strike, shot.plan.contacts)


@pytest.mark.slow
def test_bank_shots_teach_the_cushion_and_nothing_of_the_objects():
    rng = np.random.default_rng(7)
    truth = PRIOR.with_contacts((0.65, 0.3), (0.9, 0.1))
    est = ContactEstimator((0.8, 0.2), (0.9, 0.1))
    for record in bank_shots(est, rng, 12):
        assert est.update(record, observed(truth, record, rng), NOISE) is None
    (e_c, mu_c, e_o, mu_o), sigmas = est.values(), est.sigmas()
    assert abs(e_c - 0.65) <= 3.0 * sigmas[0] + 1e-3 and sigmas[0] < 0.02
    # μ shows only in the shots whose contact slips on the cushion: σ says how far it is known.
    assert abs(mu_c - 0.3) <= 3.0 * sigmas[1] + 1e-3 and sigmas[1] <= 0.06
    # Only the process noise widens what the shots do not see.
    assert (e_o, mu_o) == pytest.approx((0.9, 0.1)) and sigmas[2] == pytest.approx(0.19, rel=0.05)
    assert est.updates == 12


@pytest.mark.slow
def test_caroms_teach_the_objects_and_nothing_of_the_cushions():
    rng = np.random.default_rng(3)
    truth = PRIOR.with_contacts((0.8, 0.2), (0.75, 0.15))
    est = ContactEstimator((0.8, 0.2), (0.9, 0.1))
    learnt = 0
    for _ in range(60):
        cue_start = Pose2D(rng.uniform(-0.6, -0.2), rng.uniform(-0.3, 0.3), 0.0)
        start = Pose2D(cue_start.x + rng.uniform(0.15, 0.3), cue_start.y + rng.uniform(-0.1, 0.1),
                       0.0)
        goal = Pose2D(start.x + rng.uniform(0.1, 0.4), start.y + rng.uniform(-0.15, 0.15), 0.0)
        world = est.world(PRIOR, 0.0)
        try:
            shot = shots.carom(PUCK, cue_start, PUCK, start, goal, STRIKER, world,
                               angle_tolerance=math.pi, cue_name='cue', name='puck')
        except shots.ShotRefused:
            continue
        record = ShotRecord(world, {'cue': (PUCK, cue_start), 'puck': (PUCK, start)}, 'cue',
                            'puck', STRIKER, shot.plan.strike, shot.plan.contacts)
        if est.update(record, observed(truth, record, rng), NOISE) is None:
            learnt += 1
        if learnt == 8:
            break
    assert learnt == 8
    (e_c, mu_c, e_o, mu_o), sigmas = est.values(), est.sigmas()
    assert abs(e_o - 0.75) <= 3.0 * sigmas[2] + 1e-3 and sigmas[2] < 0.03
    assert abs(mu_o - 0.15) <= 3.0 * sigmas[3] + 1e-3
    assert (e_c, mu_c) == pytest.approx((0.8, 0.2)) and sigmas[0] == pytest.approx(0.18, rel=0.05)


def test_a_misread_rest_moves_nothing():
    rng = np.random.default_rng(11)
    truth = PRIOR.with_contacts((0.65, 0.3), (0.9, 0.1))
    est = ContactEstimator((0.8, 0.2), (0.9, 0.1))
    records = list(bank_shots(est, rng, 4))
    for record in records[:3]:
        est.update(record, observed(truth, record, rng), NOISE)
    before = est.mean.copy()
    rest = observed(truth, records[3], rng)
    misread = Pose2D(rest.x + 0.25, rest.y - 0.2, rest.theta)
    why = est.update(records[3], misread, NOISE)
    assert why in (Rejection.INCONSISTENT, Rejection.INNOVATION)
    assert np.array_equal(est.mean, before)
    assert sum(n for _, n in est.estimate().rejected) == 1


def test_a_shot_that_plays_other_contacts_at_a_smaller_mu_is_still_learnt_from():
    # Off y_min into the corner: on a cushion more slippery still the puck meets x_max too,
    # within the 3σ of μ that the stick threshold is looked for in.
    start, goal = Pose2D(0.2077, -0.1047, 0.0), Pose2D(0.895, 0.4328, 0.0)
    believed = PRIOR.with_contacts((0.8, 0.05), (0.9, 0.1))
    est = ContactEstimator((0.8, 0.05), (0.9, 0.1))
    shot, _ = shots.plan_bank_shots(PUCK, STRIKER, start, goal, ErrorModel(), believed,
                                    angle_tolerance=math.pi, name='puck', cushions=(1,))
    record = ShotRecord(believed, {'puck': (PUCK, start)}, 'puck', 'puck', STRIKER,
                        shot.plan.strike, shot.plan.contacts)
    slippery = PRIOR.with_contacts((0.8, 0.025), (0.9, 0.1))
    played = shots.play_strike(slippery, record.bodies, 'puck', STRIKER, record.strike)
    assert shots.unplanned(played.events, record.contacts) > 0
    truth = PRIOR.with_contacts((0.7, 0.05), (0.9, 0.1))
    rest = observed(truth, record, np.random.default_rng(2))
    assert est.update(record, rest, NOISE) is None
    assert abs(est.values()[0] - 0.7) <= 3.0 * est.sigmas()[0]


def test_a_carom_s_cue_meeting_a_cushion_after_it_struck_teaches_nothing_of_the_cushions():
    record = ShotRecord(PRIOR, {'cue': (PUCK, Pose2D(-0.3, 0.0, 0.0)),
                                'puck': (PUCK, Pose2D(0.0, 0.0, 0.0))}, 'cue', 'puck',
                        STRIKER, None, (('cue', 'puck'), ('cue', 'y_max')))
    assert record.free() == (2, 3)
    bank = ShotRecord(PRIOR, {'puck': (PUCK, Pose2D(0.0, 0.0, 0.0))}, 'puck', 'puck',
                      STRIKER, None, (('puck', 'y_max'), ('puck', 'x_max')))
    assert bank.free() == (0, 1)


def test_a_strike_without_contacts_teaches_nothing():
    est = ContactEstimator()
    record = ShotRecord(PRIOR, {'puck': (PUCK, Pose2D(0.0, 0.0, 0.0))}, 'puck', 'puck',
                        STRIKER, None, ())
    assert est.update(record, Pose2D(0.1, 0.0, 0.0), NOISE) is Rejection.UNINFORMATIVE


def test_the_table_estimate_carries_the_contacts_and_their_sigmas():
    table = TableEstimator(0.25, 0.5, 0.3)
    assert table.estimate().contacts is None            # free space: no contacts to learn
    table.know_contacts(PRIOR)
    values = table.estimate().as_values()
    for name in NAMES:
        assert values[name + '_sigma'] > 0.0
    assert values['table.restitution'] == pytest.approx(0.8)
    assert values['contact_updates'] == 0
    world = table.planning_world(World(Table(BOUNDS, 0.8, 0.2)), 2.0)
    assert world.contact_errors[0][0] == pytest.approx(2.0 * 0.18)


def test_the_contacts_survive_a_calibration_file_and_a_bad_one_changes_nothing():
    rng = np.random.default_rng(5)
    truth = PRIOR.with_contacts((0.65, 0.3), (0.9, 0.1))
    table = TableEstimator(0.25, 0.5, 0.3)
    table.know_contacts(PRIOR)
    for record in bank_shots(table.contacts, rng, 2):
        table.contacts.update(record, observed(truth, record, rng), NOISE)
    data = table.to_dict()
    other = TableEstimator(0.25, 0.5, 0.3)
    other.load_dict(data)
    assert other.estimate().contacts == table.estimate().contacts
    bad = dict(data, contacts=dict(data['contacts'], mean=[0.1, 0.2]))
    fresh = TableEstimator(0.25, 0.5, 0.3)
    with pytest.raises(ValueError, match='contacts'):
        fresh.load_dict(bad)
    assert fresh.contacts is None and fresh.updates == 0


def test_a_new_prior_is_taken_until_shots_have_taught_the_contacts():
    est = ContactEstimator((0.8, 0.2), (0.9, 0.1))
    est.prior((0.7, 0.25), (0.9, 0.1))
    assert est.values()[:2] == pytest.approx((0.7, 0.25))
    est.updates = 1
    est.prior((0.5, 0.1), (0.9, 0.1))
    assert est.values()[:2] == pytest.approx((0.7, 0.25))


def test_a_shot_before_the_surface_and_striker_are_known_is_refused_as_confounded():
    rng = np.random.default_rng(11)
    truth = PRIOR.with_contacts((0.65, 0.3), (0.9, 0.1))
    table = TableEstimator(0.2, 0.5, 0.3)
    table.know_contacts(PRIOR)
    record = next(bank_shots(table.contacts, rng, 1))
    start = RestEstimate(record.bodies['puck'][1], 2e-4, 2e-3, 5e-4, 5e-3, 40, 0.0, 1.0)
    rest = RestEstimate(observed(truth, record, rng), 2e-4, 2e-3, 5e-4, 5e-3, 40, 2.0, 3.0)
    before = table.contacts.values(), table.contacts.sigmas()
    assert table.learn_shot(record, start, rest) is Rejection.CONFOUNDED
    assert (table.contacts.values(), table.contacts.sigmas()) == before
    assert table.contacts.rejected['confounded'] == 1
    table.cov = np.diag([1e-5, 1e-5, 0.09])     # surface and striker known (σ 0.3 %)
    assert table.learn_shot(record, start, rest) is None and table.contacts.updates == 1
