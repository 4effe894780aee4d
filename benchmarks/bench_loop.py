"""
Benchmark: goal-to-strike-command latency across processes, and faster-than-real-time sliding.

Starts ``sim_puck_node`` and ``planner_node`` as separate processes on loopback
DDS and, from this process, publishes goals and times the arrival of the
planner's ``striker/cmd_vel``, with learning off (the configured, exact model)
and on (whose uncertain model makes every plan run the error analysis), and on with the real
table's tracker (whose rest poses are known to their σ, which widens the model); each beside
its floor, measured just before on the same sim and client with ``echo_planner.py`` (a node
that answers every goal with a command at once) in the planner's place.  Then
runs the same slides at ``sim.time_scale`` 1 and 500 (learning off, so that the
plans are the same) and compares wall time and rest pose.
``--object box`` or ``barbell`` plans for a non-symmetric object instead of the ring puck.
    python benchmarks/bench_loop.py [--goals N] [--object puck|box|barbell]
"""

from __future__ import annotations

import argparse
import math
import os
import statistics
import sys
import time

os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')

from geometry_msgs.msg import Pose2D as Pose2DMsg  # noqa: E402
from geometry_msgs.msg import TwistStamped  # noqa: E402
from impulse_ros.config import default_config  # noqa: E402
from impulse_ros.demo import OBJECTS, start_nodes, stop_nodes  # noqa: E402
from impulse_ros.nodes.client import GoalClient  # noqa: E402
from impulse_ros.nodes.markers import NS, PUCK  # noqa: E402
from nav_msgs.msg import Odometry  # noqa: E402
import rclpy  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from visualization_msgs.msg import MarkerArray  # noqa: E402


def _sec(stamp):
    return stamp.sec + 1e-9 * stamp.nanosec


def _spin_until(ex, pred, timeout):
    end = time.monotonic() + timeout
    while not pred() and time.monotonic() < end:
        ex.spin_once(timeout_sec=0.001)
    return pred()


#: the real table's tracker (the sim's pose noise, dropouts): a rest pose known only to its σ
TRACKER = ('sim.pose_noise.position:=0.0005', 'sim.pose_noise.angle:=0.005',
           'sim.pose_dropout:=0.05')


#: the floor's planner: answers each goal at once (:mod:`echo_planner`)
ECHO = [sys.executable, os.path.join(os.path.dirname(os.path.abspath(__file__)),
                                     'echo_planner.py')]


def run(time_scale, goals, rate=200.0, learn=False, extra=(), floor=False):
    """
    Time each goal's strike command; ([s] latencies, [s] slide wall times, rest poses).

    ``floor``: the echo planner in the planner's place (the sim refuses its commands, so
    only latencies are returned).
    """
    procs = start_nodes(
        default_config(),
        [f'sim.time_scale:={time_scale}', f'sim.publish_rate:={rate}', f'sim.rate:={rate}',
         f'planner.learn:={str(learn).lower()}', *extra],
        log_level='error' if floor else 'warn', planner=ECHO if floor else None,
    )
    client = GoalClient('bench_client')
    arrivals, stamps, odoms = [], [], []

    def on_cmd(m):
        arrivals.append(time.perf_counter())
        stamps.append(_sec(m.header.stamp))

    client.create_subscription(TwistStamped, 'striker/cmd_vel', on_cmd, 10)
    # Stamped by the sim when published: slide timing free of this process's queueing.
    client.create_subscription(
        Odometry,
        'puck/odom',
        lambda m: odoms.append(
            (_sec(m.header.stamp), m.pose.pose.position.x, m.pose.pose.position.y,
             2.0 * math.atan2(m.pose.pose.orientation.z, m.pose.pose.orientation.w))
        ),
        1000,
    )
    set_pose = client.create_publisher(Pose2DMsg, 'sim/set_pose', 10)
    # The planner draws the puck once it has seen a pose: a goal sent before that would
    # rightly fail ('no pose ever arrived'), as one did at start-up on a loaded machine.
    seen = []
    drawn = client.create_subscription(
        MarkerArray, 'markers',
        lambda m: seen.extend(k for k in m.markers if k.id == PUCK and k.ns == NS), 10)
    ex = SingleThreadedExecutor()
    ex.add_node(client)
    latencies, walls, rests = [], [], []
    try:
        assert _spin_until(
            ex, lambda: client.connected and set_pose.get_subscription_count() > 0
            and (floor or seen), 30
        )
        client.destroy_subscription(drawn)   # the planner then stops drawing for it
        for i, goal in enumerate(goals):
            set_pose.publish(Pose2DMsg(x=0.0, y=0.0, theta=0.0))
            _spin_until(ex, lambda: client.pose is not None and abs(client.pose.x) < 1e-12, 5)
            # Let the planner see the puck at rest (0.2 s window + settle); with the tracker's
            # noise, long enough for its rest pose to be precise (~40 samples): a planner plans
            # from nothing less, so that wait is no part of the plan's latency.
            time.sleep(1.0 if any(e.startswith('sim.pose_noise') for e in extra) else 0.5)
            _spin_until(ex, lambda: False, 0.05)
            n0 = len(arrivals)
            t0 = time.perf_counter()
            client.send(*goal)
            if not _spin_until(ex, lambda: len(arrivals) > n0, 10):
                _spin_until(ex, lambda: client.outcome() is not None, 10)
                raise RuntimeError(f'goal {goal} got no strike in 10 s; its outcome: '
                                   f'{client.outcome()}')
            latencies.append(arrivals[n0] - t0)
            if floor:
                continue
            _spin_until(ex, lambda: client.outcome() is not None, 60)
            # This process can lag the odometry on two cores by a few tenths of a
            # second: the rest is the truth's odometry once what was stamped after the
            # outcome has arrived (at 500x the slide is over long before).
            done = time.time()
            _spin_until(ex, lambda: odoms[-1][0] > done, 10)
            rest = odoms[-1][1:]
            # Slide wall time: from the command's stamp to the first odometry stamped at rest
            # (None when this process lost the odometry of that slide).
            at_rest = [t for t, x, y, _ in odoms
                       if t > stamps[n0] and math.hypot(x - rest[0], y - rest[1]) <= 1e-9]
            walls.append(min(at_rest) - stamps[n0] if at_rest else None)
            rests.append(rest)
    finally:
        ex.shutdown()
        client.destroy_node()
        stop_nodes(procs)
    return latencies, walls, rests


