"""
Benchmark: what a flood of refused commands costs the sim, and what logging each would add.

A ``sim_puck`` and a flooding node share this process and one SingleThreadedExecutor on real
DDS; the flood publishes ``striker/strike_pose`` in the wrong frame (each refused and counted
on "sim_puck: commands") in bursts the subscription's depth holds, and the figure is the
executor time per refusal (the publishing and the DDS delivery included) until the sim's
command gate has counted them all.  The sim logs a burst of them and
holds the rest back (:class:`impulse_ros.nodes.throttle.LogThrottle`).  Beside it, in the same
run: what one rclpy log line costs (a node's logger, stderr to /dev/null), and one held back by
rclpy's own ``throttle_duration_sec``, which finds its caller before it filters.
    python benchmarks/bench_flood.py [--count N]
"""
from __future__ import annotations

import argparse
import os
import statistics
import time

os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
os.environ.setdefault('ROS_DOMAIN_ID', str(60 + os.getpid() % 40))

from geometry_msgs.msg import PoseStamped  # noqa: E402
import rclpy  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from rclpy.node import Node  # noqa: E402

from impulse_ros.nodes.sim_puck_node import SimPuckNode  # noqa: E402, I100

BURST = 5        #: commands published between spins (the subscription holds 10)


def flood(count):
    """[s] of executor time per refused command, over ``count`` of them."""
    sim = SimPuckNode()
    client = Node('flooder')
    pub = client.create_publisher(PoseStamped, 'striker/strike_pose', 10)
    ex = SingleThreadedExecutor()
    ex.add_node(sim)
    ex.add_node(client)
    try:
        end = time.monotonic() + 10.0
        while pub.get_subscription_count() == 0 and time.monotonic() < end:
            ex.spin_once(timeout_sec=0.01)
        junk = PoseStamped()
        junk.header.frame_id, junk.pose.orientation.w = 'map', 1.0
        t0, sent = time.perf_counter(), 0
        while sim.gate.counts['frame'] < count:
            if sent - sim.gate.counts['frame'] < BURST and sent < count:
                for _ in range(BURST):
                    junk.header.stamp = client.get_clock().now().to_msg()
                    pub.publish(junk)
                sent += BURST
            ex.spin_once(timeout_sec=0.01)
        return (time.perf_counter() - t0) / count
    finally:
        ex.shutdown()
        sim.destroy_node()
        client.destroy_node()


def log_line(count, **kwargs):
    """[s] per rclpy warning line (``kwargs``: its filters), stderr to /dev/null."""
    node = Node('logger')
    logger = node.get_logger()
    devnull, saved = os.open(os.devnull, os.O_WRONLY), os.dup(2)
    os.dup2(devnull, 2)
    try:
        t0 = time.perf_counter()
        for i in range(count):
            logger.warning(f'strike refused (frame): line {i}', **kwargs)
        return (time.perf_counter() - t0) / count
    finally:
        os.dup2(saved, 2)
        os.close(devnull)
        node.destroy_node()


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    ap.add_argument('--count', type=int, default=2000)
    args = ap.parse_args(argv)
    rclpy.init()
    try:
        runs = [(flood(args.count), log_line(args.count),
                 log_line(args.count, throttle_duration_sec=1.0)) for _ in range(3)]
    finally:
        rclpy.try_shutdown()
    ours, line, held = (statistics.median(r[k] for r in runs) * 1e3 for k in range(3))
    print(f'sim: a refused command costs {ours:.3f} ms of executor time in a flood of '
          f'{args.count} (median of 3 runs), its log line held back; one rclpy log line costs '
          f"{line:.3f} ms, one held back by rclpy's throttle_duration_sec {held:.3f} ms "
          f'(logged, a refusal would cost about {ours + line:.3f} ms)')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
