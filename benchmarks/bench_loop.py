"""Benchmark: goal-to-strike-command latency across processes, and faster-than-real-time sliding.

Starts ``sim_puck_node`` and ``planner_node`` as separate processes on loopback
DDS and, from this process, publishes goals and times the arrival of the
planner's ``striker/cmd_vel``.  Then runs the same slide at ``sim.time_scale``
1 and 200 and compares wall time and rest pose.
    python benchmarks/bench_loop.py [--goals N]
"""
from __future__ import annotations

import argparse
import math
import os
import statistics
import time

os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')

import rclpy  # noqa: E402
from geometry_msgs.msg import Pose2D as Pose2DMsg, TwistStamped  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402

from impulse_ros.demo import default_config, start_nodes, stop_nodes  # noqa: E402
from impulse_ros.nodes.client import GoalClient  # noqa: E402


def _spin_until(ex, pred, timeout):
    end = time.monotonic() + timeout
    while not pred() and time.monotonic() < end:
        ex.spin_once(timeout_sec=0.001)
    return pred()


def run(time_scale, goals, rate=200.0):
    procs = start_nodes(default_config(), [f'sim.time_scale:={time_scale}', f'sim.publish_rate:={rate}',
                                           f'sim.rate:={rate}'])
    client = GoalClient('bench_client')
    arrivals, poses = [], []
    client.create_subscription(TwistStamped, 'striker/cmd_vel', lambda m: arrivals.append(time.perf_counter()), 10)
    client.create_subscription(Pose2DMsg, 'puck/pose', lambda m: poses.append((time.perf_counter(), m.x, m.y)), 100)
    set_pose = client.create_publisher(Pose2DMsg, 'sim/set_pose', 10)
    ex = SingleThreadedExecutor()
    ex.add_node(client)
    latencies, walls, rests = [], [], []
    try:
        assert _spin_until(ex, lambda: client.connected and set_pose.get_subscription_count() > 0, 30)
        for i, goal in enumerate(goals):
            set_pose.publish(Pose2DMsg(x=0.0, y=0.0, theta=0.0))
            _spin_until(ex, lambda: client.pose is not None and abs(client.pose.x) < 1e-12, 5)
            time.sleep(0.1)     # let the planner see the puck at rest
            _spin_until(ex, lambda: False, 0.05)
            n0 = len(arrivals)
            t0 = time.perf_counter()
            client.send(*goal)
            _spin_until(ex, lambda: len(arrivals) > n0, 10)
            latencies.append(arrivals[n0] - t0)
            _spin_until(ex, lambda: client.outcome() is not None, 60)
            rest = (client.pose.x, client.pose.y, client.pose.theta)
            # Slide wall time: from the command to the first published pose equal to the rest pose.
            t_rest = min(t for t, x, y in poses if t > arrivals[n0] and (x, y) == rest[:2])
            walls.append(t_rest - arrivals[n0])
            rests.append(rest)
    finally:
        ex.shutdown()
        client.destroy_node()
        stop_nodes(procs)
    return latencies, walls, rests


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--goals', type=int, default=20)
    args = ap.parse_args(argv)
    goals = [(0.3 + 0.02 * (i % 10), 0.1 * math.sin(i), 0.5 * math.cos(i)) for i in range(args.goals)]
    rclpy.init()
    try:
        lat, _, _ = run(1.0, goals)
        print(f'goal → strike command latency across processes: median {statistics.median(lat) * 1e3:.2f} ms, '
              f'max {max(lat) * 1e3:.2f} ms over {len(lat)} goals (target median ≤ 5 ms)')
        one = goals[:3]
        _, wall_rt, rest_rt = run(1.0, one, rate=1000.0)
        _, wall_fast, rest_fast = run(500.0, one, rate=1000.0)
        for (w1, r1), (w2, r2) in zip(zip(wall_rt, rest_rt), zip(wall_fast, rest_fast)):
            dp = math.hypot(r1[0] - r2[0], r1[1] - r2[1])
            print(f'slide wall time: time_scale 1: {w1 * 1e3:.1f} ms, time_scale 500: {w2 * 1e3:.2f} ms '
                  f'(ratio {w1 / w2:.0f}x, target ≥ 100x); rest poses differ by {dp:.1e} m, '
                  f'{abs(r1[2] - r2[2]):.1e} rad')
    finally:
        rclpy.shutdown()
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
