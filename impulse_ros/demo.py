"""
The main job: simulated puck and planner as separate processes, driven to a few goals.

``python -m impulse_ros.demo`` (or ``impulse-demo``) starts ``sim_puck_node``
and ``planner_node`` the way ``ros2 run`` would, sends goals (one needs two
strikes), prints progress per goal and the final errors, and exits 0 when
every goal was reached.  ``--object box`` or ``barbell`` strikes a
non-symmetric object instead of the configured puck.  ``--scene`` plays an
air-hockey table (``config/air_hockey.yaml``: cushions, the puck and three
neighbours): goals for the puck and for the neighbours whose straight path
another object blocks, each reached without touching any other object (the
sim's odometry says so), then two with noise.
"""

from __future__ import annotations

import argparse
import math
import os
import shutil
import signal
import subprocess
import sys
import time

from .config import default_config, load_yaml

DEFAULT_GOALS = [(0.6, 0.2, 1.0), (0.62, 0.2, 2.6), (0.0, 0.0, 0.0), (-0.4, 0.5, -2.0)]
# Then the same loop with noise switched on at run time (sim) and believed by the planner.
NOISE = {'friction_spread': 0.05, 'speed': 0.02, 'direction': 0.01}
NOISY_GOALS = [(0.3, -0.3, 1.5), (0.0, 0.0, 0.0)]
#: ``--object``: parameter overrides for both nodes (the shipped config's puck is a ring).
OBJECTS = {
    'puck': [],
    'box': ['object.support:=polygon', 'object.mass:=0.2'],    # the shipped 12 × 4 cm vertices
    'barbell': ['object.support:=barbell', 'object.mass:=0.2', 'object.length:=0.12',
                'object.mass_ratio:=0.3', 'object.radius:=0.02'],
}
#: ``--scene``: (object, goal, the object on its straight path), in order, from the layout of
#: config/air_hockey.yaml (puck at the origin, ring (0.3, 0), post (-0.25, 0.2), box (0.2, -0.3))
SCENE_GOALS = [('puck', (0.6, 0.0, 0.5), 'ring'), ('puck', (0.0, 0.0, 0.0), 'ring'),
               ('box', (-0.15, 0.15, 0.0), 'puck'), ('ring', (-0.4, 0.0, 1.0), 'puck'),
               ('puck', (-0.55, 0.42, 1.0), 'box'), ('post', (0.0, -0.35, 0.0), 'box')]
SCENE_NOISY_GOALS = [('puck', (0.6, 0.0, 0.5), None), ('ring', (0.0, 0.3, 0.0), None)]
UNTOUCHED = 1e-6   #: [m] an object that moved less (by the sim's odometry) was not touched


def node_command(exe, module):
    """Find the installed executable (this Python's scripts, then PATH), else ``python -m``."""
    search = os.pathsep.join([os.path.dirname(sys.executable), os.environ.get('PATH', '')])
    path = shutil.which(exe, path=search)
    return [path] if path else [sys.executable, '-m', module]


def start_nodes(config, overrides=(), env=None, log_level='warn', planner=None):
    """
    Start the sim and the planner on ``config`` (one YAML path, or layers); [Popen].

    ``planner``: a command to run in the planner's place (it gets no parameters).
    """
    files = [config] if isinstance(config, str) else list(config)
    extra = [a for o in overrides for a in ('-p', o)]
    ros_args = ['--ros-args', *(a for f in files for a in ('--params-file', f)),
                '--log-level', log_level, *extra]
    commands = [node_command('sim_puck_node', 'impulse_ros.nodes.sim_puck_node') + ros_args,
                planner or node_command('planner_node', 'impulse_ros.nodes.planner_node')
                + ros_args]
    return [subprocess.Popen(cmd, env=env, stdin=subprocess.DEVNULL) for cmd in commands]


def stop_nodes(procs):
    for p in procs:
        if p.poll() is None:
            p.send_signal(signal.SIGINT)
    for p in procs:
        try:
            p.wait(timeout=10)
        except subprocess.TimeoutExpired:
            p.kill()


