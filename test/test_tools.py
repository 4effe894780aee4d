"""impulse-plan and impulse-plot on the shipped config; markers on the planner."""

import json
import math
import os
import subprocess
import sys

from impulse_ros import config
from impulse_ros.config import default_config
from impulse_ros.mechanics import impact, Pose2D, rest_pose
import pytest
import rclpy
from ros_harness import Loop
from visualization_msgs.msg import Marker, MarkerArray


def run(module, *args):
    return subprocess.run(
        [sys.executable, '-m', module, *args], capture_output=True, text=True, timeout=300
    )


@pytest.mark.slow
def test_plan_cli_text():
    p = run('impulse_ros.plan', '--goal', '0.5', '0.2', '1.0')
    assert p.returncode == 0, p.stderr
    for text in (
        'branch',
        'v0 =',
        'contact (',
        'striker velocity',
        'strikes needed: 1',
        'rest at',
        'error bounds',
        'performability',
    ):
        assert text in p.stdout


@pytest.mark.slow
@pytest.mark.parametrize('goal', [(0.5, 0.2, 1.0), (0.02, 0.0, 2.0), (-0.3, 0.4, -3.0)])
def test_plan_cli_json_resimulates_to_goal(goal):
    p = run(
        'impulse_ros.plan', '--json', '--start', '0.1', '0.0', '0.2', '--goal', *map(str, goal)
    )
    assert p.returncode == 0, p.stderr
    plan = json.loads(p.stdout)
    values = config.load_yaml(default_config())
    obj, striker = config.make_object(values), config.make_striker(values)
    pose = Pose2D(0.1, 0.0, 0.2)
    for s in plan['strikes']:
        assert s['striker_speed'] <= values['striker.max_speed'] + 1e-12
        hit = impact(
            obj,
            striker,
            (pose.x, pose.y),
            (s['contact']['x'], s['contact']['y']),
            (s['striker_velocity']['x'], s['striker_velocity']['y']),
        )
        pose = rest_pose(obj, pose, hit.heading, hit.speed, hit.omega)
    g = Pose2D(*goal)
    assert pose.distance_to(g) < 1e-9 and pose.angle_error(g) < 1e-9
    assert plan['strikes_needed'] == len(plan['strikes']) == (2 if goal[2] == 2.0 else 1)
    assert plan['performability']['single'] in ('no', 'maybe', 'yes')


@pytest.mark.parametrize(
    'args, text',
    [
        (('--goal', '1', 'nan', '0'), 'finite'),
        (('--goal', '1', '2'), 'expected 3'),
        (('--params-file', '/nonexistent.yaml', '--goal', '1', '1', '1'), 'cannot read'),
        (('--goal', '900', '0', '0'), 'not reachable'),
        (('--goal', '0.1', '0', '1e300'), '--goal: goal theta = 1e+300 rad is too large'),
        (('--goal', '0.1', '0', '0', '--start', '2000', '0', '0'), '--start: start x = 2000'),
    ],
)
@pytest.mark.slow
def test_plan_cli_bad_input_one_line(args, text):
    p = run('impulse_ros.plan', *args)
    assert p.returncode != 0
    assert text in p.stderr and len(p.stderr.strip().splitlines()) == 1
    assert p.stdout == ''


@pytest.mark.slow
def test_plan_cli_rejects_invalid_yaml(tmp_path):
    bad = tmp_path / 'bad.yaml'
    bad.write_text('/**:\n  ros__parameters:\n    surface:\n      friction: -1.0\n')
    p = run('impulse_ros.plan', '--params-file', str(bad), '--goal', '1', '0', '0')
    assert p.returncode == 2 and 'surface.friction' in p.stderr and '[0.001, 5]' in p.stderr


@pytest.mark.slow
def test_plot_cli_writes_decodable_pngs(tmp_path):
    from matplotlib import image

    p = run('impulse_ros.plot', '--out', str(tmp_path), '--bisection-tol', '0.03')
    assert p.returncode == 0, p.stderr
    names = [
        'fig2_rest_maps.png',
        'fig3_level_curves.png',
        'fig4_bisection.png',
        'fig6_impact_cone.png',
        'trajectory.png',
        'monte_carlo.png',
        'planar_slides.png',
    ]
    for name in names:
        path = tmp_path / name
        assert path.stat().st_size > 10000
        img = image.imread(str(path))
        assert img.shape[:2] == (600, 800)  # as stated: 800×600 px
        assert img[..., :3].std() > 0.01  # not a blank canvas
        assert f'{name} (800×600 px)' in p.stdout


