"""The calibration file: round trip, atomic write, and files that must not be believed."""
import json
import math
import os
import stat

from impulse_ros.goal import calibration, load_calibration, save_calibration, TableEstimator
from impulse_ros.mechanics.scene import Table, World
import pytest

SUBJECT = {'object.mass': 0.17, 'object.radius': 0.038, 'object.support': 'ring',
           'surface.friction': 0.25, 'striker.friction': 0.3, 'striker.restitution': 0.5}


def learnt():
    """Return an estimator that has learnt something (μ 0.32 ± 0.003, e 0.35 ± 0.01)."""
    est = TableEstimator(0.25, 0.5, 0.3)
    est.mean = est.mean + [math.log(0.32 / 0.25), math.log(1.35 / 1.5), 0.0]
    est.cov = est.cov * 1e-3
    est.updates = 12
    return est


def test_round_trip_is_atomic_and_exact(tmp_path):
    path = tmp_path / 'table.json'
    est = learnt()
    save_calibration(str(path), est, SUBJECT)
    data = json.loads(path.read_text())
    assert data['values']['surface.friction'] == pytest.approx(0.32)
    assert data['calibrates'] == SUBJECT
    again = TableEstimator(0.25, 0.5, 0.3)
    assert 'loaded' in load_calibration(str(path), again, SUBJECT)
    assert again.estimate() == est.estimate()
    assert not [p for p in tmp_path.iterdir() if p.name.startswith('.calibration-')]


def _state(mean=(math.log(0.3), math.log(1.4), math.log(0.3)), sigma=0.01, **extra):
    cov = [[sigma * sigma if i == j else 0.0 for j in range(3)] for i in range(3)]
    return dict({'mean': list(mean), 'covariance': cov, 'updates': 3}, **extra)


@pytest.mark.parametrize('text, says', [
    ('{not json', 'corrupt'),
    ('{"state": {"mean": [1, 2], "covariance": []}, "calibrates": null}', 'another setup'),
    ('[1, 2]', 'corrupt'),
    ('{"state": {"mean": [0, 0, 0], "covariance": [[1,0,0],[0,-1,0],[0,0,1]]}}', 'another'),
])
def test_corrupt_or_unattributed_files_are_reported(tmp_path, text, says):
    path = tmp_path / 'table.json'
    path.write_text(text)
    fresh = TableEstimator(0.25, 0.5, 0.3)
    line = load_calibration(str(path), fresh, SUBJECT)
    assert says in line and 'configured values' in line
    assert fresh.estimate().friction == pytest.approx(0.25) and fresh.updates == 0


@pytest.mark.parametrize('state, says', [
    (_state(mean=(1e300, 0.0, 0.0)), 'far outside'),            # finite, but exp overflows
    (dict(_state(), updates='1e999'), 'updates'),               # json reads 1e999 as inf
    (dict(_state(), updates=-1), 'updates'),
    (dict(_state(), updates=2.5), 'updates'),
    (_state(mean=(math.log(1e-6), 0.0, 0.0)), 'surface.friction'),
    (_state(mean=(math.log(50.0), 0.0, 0.0)), 'surface.friction'),
    (_state(mean=(0.0, math.log(2.5), 0.0)), 'striker.restitution'),
    (_state(sigma=1e-150), 'σ'),
    (_state(sigma=1e3), 'σ'),
    (dict(_state(), striker_friction_floor=7.0), 'floor'),
    (dict(_state(), mean=[0.0, 'x', 0.0]), 'corrupt'),
])
def test_values_out_of_range_are_refused_and_loading_never_raises(tmp_path, state, says):
    path = tmp_path / 'table.json'
    text = json.dumps({'state': state, 'calibrates': SUBJECT})
    path.write_text(text.replace('"1e999"', '1e999'))
    fresh = TableEstimator(0.25, 0.5, 0.3)
    line = load_calibration(str(path), fresh, SUBJECT)
    assert 'corrupt' in line and says in line, line
    assert fresh.estimate().friction == pytest.approx(0.25) and fresh.updates == 0


