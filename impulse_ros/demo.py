"""
The main job: simulated puck and planner as separate processes, driven to a few goals.

``python -m impulse_ros.demo`` (or ``impulse-demo``) starts ``sim_puck_node``
and ``planner_node`` the way ``ros2 run`` would, sends goals (one needs two
strikes), prints progress per goal and the final errors, and exits 0 when
every goal was reached.  ``--object box`` or ``barbell`` strikes a
non-symmetric object instead of the configured puck.
"""

from __future__ import annotations

import argparse
import os
import shutil
import signal
import subprocess
import sys
import time

from .config import default_config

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


def node_command(exe, module):
    """Find the installed executable (this Python's scripts, then PATH), else ``python -m``."""
    search = os.pathsep.join([os.path.dirname(sys.executable), os.environ.get('PATH', '')])
    path = shutil.which(exe, path=search)
    return [path] if path else [sys.executable, '-m', module]


def start_nodes(config, overrides=(), env=None, log_level='warn'):
    extra = [a for o in overrides for a in ('-p', o)]
    procs = []
    for exe, module in (
        ('sim_puck_node', 'impulse_ros.nodes.sim_puck_node'),
        ('planner_node', 'impulse_ros.nodes.planner_node'),
    ):
        cmd = (
            node_command(exe, module)
            + ['--ros-args', '--params-file', config, '--log-level', log_level]
            + extra
        )
        procs.append(subprocess.Popen(cmd, env=env, stdin=subprocess.DEVNULL))
    return procs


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
    s = f"[goal {status['goal_id']}] {status['state']:<9} {status['reason']}"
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


def _run_goal(client, executor, goal, timeout):
    """Send one goal and spin until it ends; its terminal status, or None on time-out."""
    client.send(*goal)
    t0 = time.monotonic()
    while client.outcome() is None and time.monotonic() - t0 < timeout:
        executor.spin_once(timeout_sec=0.05)
    return client.outcome()


def _summary(results):
    """Print the final errors per goal; True when every goal succeeded."""
    print('\nsummary', flush=True)
    ok = True
    for goal, noisy, out in results:
        where = f'({goal[0]:+.3f}, {goal[1]:+.3f}, {goal[2]:+.3f})'
        if out is None:
            ok = False
            print(f'  {where}: timed out')
            continue
        ok &= out['state'] == 'succeeded'
        print(f"  {where}{' noisy' if noisy else '      '}: {out['state']} after "
              f"{out['strike']} strike(s); final error "
              f"{float(out['position_error']) * 1000:.3f} mm, {float(out['angle_error']):.5f} rad")
    print('all goals reached' if ok else 'some goals were NOT reached', flush=True)
    return ok


def _drive(client, executor, timeout):
    """Drive the demo's goals, error-free then noisy; [(goal, noisy, terminal status)]."""
    results = []
    for goal in DEFAULT_GOALS:
        print(f'goal ({goal[0]:+.3f} m, {goal[1]:+.3f} m, {goal[2]:+.3f} rad)', flush=True)
        results.append((goal, False, _run_goal(client, executor, goal, timeout)))
    print(f"\nswitching noise on: surface μ ±{NOISE['friction_spread']:.0%}, striker speed "
          f"±{NOISE['speed']:.0%}, direction ±{NOISE['direction']} rad "
          '(the planner is told the same)', flush=True)
    set_noise(client, executor, NOISE)
    for goal in NOISY_GOALS:
        print(f'goal ({goal[0]:+.3f} m, {goal[1]:+.3f} m, {goal[2]:+.3f} rad) with noise',
              flush=True)
        results.append((goal, True, _run_goal(client, executor, goal, timeout)))
    return results


def main(argv=None):
    ap = argparse.ArgumentParser(description='Closed-loop impulse_ros demo over DDS.')
    ap.add_argument('--params-file', default=None,
                    help='parameter YAML (default: the shipped config)')
    ap.add_argument('--time-scale', type=float, default=4.0,
                    help='sim.time_scale (simulated s per wall s)')
    ap.add_argument('--timeout', type=float, default=30.0, help='seconds allowed per goal')
    ap.add_argument('--object', choices=sorted(OBJECTS), default='puck',
                    help="what to strike: the config's puck, a box or a barbell (non-symmetric)")
    args = ap.parse_args(argv)
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')

    import rclpy
    from rclpy.executors import SingleThreadedExecutor

    from .nodes.client import GoalClient

    config = args.params_file or default_config()
    print(f'impulse_ros demo: config {config}, object {args.object}, sim.time_scale '
          f'{args.time_scale}', flush=True)
    procs = start_nodes(config, [f'sim.time_scale:={args.time_scale}'] + OBJECTS[args.object])
    rclpy.init()
    client = GoalClient(on_status=lambda status: print('  ' + _fmt(status), flush=True))
    executor = SingleThreadedExecutor()
    executor.add_node(client)
    try:
        if not _wait_for_nodes(client, executor, procs):
            print('nodes did not come up', file=sys.stderr)
            return 1
        return 0 if _summary(_drive(client, executor, args.timeout)) else 1
    finally:
        executor.shutdown()
        client.destroy_node()
        rclpy.shutdown()
        stop_nodes(procs)


if __name__ == '__main__':
    sys.exit(main())
