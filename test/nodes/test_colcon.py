"""colcon-build the package, find its executables as `ros2 run` does, and reach a goal over DDS."""

import os
import shutil
import subprocess
import sys
import time

from impulse_ros.nodes.client import GoalClient
import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), '..', '..'))


@pytest.fixture(scope='module')
def workspace(tmp_path_factory):
    colcon = shutil.which('colcon') or os.path.join(os.path.dirname(sys.executable), 'colcon')
    ws = tmp_path_factory.mktemp('ws')
    src = ws / 'src'
    src.mkdir()
    # A copy, as a user's workspace would have: colcon must not write into the repository.
    shutil.copytree(
        ROOT,
        src / 'impulse_ros',
        ignore=shutil.ignore_patterns(
            '.git', '.venv', 'build', 'install', 'log', '__pycache__', '*.egg-info', '.hypothesis'
        ),
    )
    proc = subprocess.run(
        [colcon, 'build', '--base-paths', 'src'],
        cwd=ws,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    return ws


def test_ros2_run_resolution_and_goal_over_dds(workspace, monkeypatch):
    prefix_dir = str(workspace / 'install' / 'impulse_ros')
    monkeypatch.setenv(
        'AMENT_PREFIX_PATH', prefix_dir + os.pathsep + os.environ.get('AMENT_PREFIX_PATH', '')
    )
    from ament_index_python.packages import get_package_prefix, get_package_share_directory

    prefix = get_package_prefix('impulse_ros')
    assert prefix == prefix_dir
    exes = {
        e: os.path.join(prefix, 'lib', 'impulse_ros', e) for e in ('sim_puck_node', 'planner_node')
    }
    assert all(os.access(p, os.X_OK) for p in exes.values())
    config = os.path.join(get_package_share_directory('impulse_ros'), 'config', 'impulse_ros.yaml')
    site = [
        os.path.join(prefix, 'lib', d, 'site-packages')
        for d in os.listdir(os.path.join(prefix, 'lib'))
        if d.startswith('python')
    ]
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(site + [os.environ.get('PYTHONPATH', '')]))
    procs = [
        subprocess.Popen(
            [
                exe,
                '--ros-args',
                '--params-file',
                config,
                '-p',
                'sim.time_scale:=10.0',
                '--log-level',
                'warn',
            ],
            env=env,
            stdin=subprocess.DEVNULL,
        )
        for exe in exes.values()
    ]
    rclpy.init()
    client = GoalClient('cross_process_client')
    ex = SingleThreadedExecutor()
    ex.add_node(client)
    try:
        end = time.monotonic() + 30
        while not client.connected and time.monotonic() < end:
            ex.spin_once(timeout_sec=0.1)
        assert client.connected, 'nodes from the colcon install did not come up'
        client.send(0.4, -0.2, 1.5)
        end = time.monotonic() + 30
        while client.outcome() is None and time.monotonic() < end:
            ex.spin_once(timeout_sec=0.05)
        out = client.outcome()
        assert out is not None and out['state'] == 'succeeded', out
        assert float(out['position_error']) < 0.005
    finally:
        ex.shutdown()
        client.destroy_node()
        rclpy.shutdown()
        for p in procs:
            p.terminate()
        for p in procs:
            p.wait(timeout=10)
