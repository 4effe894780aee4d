"""The atlas: every goal's answers are the planner's, on any number of workers, resumable."""
import json
import math
import os
import subprocess
import sys
import time

from impulse_ros import config
from impulse_ros.atlas.goals import chunks, default_region, evaluate_chunk, grid
from impulse_ros.atlas.run import read_table
from impulse_ros.mechanics import Pose2D
from impulse_ros.mechanics.shapes import plan_goal_for
import pytest

VALUES = dict(config.load_yaml(config.default_config()), **{
    'planner.error.friction_spread': 0.05, 'planner.error.speed': 0.02,
    'planner.error.direction': 0.01})
START = (0.0, 0.0, 0.0)
BIN = os.path.dirname(sys.executable)


def test_the_grid_covers_the_region_at_its_step_and_yaws():
    goals = grid((-0.5, -0.2, 0.5, 0.2), 0.1, 4)
    assert len(goals) == 10 * 4 * 4
    xs, ys = sorted({g.x for g in goals}), sorted({g.y for g in goals})
    assert xs[0] == pytest.approx(-0.45) and xs[-1] == pytest.approx(0.45)
    assert ys[0] == pytest.approx(-0.15) and ys[-1] == pytest.approx(0.15)
    assert sorted({round(g.theta, 12) for g in goals}) == pytest.approx(
        [-math.pi / 2, 0.0, math.pi / 2, math.pi])
    with pytest.raises(ValueError, match='step > 0'):
        grid((0, 0, 1, 1), 0.0, 4)


def test_the_default_region_is_the_table_or_a_square_round_the_start():
    scene = config.load_yaml([config.default_config(), config.default_config('air_hockey.yaml')])
    assert default_region(scene, Pose2D(0, 0, 0)) == (-0.98, -0.52, 0.98, 0.52)
    assert default_region(VALUES, Pose2D(1.0, 2.0, 0.0)) == pytest.approx((0.4, 1.4, 1.6, 2.6))


def test_each_row_is_the_planner_s_own_answer():
    goals = [Pose2D(0.3, 0.1, 0.5), Pose2D(0.02, 0.0, 1.6), Pose2D(-0.4, 0.5, -2.0)]
    out = evaluate_chunk(VALUES, START, [(k, tuple(g)) for k, g in enumerate(goals)])
    obj, striker = config.make_object(VALUES), config.make_striker(VALUES)
    model = config.make_error_model(VALUES, 'planner.error.')
    for k, goal in enumerate(goals):
        plan = plan_goal_for(obj, striker, Pose2D(*START), goal, model,
                             position_tolerance=VALUES['goal.position_tolerance'],
                             angle_tolerance=VALUES['goal.angle_tolerance'],
                             max_strikes=VALUES['planner.max_strikes'])
        v = plan.verdict
        assert (out['single'][k], out['multi'][k], out['strikes'][k]) == \
            (v.single, v.multi, len(plan.strikes))
        assert out['striker_speed_mps'][k] == pytest.approx(plan.strikes[0].strike.speed)
        assert out['mode'][k] == 'direct' and math.isnan(out['success'][k])
    assert out['single'][1] == 'no'   # 2 cm and 1.6 rad: outside the friction cone
    there = evaluate_chunk(VALUES, START, [(0, START)], mc=2)   # the goal is where it lies
    assert there['strikes'] == [0] and there['striker_speed_mps'] == [0.0]
    assert there['success'] == [1.0]


def test_answers_do_not_depend_on_the_chunking():
    goals = [(0.2 * k - 0.3, 0.1, 0.3 * k) for k in range(4)]
    items = list(enumerate(goals))
    whole = evaluate_chunk(VALUES, START, items, mc=3, seed=7)
    parts = [evaluate_chunk(VALUES, START, c, mc=3, seed=7) for c in chunks(goals, 3)]
    joined = {k: [v for p in parts for v in p[k]] for k in whole}
    assert same(joined, whole)
    assert all(0.0 <= s <= 1.0 for s in whole['success'])
    other = evaluate_chunk(VALUES, START, items, mc=3, seed=8)
    assert other['single'] == whole['single']


def test_a_planar_goal_does_not_depend_on_the_goals_before_it(monkeypatch):
    # A planar object remembers its inverse roots, and a goal 1 cm from one solved would start
    # Newton from it: each goal is answered on a fresh copy, so each row is, bit for bit, the
    # planner's answer on a new object.  The object is built once per process, not per chunk.
    box = dict(VALUES, **{'object.support': 'polygon', 'object.mass': 0.2})
    goals = [(0.3, 0.0, 0.2), (0.31, 0.0, 0.2), (0.3, 0.02, 0.25)]     # one strike each
    made = []
    make = config.make_object
    monkeypatch.setattr(config, 'make_object', lambda v: made.append(1) or make(v))
    whole = evaluate_chunk(box, START, list(enumerate(goals)))
    again = evaluate_chunk(box, START, list(enumerate(goals)))
    assert same(again, whole) and whole['strikes'] == [1, 1, 1]
    assert len(made) <= 1
    striker, model = config.make_striker(box), config.make_error_model(box, 'planner.error.')
    for k, goal in enumerate(goals):
        plan = plan_goal_for(make(box), striker, Pose2D(*START), Pose2D(*goal), model,
                             position_tolerance=box['goal.position_tolerance'],
                             angle_tolerance=box['goal.angle_tolerance'],
                             max_strikes=box['planner.max_strikes'])
        assert whole['striker_speed_mps'][k] == plan.strikes[0].strike.speed


