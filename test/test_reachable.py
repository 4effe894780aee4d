"""The reachable-set study (impulse_ros.atlas.reachable): what each mode of one strike reaches."""
import math

from impulse_ros import config
from impulse_ros.atlas import reachable
from impulse_ros.mechanics import Pose2D
from impulse_ros.mechanics.scene import Table
import pytest

#: The study plans bank shots and caroms over a grid of goals (about 40 s in all).
pytestmark = pytest.mark.slow
STEP = 0.45


@pytest.fixture(scope='module')
def rows():
    return reachable.study(step=STEP, workers=1)


def test_the_answer_does_not_depend_on_the_workers(rows):
    def key(table):            # NaN (a mode that cannot) equal to NaN
        return [{k: 'nan' if math.isnan(v) else v for k, v in r.items()} for r in table]
    assert key(reachable.study(step=STEP, workers=2)) == key(rows)


def test_a_striker_that_cannot_reach_the_object_reaches_goals_only_by_a_carom(rows):
    values = reachable.study_values()
    start = Pose2D(values['sim.initial_x'], values['sim.initial_y'], 0.0)
    table = config.make_world(values, {}).table
    x_reach = reachable.third_reach(table)[1][0]
    assert start.x > x_reach                      # the object lies out of the reach
    assert values['neighbours.ring.initial_x'] < x_reach      # the cue inside it
    for r in rows:
        assert not reachable.reached(r, 'third', 'direct')
        assert not reachable.reached(r, 'third', 'bank')
        assert reachable.reached(r, 'third', 'any') == reachable.reached(r, 'third', 'carom')
    shares, _ = reachable.summary(rows)
    assert shares['third']['carom'] > 0.0


def test_any_is_the_union_and_the_bounds_are_positive(rows):
    shares, ratios = reachable.summary(rows)
    for world in ('full', 'third'):
        assert shares[world]['any'] >= max(shares[world][m] for m in ('direct', 'bank', 'carom'))
    assert shares['full']['any'] >= shares['third']['any']
    for r in rows:
        for key, v in r.items():
            if key.endswith('_m') and key not in ('x_m', 'y_m'):
                assert math.isnan(v) or v >= 0.0
    assert all(q > 0.0 for qs in ratios.values() for q in qs)


def test_the_third_reach_is_the_robot_s_end_of_the_table():
    poly = reachable.third_reach(Table((-0.9, -0.5, 0.9, 0.5)))
    assert poly == ((-0.9, -0.5), (pytest.approx(-0.3), -0.5), (pytest.approx(-0.3), 0.5),
                    (-0.9, 0.5))


def test_the_command_prints_the_shares(capsys):
    assert reachable.main(['--step', '0.9', '--workers', '1']) == 0
    out = capsys.readouterr().out
    assert 'striker reaches the whole table: direct' in out and 'any' in out