def _fmt(status):
    subject = status.get('object', 'puck')
    s = f"[goal {status['goal_id']}{'' if subject == 'puck' else ' ' + subject}] " \
        f"{status['state']:<9} {status['reason']}"
    if status['state'] == 'striking' and 'v0' in status:
        s += (
            f"\n              v0={float(status['v0']):.3f} m/s, "
            f"ω0={float(status['omega0']):+.2f} rad/s, "
            f"striker {float(status['striker_speed']):.3f} m/s, "
            f"α={float(status['rotation_branch']):+.3f} rad, "
            f"rest → ({float(status['predicted_x']):+.3f}, {float(status['predicted_y']):+.3f}, "
            f"{float(status['predicted_theta']):+.3f}), bound "
            f"±{float(status['error_bound_position']) * 1000:.1f} mm; "
            f"one strike: {status['performability_single']}, several: "
            f"{status['performability_multi']}"
        )
    return s


def set_noise(node, executor, noise):
    """Switch on sim noise and the planner's matching error model via their parameter services."""
    from rclpy.parameter import Parameter
    from rclpy.parameter_client import AsyncParameterClient

    for target, prefix in (('sim_puck', 'sim.noise.'), ('impulse_planner', 'planner.error.')):
        client = AsyncParameterClient(node, target)
        if not client.wait_for_services(timeout_sec=10.0):
            raise RuntimeError(f'parameter services of {target} not available')
        future = client.set_parameters([Parameter(prefix + k, value=v) for k, v in noise.items()])
        executor.spin_until_future_complete(future, timeout_sec=10.0)
        results = future.result().results if future.done() else []
        if not results or not all(r.successful for r in results):
            raise RuntimeError(
                f'{target} refused the noise parameters: {[r.reason for r in results]}'
            )


def _wait_for_nodes(client, executor, procs, timeout=30.0):
    """Spin until the nodes are up (the planner subscribes, the sim publishes); False if not."""
    t0 = time.monotonic()
    while not client.connected:
        executor.spin_once(timeout_sec=0.1)
        if time.monotonic() - t0 > timeout or any(p.poll() is not None for p in procs):
            return False
    return True


def _run_goal(client, executor, goal, timeout, subject='puck'):
    """Send one goal and spin until it ends; its terminal status, or None on time-out."""
    client.send(*goal, subject)
    t0 = time.monotonic()
    while client.outcome() is None and time.monotonic() - t0 < timeout:
        executor.spin_once(timeout_sec=0.05)
    return client.outcome()


def _summary(results):
    """
    Print the final errors per goal; True when every goal succeeded (touching nothing).

    ``results``: [(subject, goal, noisy, terminal status, largest move of another object
    [m] or None when not watched)].
    """
    print('\nsummary', flush=True)
    ok = True
    for subject, goal, noisy, out, moved in results:
        where = f"{'' if subject == 'puck' else subject:>4} " \
                f'({goal[0]:+.3f}, {goal[1]:+.3f}, {goal[2]:+.3f})'
        if out is None:
            ok = False
            print(f'  {where}: timed out')
            continue
        ok &= out['state'] == 'succeeded' and (moved is None or moved < UNTOUCHED)
        line = (f"  {where}{' noisy' if noisy else '      '}: {out['state']} after "
                f"{out['strike']} strike(s); final error ")
        if 'position_error' in out:
            line += (f"{float(out['position_error']) * 1000:.3f} mm, "
                     f"{float(out['angle_error']):.5f} rad")
        else:
            line += f"unknown ({out['reason']})"
        if moved is not None:
            line += ('; nothing else touched' if moved < UNTOUCHED
                     else f'; ANOTHER OBJECT MOVED {moved * 1000:.3f} mm')
        print(line)
    print('all goals reached' if ok else 'some goals were NOT reached', flush=True)
    return ok


def _drive(client, executor, timeout):
    """Drive the demo's goals, error-free then noisy; [(subject, goal, noisy, status, None)]."""
    results = []
    for goal in DEFAULT_GOALS:
        print(f'goal ({goal[0]:+.3f} m, {goal[1]:+.3f} m, {goal[2]:+.3f} rad)', flush=True)
        results.append(('puck', goal, False, _run_goal(client, executor, goal, timeout), None))
    _announce_noise()
    set_noise(client, executor, NOISE)
    for goal in NOISY_GOALS:
        print(f'goal ({goal[0]:+.3f} m, {goal[1]:+.3f} m, {goal[2]:+.3f} rad) with noise',
              flush=True)
        results.append(('puck', goal, True, _run_goal(client, executor, goal, timeout), None))
    return results


def _announce_noise():
    print(f"\nswitching noise on: surface μ ±{NOISE['friction_spread']:.0%}, striker speed "
          f"±{NOISE['speed']:.0%}, direction ±{NOISE['direction']} rad "
          '(the planner is told the same)', flush=True)