def test_a_scene_goal_on_a_neighbour_is_answered_no_with_its_reason():
    scene = config.load_yaml([config.default_config(), config.default_config('air_hockey.yaml')])
    out = evaluate_chunk(scene, START, [(0, (0.3, 0.0, 0.0)), (1, (0.6, 0.0, 0.5))])
    assert out['mode'][0] == 'blocked' and out['multi'][0] == 'no' and out['reason'][0]
    assert out['mode'][1] in ('direct', 'routed', 'bank') and out['strikes'][1] >= 1


def same(a, b):
    """Whether two atlases hold the same rows (NaN equal to NaN)."""
    def key(table):
        return {k: ['nan' if isinstance(v, float) and math.isnan(v) else v for v in col]
                for k, col in table.items()}
    return key(a) == key(b)


def atlas(*args, timeout=300):
    return subprocess.run([sys.executable, '-m', 'impulse_ros.atlas', *args],
                          capture_output=True, text=True, timeout=timeout)


@pytest.mark.slow
def test_a_killed_run_resumes_and_other_settings_are_refused(tmp_path):
    out = tmp_path / 'a'
    args = ['--step', '0.3', '--angles', '2', '--chunk', '5', '--workers', '1', '--out', str(out)]
    first = atlas(*args, '--no-figures')
    assert first.returncode == 0, first.stderr
    table, meta = read_table(str(out / 'atlas.parquet'))
    assert meta['settings']['chunk'] == 5 and set(meta['units']) >= {'x_m', 'theta_rad'}
    chunk_files = sorted(os.listdir(out / 'chunks'))
    os.remove(out / 'chunks' / chunk_files[1])        # as if killed before it landed
    os.remove(out / 'atlas.parquet')
    again = atlas(*args)
    assert again.returncode == 0, again.stderr
    assert f'{len(chunk_files) - 1} resumed from disk' in again.stderr
    assert same(read_table(str(out / 'atlas.parquet'))[0], table)
    assert 'verdict_single.png (800×600 px)' in again.stdout and 'atlas: ' in again.stdout
    other = atlas('--step', '0.25', '--angles', '2', '--out', str(out))
    assert other.returncode == 2 and 'holds an atlas of other settings' in other.stderr


@pytest.mark.slow
def test_a_real_cluster_gives_the_answers_of_one_local_worker(tmp_path):
    address_file = tmp_path / 'scheduler.json'
    procs = [subprocess.Popen([os.path.join(BIN, 'dask'), 'scheduler', '--port', '0',
                               '--no-dashboard', '--scheduler-file', str(address_file)],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
    try:
        end = time.monotonic() + 60
        while not address_file.exists() and time.monotonic() < end:
            time.sleep(0.2)
        address = json.loads(address_file.read_text())['address']
        for _ in range(2):
            procs.append(subprocess.Popen(
                [os.path.join(BIN, 'dask'), 'worker', address, '--nworkers', '1', '--nthreads',
                 '1', '--no-dashboard'], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        args = ['--step', '0.4', '--angles', '2', '--chunk', '4', '--mc', '2', '--seed', '3',
                '--no-figures']
        remote = atlas(*args, '--scheduler', address, '--out', str(tmp_path / 'remote'))
        assert remote.returncode == 0, remote.stderr
        assert '2 workers' in remote.stdout
    finally:
        for p in procs:
            p.terminate()
        for p in procs:
            p.wait(timeout=30)
    local = atlas(*args, '--workers', '1', '--out', str(tmp_path / 'local'))
    assert local.returncode == 0, local.stderr
    assert same(read_table(str(tmp_path / 'remote' / 'atlas.parquet'))[0],
                read_table(str(tmp_path / 'local' / 'atlas.parquet'))[0])


@pytest.mark.slow
def test_bad_arguments_are_one_line_errors(tmp_path):
    p = atlas('--step', '-1', '--out', str(tmp_path / 'x'))
    assert p.returncode == 2 and 'step > 0' in p.stderr
    p = atlas('--goals', str(tmp_path / 'missing.txt'), '--out', str(tmp_path / 'x'))
    assert p.returncode == 2 and 'cannot read --goals' in p.stderr
    files = {'empty.txt': ('', 'holds no goal'),
             'short.txt': ('# x y theta\n0.1 0.2 0\n0.1 0\n', 'line 3: must be x y theta'),
             'far.txt': ('0.1 0.2 1e9\n', 'line 1: goal theta = 1e+09 rad is too large')}
    for name, (text, says) in files.items():
        (tmp_path / name).write_text(text)
        p = atlas('--goals', str(tmp_path / name), '--out', str(tmp_path / 'x'))
        assert p.returncode == 2 and says in p.stderr and 'Traceback' not in p.stderr, p.stderr
    p = atlas('--step', '1e-9', '--out', str(tmp_path / 'x'))
    assert p.returncode == 2 and 'more than 2000000' in p.stderr
    p = atlas('--scheduler', 'bogus', '--out', str(tmp_path / 'x'))
    assert p.returncode == 2 and '--scheduler bogus' in p.stderr and 'Traceback' not in p.stderr