def _stats(latencies):
    """(median, p99, max) [ms] of latencies [s]."""
    lat = sorted(latencies)
    p99 = lat[min(len(lat) - 1, math.ceil(0.99 * len(lat)) - 1)]
    return 1e3 * statistics.median(lat), 1e3 * p99, 1e3 * lat[-1]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--goals', type=int, default=20)
    ap.add_argument('--object', choices=sorted(OBJECTS), default='puck',
                    help="the object struck, as the demo's (default: the shipped ring puck)")
    args = ap.parse_args(argv)
    shape = tuple(OBJECTS[args.object])
    # Issue 19: a symmetric object's goal → strike p99; a first plan's median for the others.
    target = 'p99 ≤ 5 ms' if args.object == 'puck' else 'median ≤ 20 ms'
    goals = [
        (0.3 + 0.02 * (i % 10), 0.1 * math.sin(i), 0.5 * math.cos(i)) for i in range(args.goals)
    ]
    rclpy.init()
    try:
        for label, learn, extra in (('learning off', False, ()), ('learning on', True, ()),
                                    ('learning on, real-table tracker', True, TRACKER)):
            floor = _stats(run(1.0, goals, extra=shape + extra, floor=True)[0])
            ours = _stats(run(1.0, goals, learn=learn, extra=shape + extra)[0])
            print(f'{args.object}: goal → strike command latency across processes, {label}: '
                  f'median {ours[0]:.2f} ms, p99 {ours[1]:.2f} ms, max {ours[2]:.2f} ms over '
                  f'{len(goals)} goals (target {target}); the floor (a node answering at '
                  f'once, the same sim and client): median {floor[0]:.2f} ms, p99 '
                  f'{floor[1]:.2f} ms, max {floor[2]:.2f} ms; the planner adds a median '
                  f'{ours[0] - floor[0]:.2f} ms')
        some = goals[:16]
        # At the latency runs' 200 Hz: the sim publishes each rest when it is due, not on a
        # tick, and a faster tick would only load the two cores the three processes share.
        _, wall_rt, rest_rt = run(1.0, some, extra=shape)
        _, wall_fast, rest_fast = run(500.0, some, extra=shape)
        timed = [(w1, w2) for w1, w2 in zip(wall_rt, wall_fast) if w1 and w2]
        wall_rt, wall_fast = [w for w, _ in timed], [w for _, w in timed]
        ratios = [w1 / w2 for w1, w2 in timed]
        dp = max(math.hypot(r1[0] - r2[0], r1[1] - r2[1]) for r1, r2 in zip(rest_rt, rest_fast))
        da = max(abs(r1[2] - r2[2]) for r1, r2 in zip(rest_rt, rest_fast))
        if not timed:
            print(f'slide wall time: the odometry of all {len(some)} slides was lost in one of '
                  f'the runs (on a loaded machine); rest poses differ by at most '
                  f'{dp:.1e} m, {da:.1e} rad')
            return 1
        print(
            f'slide wall time over {len(timed)} of {len(some)} slides (the odometry of the '
            f'others was lost): time_scale 1 median '
            f'{statistics.median(wall_rt) * 1e3:.1f} ms, time_scale 500 median '
            f'{statistics.median(wall_fast) * 1e3:.2f} ms; ratio median '
            f'{statistics.median(ratios):.0f}x (min {min(ratios):.0f}x), target ≥ 100x; '
            f'rest poses differ by at most {dp:.1e} m, {da:.1e} rad'
        )
        print(
            '(at 500x the slide itself takes ~1 ms; the rest is the command on its way to the sim '
            'and the three processes sharing two cores)'
        )
    finally:
        rclpy.shutdown()
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