@pytest.mark.slow
def test_plot_cli_draws_the_reachable_sets_only_when_asked(tmp_path):
    from matplotlib import image

    p = run('impulse_ros.plot', '--out', str(tmp_path), '--only', 'reachable_sets',
            '--reach-step', '0.6')
    assert p.returncode == 0, p.stderr
    img = image.imread(str(tmp_path / 'reachable_sets.png'))
    assert img.shape[:2] == (600, 800) and img[..., :3].std() > 0.01
    assert not (tmp_path / 'fig2_rest_maps.png').exists()
    bad = run('impulse_ros.plot', '--out', str(tmp_path), '--only', 'reachable_sets',
              '--reach-step', '0')
    assert bad.returncode == 2 and '--reach-step must be > 0' in bad.stderr


@pytest.mark.slow
def test_plot_cli_draws_the_error_analysis_of_a_barbell(tmp_path):
    """A non-symmetric object gets the Monte Carlo figure (sampled bounds), not the cone."""
    bar = tmp_path / 'bar.yaml'
    bar.write_text('/**:\n  ros__parameters:\n    object:\n      support: barbell\n'
                   '      mass: 0.2\n      length: 0.12\n      mass_ratio: 0.3\n')
    p = run('impulse_ros.plot', '--params-file', str(bar), '--out', str(tmp_path),
            '--only', 'trajectory', 'fig6', 'monte_carlo')
    assert p.returncode == 0, p.stderr
    assert 'monte_carlo.png (800×600 px)' in p.stdout and 'trajectory.png' in p.stdout
    assert 'fig6_impact_cone.png' not in p.stdout and 'fig4' not in p.stdout
    assert (tmp_path / 'monte_carlo.png').stat().st_size > 10000


@pytest.mark.slow
def test_plot_cli_bad_input():
    p = run('impulse_ros.plot', '--out', '/tmp', '--level-goal', '-1', '2')
    assert p.returncode == 2 and 'level-goal' in p.stderr


@pytest.mark.ros
def test_planner_publishes_markers():
    rclpy.init()
    loop = Loop(**{'sim.time_scale': 1.0})
    seen = []
    loop.client.create_subscription(MarkerArray, 'markers', seen.append, 10)
    try:
        loop.wait_connected()
        loop.client.send(0.4, 0.1, 0.5)
        assert loop.spin_until(
            lambda: any(
                len(m.markers) == 5 and all(k.action == Marker.ADD for k in m.markers)
                for m in seen
            ),
            10,
        )
        full = next(
            m
            for m in seen
            if len(m.markers) == 5 and all(k.action == Marker.ADD for k in m.markers)
        )
        kinds = {k.id: k for k in full.markers}
        assert (
            kinds[0].type == Marker.LINE_STRIP
            and kinds[1].type == Marker.LINE_STRIP
            and kinds[1].color.a < 1
        )
        assert (
            kinds[2].type == Marker.SPHERE
            and kinds[3].type == Marker.ARROW
            and kinds[4].type == Marker.LINE_STRIP
        )
        assert all(k.header.frame_id == 'odom' for k in full.markers)
        r = loop.planner.setup.obj.radius
        # The puck is drawn as its rim: equally spaced points, each R from their centre.
        rim = kinds[0].points[:-1]
        cx, cy = sum(p.x for p in rim) / len(rim), sum(p.y for p in rim) / len(rim)
        assert len(rim) > 16
        assert all(math.isclose(math.hypot(p.x - cx, p.y - cy), r, rel_tol=1e-9) for p in rim)
        end = kinds[4].points[-1]
        striking = [s for s in loop.client.history() if s['state'] == 'striking']
        ends = [(float(s['predicted_x']), float(s['predicted_y'])) for s in striking]
        # The predicted path ends where the strike is predicted to leave the puck.
        assert min(math.hypot(end.x - x, end.y - y) for x, y in ends) < 1e-6
        assert loop.spin_until(lambda: loop.client.outcome() is not None, 20)
    finally:
        loop.close()
        rclpy.shutdown()


def test_config_loader_matches_node_defaults():
    values = config.load_yaml(default_config())
    assert values['object.support'] == 'ring' and values['frame_id'] == 'odom'
    assert os.path.basename(default_config()) == 'impulse_ros.yaml'


@pytest.mark.slow
def test_plan_cli_plans_a_box(tmp_path):
    """impulse-plan takes the non-symmetric objects too; the plan replays to the goal."""
    box = tmp_path / 'box.yaml'
    box.write_text('/**:\n  ros__parameters:\n    object:\n      support: polygon\n'
                   '      mass: 0.2\n')
    p = run('impulse_ros.plan', '--params-file', str(box), '--goal', '0.3', '0.1', '0.5',
            '--json')
    assert p.returncode == 0, p.stderr
    plan = json.loads(p.stdout)
    assert plan['object'] == {'support': 'polygon'}
    assert plan['error_bounds'] is None or plan['error_bounds']['proved'] is False
    # The default model is exact: zero (sampled) bounds, and the plan's strikes suffice.
    assert plan['error_bounds']['position'] < 1e-9 and plan['performability']['multi'] == 'yes'
    rest = plan['predicted_rest']
    assert math.hypot(rest['x'] - 0.3, rest['y'] - 0.1) < 1e-6