class _Odometry:
    """The sim's true pose of every object on the table (its ``odom`` topics), by name."""

    def __init__(self, node, names):
        from nav_msgs.msg import Odometry

        self.poses = {}
        for name in names:
            topic = 'puck/odom' if name == 'puck' else f'neighbours/{name}/odom'
            node.create_subscription(Odometry, topic,
                                     lambda msg, name=name: self._take(name, msg), 10)

    def _take(self, name, msg):
        p = msg.pose.pose.position
        self.poses[name] = (p.x, p.y)


def _drive_scene(client, executor, timeout, names):
    """Drive the scene's goals, then the noisy ones; [(subject, goal, noisy, status, moved)]."""
    odometry = _Odometry(client, names)
    end = time.monotonic() + 10.0
    while len(odometry.poses) < len(names) and time.monotonic() < end:
        executor.spin_once(timeout_sec=0.05)
    results = []
    for noisy, goals in ((False, SCENE_GOALS), (True, SCENE_NOISY_GOALS)):
        if noisy:
            _announce_noise()
            set_noise(client, executor, NOISE)
        for subject, goal, blocker in goals:
            print(f'goal for {subject}: ({goal[0]:+.3f} m, {goal[1]:+.3f} m, {goal[2]:+.3f} '
                  f"rad){f', {blocker} on the straight path' if blocker else ''}"
                  f"{' with noise' if noisy else ''}", flush=True)
            before = dict(odometry.poses)
            out = _run_goal(client, executor, goal, timeout, subject)
            _spin(executor, 0.3)   # the last odometry of the rest
            moved = max((math.dist(before[n], odometry.poses[n]) for n in names
                         if n != subject and n in before and n in odometry.poses),
                        default=0.0)
            results.append((subject, goal, noisy, out, moved))
    return results


def _spin(executor, seconds):
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        executor.spin_once(timeout_sec=0.05)


def main(argv=None):
    ap = argparse.ArgumentParser(description='Closed-loop impulse_ros demo over DDS.')
    ap.add_argument('--params-file', default=None,
                    help='parameter YAML (default: the shipped config)')
    ap.add_argument('--time-scale', type=float, default=4.0,
                    help='sim.time_scale (simulated s per wall s)')
    ap.add_argument('--timeout', type=float, default=None,
                    help='seconds allowed per goal (default 30; 120 with --scene, whose box '
                         'takes seconds a plan while the table is being learnt)')
    ap.add_argument('--object', choices=sorted(OBJECTS), default='puck',
                    help="what to strike: the config's puck, a box or a barbell (non-symmetric)")
    ap.add_argument('--scene', action='store_true',
                    help='an air-hockey table with three neighbours (config/air_hockey.yaml '
                         'layered over the parameters)')
    args = ap.parse_args(argv)
    if args.scene and args.object != 'puck':
        ap.error('--scene plays its own objects: --object does not apply')
    if args.timeout is None:
        args.timeout = 120.0 if args.scene else 30.0
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')

    import rclpy
    from rclpy.executors import SingleThreadedExecutor

    from .nodes.client import GoalClient

    files = [args.params_file or default_config()]
    if args.scene:
        files.append(default_config('air_hockey.yaml'))
    names = ['puck', *load_yaml(files)['neighbours.names']]
    print(f"impulse_ros demo: config {' + '.join(files)}, "
          f"{'objects ' + ', '.join(names) if args.scene else 'object ' + args.object}, "
          f'sim.time_scale {args.time_scale}', flush=True)
    procs = start_nodes(files, [f'sim.time_scale:={args.time_scale}'] + OBJECTS[args.object])
    rclpy.init()
    client = GoalClient(on_status=lambda status: print('  ' + _fmt(status), flush=True),
                        neighbours=names[1:])
    executor = SingleThreadedExecutor()
    executor.add_node(client)
    try:
        if not _wait_for_nodes(client, executor, procs):
            print('nodes did not come up', file=sys.stderr)
            return 1
        if args.scene:
            results = _drive_scene(client, executor, args.timeout, names)
        else:
            results = _drive(client, executor, args.timeout)
        return 0 if _summary(results) else 1
    finally:
        executor.shutdown()
        client.destroy_node()
        rclpy.shutdown()
        stop_nodes(procs)


if __name__ == '__main__':
    sys.exit(main())