def test_non_numbers_json_allows_are_refused(tmp_path):
    path = tmp_path / 'table.json'
    path.write_text('{"state": {"mean": [NaN, 0, 0], "covariance": []}, "calibrates": {}}')
    assert 'corrupt' in load_calibration(str(path), TableEstimator(0.25, 0.5, 0.3), {})


@pytest.mark.parametrize('other', [
    dict(SUBJECT, **{'object.mass': 0.2}),          # another object
    dict(SUBJECT, **{'surface.friction': 0.9}),     # made against another table's nominal
    dict(SUBJECT, **{'striker.friction': 0.5}),
    {k: v for k, v in SUBJECT.items() if k != 'object.radius'},
])
def test_a_file_for_something_else_is_ignored_with_one_line(tmp_path, other):
    path = tmp_path / 'table.json'
    save_calibration(str(path), learnt(), other)
    fresh = TableEstimator(0.25, 0.5, 0.3)
    line = load_calibration(str(path), fresh, SUBJECT)
    assert 'another setup' in line and '\n' not in line
    assert fresh.estimate().friction == pytest.approx(0.25)


def test_a_missing_file_starts_from_the_configured_values(tmp_path):
    fresh = TableEstimator(0.25, 0.5, 0.3)
    assert 'no calibration file' in load_calibration(str(tmp_path / 'none.json'), fresh)


@pytest.mark.parametrize('kind', ['fifo', 'device', 'folder'])
def test_a_path_that_is_no_regular_file_is_never_read_nor_replaced(tmp_path, kind):
    """A pipe would block the read, /dev/zero never end it: neither is opened."""
    path = {'fifo': tmp_path / 'pipe', 'device': '/dev/zero', 'folder': tmp_path}[kind]
    if kind == 'fifo':
        os.mkfifo(path)
    fresh = TableEstimator(0.25, 0.5, 0.3)
    assert 'is not a regular file' in load_calibration(str(path), fresh, SUBJECT)
    assert fresh.estimate() == TableEstimator(0.25, 0.5, 0.3).estimate()
    with pytest.raises(OSError, match='not a regular file: not replaced'):
        save_calibration(str(path), learnt(), SUBJECT)
    if kind == 'fifo':
        assert stat.S_ISFIFO(os.stat(path).st_mode)
    assert not [p for p in tmp_path.iterdir() if p.name.startswith('.calibration-')]


def test_a_file_too_long_to_be_a_calibration_is_refused(tmp_path, monkeypatch):
    path = tmp_path / 'table.json'
    save_calibration(str(path), learnt(), SUBJECT)
    monkeypatch.setattr(calibration, 'MAX_BYTES', len(path.read_text()) - 1)
    fresh = TableEstimator(0.25, 0.5, 0.3)
    assert 'longer than' in load_calibration(str(path), fresh, SUBJECT)
    assert fresh.estimate() == TableEstimator(0.25, 0.5, 0.3).estimate()


def test_contacts_learnt_for_other_cushions_are_not_loaded_and_the_table_is(tmp_path):
    path = tmp_path / 'table.json'
    est = learnt()
    est.know_contacts(World(Table((-1.0, -0.5, 1.0, 0.5), 0.8, 0.2)))
    est.contacts.mean = est.contacts.mean + [-0.05, 0.0, 0.0, 0.0]
    est.contacts.updates = 3
    cushions = dict(SUBJECT, **{'table.restitution': 0.8, 'table.friction': 0.2,
                                'scene.restitution': 0.9, 'scene.friction': 0.1})
    save_calibration(str(path), est, cushions)
    same = TableEstimator(0.25, 0.5, 0.3)
    assert 'not loaded' not in load_calibration(str(path), same, cushions)
    assert same.contacts.updates == 3
    other = TableEstimator(0.25, 0.5, 0.3)
    line = load_calibration(str(path), other, dict(cushions, **{'table.restitution': 0.6}))
    assert 'contacts were learnt for others (table.restitution' in line and '\n' not in line
    assert other.contacts is None and other.estimate().friction == pytest.approx(0.32)
    older = TableEstimator(0.25, 0.5, 0.3)      # a file from before the contacts were learnt
    save_calibration(str(path), learnt(), SUBJECT)
    assert 'loaded' in load_calibration(str(path), older, cushions)
    assert older.estimate().friction == pytest.approx(0.32)
